import { describe, expect, it } from 'vitest';
import { analyzeBuffer, LipSyncEngine, PRESET_NAMES, type LipSyncFrame } from '../../src/core/index.js';
import { readWav } from '../helpers/wav.js';

const speech = readWav(new URL('../fixtures/speech-44100.wav', import.meta.url));

function vowel(sampleRate: number, seconds: number, f0 = 200, formants = [800, 1200, 2500]): Float32Array {
  const out = new Float32Array(Math.round(sampleRate * seconds));
  for (let h = 1; h * f0 < Math.min(5000, sampleRate / 2); h++) {
    const f = h * f0;
    const gain = formants.reduce((g, formant) => g + 1 / (1 + ((f - formant) / 120) ** 2), 0) / h;
    for (let i = 0; i < out.length; i++)
      out[i] = (out[i] as number) + 0.1 * gain * Math.sin((2 * Math.PI * f * i) / sampleRate);
  }
  return out;
}

describe('LipSyncEngine timing', () => {
  it('emits frames at round(i·fs/frameRate) in audio time, whatever the block sizes', () => {
    const fs = 16000;
    const samples = speech.samples.subarray(0, fs);
    const whole = analyzeBuffer(samples, fs, { causal: true, preset: 'paper' });
    expect(whole).toHaveLength(60);
    whole.forEach((frame, index) => expect(frame.time).toBe(Math.round(((index + 1) * fs) / 60) / fs));

    const engine = new LipSyncEngine(fs, { preset: 'paper' });
    const streamed: LipSyncFrame[] = [];
    let offset = 0;
    const sizes = [1, 127, 128, 5, 1000, 3, 266, 267, 4096];
    for (let i = 0; offset < samples.length; i++) {
      const size = sizes[i % sizes.length] as number;
      engine.push(samples.subarray(offset, offset + size), (frame) => streamed.push({ ...frame }));
      offset += size;
    }
    expect(streamed).toEqual(whole);
  });

  it('uses a fixed hop in samples when hopSize is set', () => {
    const frames = analyzeBuffer(new Float32Array(1000), 48000, { causal: true, hopSize: 128 });
    expect(frames.map((f) => Math.round(f.time * 48000))).toEqual([128, 256, 384, 512, 640, 768, 896]);
  });

  it('works at every sample rate from 8 to 192 kHz: finite weights, an open mouth on a vowel', () => {
    for (const fs of [8000, 16000, 22050, 44100, 48000, 96000, 192000]) {
      const frames = analyzeBuffer(vowel(fs, 0.5), fs, { causal: true, preset: 'paper' });
      expect(frames.length).toBe(30);
      for (const f of frames)
        for (const w of [f.kiss, f.lipsClosed, f.mouthOpen]) expect(Number.isFinite(w)).toBe(true);
      const last = frames.at(-1) as LipSyncFrame;
      expect(last.mouthOpen).toBeGreaterThan(0);
    }
  });

  it('treats NaN and Infinity samples as silence', () => {
    const bad = new Float32Array(4800).fill(NaN);
    bad[100] = Infinity;
    bad[200] = -Infinity;
    const frames = analyzeBuffer(bad, 48000, { causal: true, preset: 'paper', includeEnergies: true });
    expect(frames.length).toBe(6);
    for (const f of frames) {
      expect(f).toMatchObject({ kiss: 0, lipsClosed: 0, mouthOpen: 0 });
      for (const e of f.energies ?? []) expect(Number.isFinite(e)).toBe(true);
    }
  });

  it('moves during speech and rests in silence', () => {
    const frames = analyzeBuffer(speech.samples, speech.sampleRate, { causal: true, preset: 'paper' });
    const max = Math.max(...frames.map((f) => f.mouthOpen));
    expect(max).toBeGreaterThan(0.2);
    const silent = analyzeBuffer(new Float32Array(44100), 44100, { causal: true, preset: 'paper' });
    for (const f of silent) expect(f).toMatchObject({ kiss: 0, lipsClosed: 0, mouthOpen: 0 });
  });

  it('attaches energies and the processed spectrum on request', () => {
    const [frame] = analyzeBuffer(vowel(44100, 0.1), 44100, {
      causal: true,
      preset: 'paper',
      includeEnergies: true,
      includeSpectrum: true,
    });
    expect(frame?.energies).toHaveLength(4);
    expect(frame?.spectrum).toHaveLength(512);
  });

  it('runs every preset', () => {
    for (const preset of PRESET_NAMES)
      expect(analyzeBuffer(speech.samples, speech.sampleRate, { causal: true, preset }).length).toBeGreaterThan(200);
  });
});

describe('LipSyncEngine.setOptions', () => {
  it('changes δ live without resetting the clock', () => {
    const fs = 44100;
    const input = vowel(fs, 0.4);
    const engine = new LipSyncEngine(fs, { preset: 'paper' });
    const times: number[] = [];
    const open: number[] = [];
    engine.push(input.subarray(0, fs * 0.2), (f) => (times.push(f.time), open.push(f.mouthOpen)));
    engine.setOptions({ sensitivity: 0.7 });
    engine.push(input.subarray(fs * 0.2), (f) => (times.push(f.time), open.push(f.mouthOpen)));
    expect(times.length).toBe(24);
    expect(times[12]).toBeCloseTo(13 / 60, 9);
    expect(engine.options.sensitivity).toBe(0.7);
    expect(open[20] as number).toBeGreaterThan(open[10] as number);
  });

  it('switches preset and fftSize while running', () => {
    const engine = new LipSyncEngine(48000, { preset: 'paper' });
    engine.setOptions({ preset: 'paper-male' });
    expect(engine.options.vocalTract).toBe(0.8);
    engine.setOptions({ fftSize: 2048 });
    let count = 0;
    engine.push(vowel(48000, 0.1), () => count++);
    expect(count).toBe(6);
    expect(() => engine.setOptions({ smoothing: 2 })).toThrow(/smoothing/);
    expect(engine.options.fftSize).toBe(2048);
  });

  it('reset() restarts time at zero', () => {
    const engine = new LipSyncEngine(16000, { preset: 'paper' });
    engine.push(new Float32Array(5000), () => undefined);
    engine.reset();
    const times: number[] = [];
    engine.push(new Float32Array(600), (f) => times.push(f.time));
    expect(times).toEqual([267 / 16000, 533 / 16000]);
  });
});

describe('options that do not apply to the chosen model', () => {
  it.each([
    [{ fftSize: 2048 }, 'fftSize'],
    [{ bandEdges: [0, 400, 800, 3000, 6000] }, 'bandEdges'],
  ])('%j is refused under the default model (it was silently ignored)', (options, key) => {
    expect(() => new LipSyncEngine(44100, options)).toThrow(
      `lipsync-live: ${key} does not apply to the default model (preset "default" uses a 16 ms window and its own bands); use preset "paper" to set it`,
    );
    const engine = new LipSyncEngine(44100, { preset: 'paper' });
    expect(() => engine.setOptions({ preset: 'default', ...options })).toThrow(/does not apply to the default model/);
    expect(engine.options.preset).toBe('paper');
  });

  it('still takes them with a paper preset, and other changes under default keep working', () => {
    expect(new LipSyncEngine(44100, { preset: 'paper', fftSize: 2048 }).options.fftSize).toBe(2048);
    const engine = new LipSyncEngine(44100);
    engine.setOptions({ sensitivity: 0.6 });
    engine.setOptions({ preset: 'paper', fftSize: 512 });
    engine.setOptions({ preset: 'default' });
    expect([engine.options.preset, engine.options.sensitivity]).toEqual(['default', 0.5]);
  });
});

describe('option errors', () => {
  it.each([
    [{ fftSize: 1000 }, 'lipsync-live: fftSize must be a power of two between 32 and 32768 (got 1000)'],
    [{ preset: 'nope' }, 'lipsync-live: unknown preset "nope"'],
    [{ sensitivity: NaN }, 'lipsync-live: sensitivity must be a number'],
    [{ vocalTract: 3 }, 'lipsync-live: vocalTract must be a number in [0.5, 2] (got 3)'],
    [
      { preset: 'paper', vocalTract: 'auto' },
      'lipsync-live: vocalTract \'auto\' needs the default model (preset "paper" takes a number in [0.5, 2])',
    ],
    [{ hopSize: 0 }, 'lipsync-live: hopSize must be a whole number of samples ≥ 1 (got 0)'],
    [{ hopSize: 128, frameRate: 60 }, 'lipsync-live: set either hopSize'],
    [{ bandEdges: [0, 700, 500] }, 'lipsync-live: bandEdges must be increasing'],
    [{ colour: 'red' }, 'lipsync-live: unknown option "colour"'],
  ])('%j', (options, message) => {
    expect(() => new LipSyncEngine(44100, options as never)).toThrow(message);
  });

  it('rejects bad sample rates and sample arrays', () => {
    expect(() => new LipSyncEngine(0)).toThrow(
      'lipsync-live: sampleRate must be a number in [3000, 768000] Hz (got 0)',
    );
    expect(() => analyzeBuffer(null as never, 44100)).toThrow(/samples must be/);
  });
});
