import { describe, expect, it } from 'vitest';
import * as THREE from 'three';
import {
  EXPORTERS,
  FORMAT_NAMES,
  SHAPE_THRESHOLDS,
  TrackBuilder,
  mouthCues,
  shapeOf,
  thresholdsForPreset,
  type LipTrack,
  type TrackMetadata,
} from '../../src/core/formats/index.js';
import { RIGS, RIG_NAMES, type RigName } from '../../src/core/rigs.js';
import { analyzeBuffer } from '../../src/core/index.js';
import { readWav } from '../helpers/wav.js';
import { fixed4 } from '../../src/core/formats/exporter.js';
import { seededRandom } from '../../bench/wav-fuzz.mjs';

function metadata(duration: number, frameRate: number): TrackMetadata {
  return {
    source: 'clip.wav',
    duration,
    sampleRate: 16000,
    frameRate,
    preset: 'paper',
    params: { sensitivity: 0.5 },
    generator: 'lipsync-live test',
  };
}

/** A track whose weights are given per output frame. */
function trackOf(rows: [number, number, number][], frameRate = 10): LipTrack {
  const builder = new TrackBuilder(frameRate);
  rows.forEach(([kiss, lipsClosed, mouthOpen], k) => builder.add({ time: k / frameRate, kiss, lipsClosed, mouthOpen }));
  return builder.finish(metadata((rows.length - 1) / frameRate, frameRate));
}

function text(format: keyof typeof EXPORTERS, track: LipTrack, rig: RigName = 'paper'): string {
  return [...EXPORTERS[format].export(track, { rigName: rig, rig: RIGS[rig] })].join('');
}

describe('TrackBuilder: sample-and-hold onto the output frame rate', () => {
  it('takes the latest analysis frame at or before each output time, zeros before the first', () => {
    const builder = new TrackBuilder(10);
    builder.add({ time: 0.05, kiss: 0.1, lipsClosed: 0, mouthOpen: 0 });
    builder.add({ time: 0.1, kiss: 0.2, lipsClosed: 0, mouthOpen: 0 });
    builder.add({ time: 0.27, kiss: 0.3, lipsClosed: 0, mouthOpen: 0 });
    const track = builder.finish(metadata(0.4, 10));
    // t = 0, 0.1, 0.2, 0.3, 0.4: nothing yet; the frame ending exactly at 0.1; still it; 0.27's; 0.27's.
    expect(Array.from(track.kiss)).toEqual([0, 0.2, 0.2, 0.3, 0.3].map(Math.fround));
    expect(track.frameCount).toBe(5);
  });

  it('gives the engine frames unchanged when the rates agree, and holds them at a higher rate', () => {
    const speech = readWav(new URL('../fixtures/speech-22050.wav', import.meta.url));
    const frames = analyzeBuffer(speech.samples, speech.sampleRate, { preset: 'paper' });
    const duration = speech.samples.length / speech.sampleRate;
    const halfSample = 0.5 / speech.sampleRate;
    const same = new TrackBuilder(60, halfSample);
    const double = new TrackBuilder(120, halfSample);
    for (const frame of frames) {
      same.add(frame);
      double.add(frame);
    }
    const at60 = same.finish(metadata(duration, 60));
    const at120 = double.finish(metadata(duration, 120));
    expect(at60.frameCount).toBe(Math.floor(duration * 60) + 1);
    frames.slice(0, 200).forEach((frame, i) => {
      expect(at60.mouthOpen[i + 1]).toBe(Math.fround(frame.mouthOpen));
      expect(at120.mouthOpen[2 * (i + 1)]).toBe(Math.fround(frame.mouthOpen));
      expect(at120.mouthOpen[2 * (i + 1) + 1]).toBe(Math.fround(frame.mouthOpen));
    });
  });

  it('grows past its initial capacity', () => {
    const builder = new TrackBuilder(1000);
    for (let i = 1; i <= 5000; i++) builder.add({ time: i / 1000, kiss: i / 5000, lipsClosed: 0, mouthOpen: 0 });
    const track = builder.finish(metadata(5, 1000));
    expect(track.frameCount).toBe(5001);
    expect(track.kiss[5000]).toBe(1);
  });
});

describe('fixed4', () => {
  it('writes what toFixed(4) writes: every frame time of an hour at common rates, weights, ties and negatives', () => {
    const values: number[] = [];
    for (const rate of [24, 25, 29.97, 30, 50, 60, 100]) for (let k = 0; k <= 3600 * rate; k++) values.push(k / rate);
    const noise = seededRandom(3);
    for (let i = 0; i < 200_000; i++) values.push(Math.fround(noise()), noise() * 7000, -noise() * 1e-4);
    // Decimal ties and their float32 roundings, where the scaled value sits on or next to .5.
    for (let n = 0; n <= 100_000; n++) values.push((n + 0.5) / 10000, Math.fround((n + 0.5) / 10000), n / 10000);
    values.push(6710.88635, 6710.8864, 6710.88645, 1e21, -1.5, Number.MIN_VALUE, 0, -0, NaN, Infinity);
    let mismatches = 0;
    for (const value of values) {
      const reference = value.toFixed(4);
      if (fixed4(value) !== (reference === '-0.0000' ? '0.0000' : reference)) mismatches++;
    }
    expect(mismatches).toBe(0);
  });
});

describe('csv and tsv', () => {
  const track = trackOf([
    [0, 0, 0],
    [0.12345, 0.5, 1],
    [1, 0.33333, 0.66666],
  ]);
  it('writes the paper header, time in seconds and 4 decimals', () => {
    expect(text('csv', track)).toBe(
      'time,kiss,lipsClosed,mouthOpen\n0.0000,0.0000,0.0000,0.0000\n0.1000,0.1235,0.5000,1.0000\n0.2000,1.0000,0.3333,0.6667\n',
    );
    expect(text('tsv', track).split('\n')[0]).toBe('time\tkiss\tlipsClosed\tmouthOpen');
  });
  it("writes the rig's channel names and mapped values for every rig", () => {
    for (const rig of RIG_NAMES) {
      const lines = text('csv', track, rig).trim().split('\n');
      expect(lines[0]).toBe(['time', ...Object.keys(RIGS[rig])].join(','));
      for (const line of lines.slice(1)) {
        const values = line.split(',').slice(1).map(Number);
        expect(values).toHaveLength(Object.keys(RIGS[rig]).length);
        for (const value of values) expect(value >= 0 && value <= 1).toBe(true);
      }
    }
    expect(text('csv', track, 'arkit').split('\n')[0]).toContain('jawOpen');
  });
});

describe('json', () => {
  it('has formatVersion 1, metadata, channels and one array per frame', () => {
    const track = trackOf([
      [0, 0, 0],
      [0.5, 0.25, 0.75],
    ]);
    const parsed = JSON.parse(text('json', track, 'vrm'));
    expect(parsed.formatVersion).toBe(1);
    expect(parsed.metadata).toMatchObject({
      source: 'clip.wav',
      duration: 0.1,
      sampleRate: 16000,
      frameRate: 10,
      preset: 'paper',
      rig: 'vrm',
    });
    expect(parsed.metadata.generator).toMatch(/^lipsync-live/);
    expect(parsed.channels).toEqual(Object.keys(RIGS.vrm));
    expect(parsed.frames).toHaveLength(2);
    expect(parsed.frames[1][0]).toBe(0.1);
    expect(parsed.frames[1]).toHaveLength(1 + parsed.channels.length);
  });
  it('is valid JSON for a track long enough to be written in many chunks', () => {
    const rows = Array.from({ length: 10_000 }, (_, i) => [i % 2, 0, 0.5] as [number, number, number]);
    const parsed = JSON.parse(text('json', trackOf(rows, 100)));
    expect(parsed.frames).toHaveLength(10_000);
  });
});

describe('Rhubarb mouth shapes', () => {
  for (const [model, t] of Object.entries(SHAPE_THRESHOLDS)) {
    it(`follows the documented rule with the ${model} thresholds, one case per branch`, () => {
      expect(shapeOf({ kiss: 0, lipsClosed: 0, mouthOpen: 0 }, t)).toBeNull();
      expect(shapeOf({ kiss: 0.2, lipsClosed: t.teeth, mouthOpen: 0 }, t)).toBe('G');
      expect(shapeOf({ kiss: 0.2, lipsClosed: 0.3, mouthOpen: t.closedJaw }, t)).toBe('B');
      const openKiss = 0.9 * t.roundOverOpen * t.open;
      expect(shapeOf({ kiss: Math.min(openKiss, 0.2), lipsClosed: 0.1, mouthOpen: t.wide }, t)).toBe('D');
      expect(shapeOf({ kiss: Math.min(openKiss, 0.2), lipsClosed: 0.1, mouthOpen: t.open }, t)).toBe('C');
      // H needs lipsClosed ≥ tongue without it dominating: kiss or mouthOpen must be at least as large.
      const hKiss = t.tongue > t.open ? t.tongue + 0.05 : 0.1;
      expect(hKiss < t.round || hKiss < t.roundOverOpen * t.open).toBe(true);
      expect(shapeOf({ kiss: hKiss, lipsClosed: t.tongue, mouthOpen: t.open }, t)).toBe('H');
      expect(
        shapeOf({ kiss: Math.max(t.pucker, t.roundOverOpen * t.wide), lipsClosed: 0.1, mouthOpen: t.wide }, t),
      ).toBe('F');
      expect(shapeOf({ kiss: t.pucker, lipsClosed: 0.1, mouthOpen: t.closedJaw }, t)).toBe('F');
      expect(shapeOf({ kiss: t.round, lipsClosed: 0.1, mouthOpen: t.closedJaw }, t)).toBe('E');
      expect(shapeOf({ kiss: 0.2, lipsClosed: 0.15, mouthOpen: 0.1 }, t)).toBe('B');
    });
  }

  it('picks the thresholds of the model of the track preset', () => {
    expect(thresholdsForPreset('paper-male')).toBe(SHAPE_THRESHOLDS.paper);
    expect(thresholdsForPreset('default')).toBe(SHAPE_THRESHOLDS.default);
  });

  it('draws short rests inside speech as A, long or outer rests as X, and covers the clip without gaps', () => {
    const rest: [number, number, number] = [0, 0, 0];
    const open: [number, number, number] = [0.5, 0, 0.3];
    const rows = [
      ...Array(5).fill(rest),
      ...Array(5).fill(open),
      ...Array(2).fill(rest),
      ...Array(5).fill(open),
      ...Array(5).fill(rest),
    ];
    const cues = mouthCues(trackOf(rows, 10));
    expect(cues.map((cue) => cue.value)).toEqual(['X', 'D', 'A', 'D', 'X']);
    expect(cues[0]?.start).toBe(0);
    for (let i = 1; i < cues.length; i++) expect(cues[i]?.start).toBe(cues[i - 1]?.end);
    expect(cues[cues.length - 1]?.end).toBeCloseTo(2.1, 9);
  });

  it('merges runs shorter than the minimum cue duration into the previous cue', () => {
    const rows: [number, number, number][] = [
      ...Array<[number, number, number]>(10).fill([0.5, 0, 0.3]),
      [0.8, 0, 0.05],
      ...Array<[number, number, number]>(10).fill([0.5, 0, 0.3]),
    ];
    expect(mouthCues(trackOf(rows, 100), { minCueDuration: 0.05 }).map((cue) => cue.value)).toEqual(['D']);
    expect(mouthCues(trackOf(rows, 100), { minCueDuration: 0.005 }).map((cue) => cue.value)).toEqual(['D', 'F', 'D']);
  });

  it('falls back as Rhubarb does without extended shapes (G→B, H→C, X→A)', () => {
    const rows: [number, number, number][] = [
      ...Array<[number, number, number]>(5).fill([0, 0, 0]),
      ...Array<[number, number, number]>(5).fill([0.2, 0.5, 0]),
      ...Array<[number, number, number]>(5).fill([0.5, 0.35, 0.2]),
    ];
    expect(mouthCues(trackOf(rows)).map((cue) => cue.value)).toEqual(['X', 'G', 'H']);
    expect(mouthCues(trackOf(rows), { extendedShapes: '' }).map((cue) => cue.value)).toEqual(['A', 'B', 'C']);
  });

  it("writes Rhubarb's JSON and TSV layouts with 2-decimal times", () => {
    const rows: [number, number, number][] = [
      ...Array<[number, number, number]>(5).fill([0, 0, 0]),
      ...Array<[number, number, number]>(6).fill([0.5, 0, 0.3]),
    ];
    const track = trackOf(rows);
    const json = JSON.parse(text('rhubarb-json', track));
    expect(json.metadata).toEqual({ soundFile: 'clip.wav', duration: 1 });
    expect(json.mouthCues).toEqual([
      { start: 0, end: 0.5, value: 'X' },
      { start: 0.5, end: 1, value: 'D' },
    ]);
    expect(text('rhubarb-tsv', track)).toBe('0.00\tX\n0.50\tD\n1.00\tX\n');
  });
});

describe('three-clip', () => {
  it('is read by THREE.AnimationClip.parse and drives morph targets of the rig names through an AnimationMixer', () => {
    const rows: [number, number, number][] = [
      [0, 0, 0],
      [0, 0, 1],
      [0, 0, 1],
      [0, 0, 0],
    ];
    const track = trackOf(rows, 10);
    for (const rig of RIG_NAMES) {
      const json = JSON.parse(text('three-clip', track, rig));
      const clip = THREE.AnimationClip.parse(json);
      expect(clip.name).toBe('clip');
      expect(clip.duration).toBeCloseTo(0.3, 6);
      expect(clip.tracks.map((t) => t.name)).toEqual(
        Object.keys(RIGS[rig]).map((name) => `.morphTargetInfluences[${name}]`),
      );
      expect(clip.validate()).toBe(true);
    }
    const clip = THREE.AnimationClip.parse(JSON.parse(text('three-clip', track, 'paper')));
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute('position', new THREE.Float32BufferAttribute([0, 0, 0, 1, 0, 0, 0, 1, 0], 3));
    geometry.morphAttributes.position = ['kiss', 'lipsClosed', 'mouthOpen'].map(
      () => new THREE.Float32BufferAttribute([0, 0, 0, 0, 0, 0, 0, 0, 0], 3),
    );
    const mesh = new THREE.Mesh(geometry);
    mesh.updateMorphTargets();
    mesh.morphTargetDictionary = { kiss: 0, lipsClosed: 1, mouthOpen: 2 };
    const mixer = new THREE.AnimationMixer(mesh);
    mixer.clipAction(clip).play();
    mixer.update(0.15);
    expect(mesh.morphTargetInfluences?.[2]).toBeCloseTo(1, 6);
    expect(mesh.morphTargetInfluences?.[0]).toBe(0);
  });
});

describe('exporter registry', () => {
  it('has every issue format, each with a distinct file suffix', () => {
    expect(FORMAT_NAMES).toEqual(['csv', 'tsv', 'json', 'jsonl', 'rhubarb-json', 'rhubarb-tsv', 'three-clip']);
    expect(new Set(FORMAT_NAMES.map((name) => EXPORTERS[name].extension)).size).toBe(FORMAT_NAMES.length);
  });
});
