import { describe, expect, it } from 'vitest';
import {
  analysisDelaySeconds,
  analyzeBuffer,
  copyFrame,
  LipSyncEngine,
  OfflineAnalysis,
  PRESET_NAMES,
  resolveOptions,
  type LipSyncFrame,
} from '../../src/core/index.js';
import { readWav } from '../helpers/wav.js';

const speech = readWav(new URL('../fixtures/speech-22050.wav', import.meta.url));

/** A vowel-like harmonic tone (F1 800 Hz) of `seconds`, with silence before and after. */
function burst(sampleRate: number, before: number, seconds: number, after: number): Float32Array {
  const out = new Float32Array(Math.round(sampleRate * (before + seconds + after)));
  const first = Math.round(sampleRate * before);
  const count = Math.round(sampleRate * seconds);
  for (let h = 1; h * 150 < 4000; h++) {
    const gain = [800, 1200, 2500].reduce((g, formant) => g + 1 / (1 + ((h * 150 - formant) / 120) ** 2), 0) / h;
    for (let i = 0; i < count; i++) {
      out[first + i] = (out[first + i] as number) + 0.1 * gain * Math.sin((2 * Math.PI * h * 150 * i) / sampleRate);
    }
  }
  return out;
}

/** The causal engine's frames on the samples followed by `pad` samples of silence. */
function causalPadded(samples: Float32Array, sampleRate: number, preset: string, pad: number): LipSyncFrame[] {
  const engine = new LipSyncEngine(sampleRate, { preset: preset as never });
  const frames: LipSyncFrame[] = [];
  const padded = new Float32Array(samples.length + pad);
  padded.set(samples);
  engine.push(padded, (frame) => frames.push(copyFrame(frame)));
  return frames;
}

/** Time at which the mouthOpen curve's mass is centred, in s. */
function centre(frames: readonly LipSyncFrame[]): number {
  let sum = 0;
  let weighted = 0;
  for (const frame of frames) {
    sum += frame.mouthOpen;
    weighted += frame.mouthOpen * frame.time;
  }
  return weighted / sum;
}

describe('analysisDelaySeconds: the group delay from the preset parameters', () => {
  it('is half the window plus τ/(1 − τ) frames for the paper model', () => {
    for (const sampleRate of [16000, 44100, 48000]) {
      const options = resolveOptions({ preset: 'paper' });
      expect(analysisDelaySeconds(options, 1024, sampleRate, 1 / 60)).toBeCloseTo(512 / sampleRate + 1.5 / 60, 12);
      expect(new LipSyncEngine(sampleRate, { preset: 'paper' }).delaySeconds).toBeCloseTo(
        512 / sampleRate + 1.5 / 60,
        12,
      );
    }
  });

  it('is half the window plus the mean delay of the attack and release poles for the default model', () => {
    const options = resolveOptions({ preset: 'default' });
    const hop = 0.01;
    const release = -1 / 60 / Math.log(0.4);
    const poles = [release / 2, release].map((t) => Math.exp(-hop / t) / (1 - Math.exp(-hop / t)));
    const expected = 128 / 16000 + ((poles[0] as number) + (poles[1] as number)) * 0.5 * hop;
    // 16 ms window at 16 kHz: 256 samples.
    expect(analysisDelaySeconds(options, 256, 16000, hop)).toBeCloseTo(expected, 12);
    // 8 ms of window and 9.3 ms of smoothing at 16 kHz, hop 10 ms.
    expect(new LipSyncEngine(16000).delaySeconds).toBeCloseTo(0.0173, 4);
    // No smoothing: only the window is left.
    expect(new LipSyncEngine(16000, { smoothing: 0 }).delaySeconds).toBeCloseTo(0.008, 12);
  });
});

describe('analyzeBuffer / OfflineAnalysis', () => {
  it('with causal: true gives exactly the live engine frames', () => {
    for (const preset of PRESET_NAMES) {
      const engine = new LipSyncEngine(speech.sampleRate, { preset });
      const live: LipSyncFrame[] = [];
      engine.push(speech.samples, (frame) => live.push(copyFrame(frame)));
      expect(analyzeBuffer(speech.samples, speech.sampleRate, { preset, causal: true })).toEqual(live);
    }
  });

  it('keeps the frame grid and count, and takes every weight from the causal run at t + delay (end padded)', () => {
    for (const preset of PRESET_NAMES) {
      const causal = analyzeBuffer(speech.samples, speech.sampleRate, { preset, causal: true });
      const offline = analyzeBuffer(speech.samples, speech.sampleRate, { preset });
      expect(offline.map((f) => f.time)).toEqual(causal.map((f) => f.time));
      const delay = Math.round(new LipSyncEngine(speech.sampleRate, { preset }).delaySeconds * 1e6) / 1e6;
      const reference = causalPadded(speech.samples, speech.sampleRate, preset, Math.ceil(speech.sampleRate * 0.2));
      offline.forEach((frame, i) => {
        const target = frame.time + delay;
        let j = 0;
        while ((reference[j + 1] as LipSyncFrame).time <= target) j++;
        const a = reference[j] as LipSyncFrame;
        const b = reference[j + 1] as LipSyncFrame;
        const f = (target - a.time) / (b.time - a.time);
        expect(f).toBeGreaterThanOrEqual(0);
        expect(f).toBeLessThan(1);
        expect(frame.mouthOpen, `${preset} frame ${i}`).toBe(a.mouthOpen + (b.mouthOpen - a.mouthOpen) * f);
        expect(frame.kiss).toBe(a.kiss + (b.kiss - a.kiss) * f);
        expect(frame.lipsClosed).toBe(a.lipsClosed + (b.lipsClosed - a.lipsClosed) * f);
      });
    }
  });

  it('produces the last frames of a file that ends in speech (the future after the end is silence)', () => {
    const sampleRate = 16000;
    const samples = burst(sampleRate, 0.2, 0.3, 0);
    const causal = analyzeBuffer(samples, sampleRate, { causal: true });
    const offline = analyzeBuffer(samples, sampleRate);
    expect(offline).toHaveLength(causal.length);
    expect((offline[offline.length - 1] as LipSyncFrame).time).toBe(0.5);
    expect((offline[offline.length - 2] as LipSyncFrame).mouthOpen).toBeGreaterThan(0.3);
  });

  it('streams: any block sizes give the same frames as the whole buffer', () => {
    const whole = analyzeBuffer(speech.samples, speech.sampleRate, { includeEnergies: true });
    const analysis = new OfflineAnalysis(speech.sampleRate, { includeEnergies: true });
    const streamed: LipSyncFrame[] = [];
    const keep = (frame: Readonly<LipSyncFrame>) => streamed.push(copyFrame(frame));
    const sizes = [1, 127, 4096, 5, 1000, 3, 220, 221];
    let counted = 0;
    for (let offset = 0, i = 0; offset < speech.samples.length; i++) {
      const size = sizes[i % sizes.length] as number;
      counted += analysis.push(speech.samples.subarray(offset, offset + size), keep);
      offset += size;
    }
    counted += analysis.finish(keep);
    expect(counted).toBe(whole.length);
    expect(streamed).toEqual(whole);
    expect(() => analysis.push(new Float32Array(1), keep)).toThrow(/push after finish/);
  });

  it("carries each frame's own energies, features and spectrum, also when the options change mid-stream", () => {
    const half = speech.samples.length >> 1;
    const switched = { includeEnergies: false, includeSpectrum: false, vowels: false };
    const analysis = new OfflineAnalysis(speech.sampleRate, { includeEnergies: true, includeSpectrum: true });
    const offline: LipSyncFrame[] = [];
    const keep = (frame: Readonly<LipSyncFrame>) => offline.push(copyFrame(frame));
    analysis.push(speech.samples.subarray(0, half), keep);
    analysis.engine.setOptions(switched);
    analysis.push(speech.samples.subarray(half), keep);
    analysis.finish(keep);
    // The causal run with the same switch, padded with silence as finish() pads.
    const engine = new LipSyncEngine(speech.sampleRate, { includeEnergies: true, includeSpectrum: true });
    const reference: LipSyncFrame[] = [];
    engine.push(speech.samples.subarray(0, half), (frame) => reference.push(copyFrame(frame)));
    engine.setOptions(switched);
    const rest = new Float32Array(speech.samples.length - half + Math.ceil(speech.sampleRate * 0.2));
    rest.set(speech.samples.subarray(half));
    engine.push(rest, (frame) => reference.push(copyFrame(frame)));
    let withEnergies = 0;
    offline.forEach((frame, i) => {
      const target = frame.time + analysis.delaySeconds;
      let j = 0;
      while ((reference[j + 1] as LipSyncFrame).time <= target) j++;
      const before = reference[j] as LipSyncFrame;
      expect(frame.energies, `frame ${i}`).toEqual(before.energies);
      expect(frame.features, `frame ${i}`).toEqual(before.features);
      expect(frame.spectrum, `frame ${i}`).toEqual(before.spectrum);
      expect(frame.vowels === undefined, `frame ${i}`).toBe(before.vowels === undefined);
      if (frame.energies) withEnergies++;
    });
    expect(withEnergies).toBeGreaterThan(10);
    expect(offline.length - withEnergies).toBeGreaterThan(10);
  });

  it('centres a vowel burst where it is; the causal frames are late by the delay', () => {
    for (const [preset, sampleRate] of [
      ['default', 16000],
      ['default', 48000],
      ['paper', 16000],
      ['paper', 44100],
    ] as const) {
      const samples = burst(sampleRate, 0.3, 0.2, 0.3);
      const delay = new LipSyncEngine(sampleRate, { preset }).delaySeconds;
      const causal = centre(analyzeBuffer(samples, sampleRate, { preset, causal: true }));
      const offline = centre(analyzeBuffer(samples, sampleRate, { preset }));
      expect(causal - offline).toBeCloseTo(delay, 3);
      // The burst's centre is at 0.4 s; the frames stand for the end of their hop, so within one hop.
      expect(Math.abs(offline - 0.4), `${preset} ${sampleRate}`).toBeLessThan(preset === 'paper' ? 1 / 60 : 0.01);
    }
  });

  it('rejects a causal flag that is not a boolean', () => {
    expect(() => analyzeBuffer(new Float32Array(100), 16000, { causal: 'yes' as never })).toThrow(
      /causal must be true or false/,
    );
  });
});
