import { describe, expect, it } from 'vitest';
import { MIN_FFT_SIZE, MAX_FFT_SIZE } from '../../src/core/index.js';
import { blackmanWindow, RealFft, SpectrumAnalyser } from '../../src/core/dsp.js';

function naiveMagnitudes(input: Float64Array): Float64Array {
  const n = input.length;
  const out = new Float64Array(n / 2);
  for (let k = 0; k < n / 2; k++) {
    let re = 0;
    let im = 0;
    for (let t = 0; t < n; t++) {
      const phase = (-2 * Math.PI * k * t) / n;
      re += (input[t] as number) * Math.cos(phase);
      im += (input[t] as number) * Math.sin(phase);
    }
    out[k] = Math.hypot(re, im);
  }
  return out;
}

function seededNoise(length: number, seed: number): Float64Array {
  let state = seed >>> 0;
  const out = new Float64Array(length);
  for (let i = 0; i < length; i++) {
    state = (Math.imul(state, 1664525) + 1013904223) >>> 0;
    out[i] = state / 2 ** 31 - 1;
  }
  return out;
}

describe('blackmanWindow', () => {
  it('is the periodic Blackman window of the Web Audio spec (alpha 0.16)', () => {
    const w = blackmanWindow(8);
    expect(w[0]).toBeCloseTo(0, 12);
    expect(w[4]).toBeCloseTo(1, 12);
    expect(w[2]).toBeCloseTo(0.42 - 0.5 * Math.cos(Math.PI / 2) + 0.08 * Math.cos(Math.PI), 12);
    const w1024 = blackmanWindow(1024);
    for (let n = 1; n < 512; n++) expect(w1024[n]).toBeCloseTo(w1024[1024 - n] as number, 12);
  });
});

describe('RealFft', () => {
  it('matches a naive DFT for every fftSize from 32 to 4096', () => {
    for (let size = 32; size <= 4096; size *= 2) {
      const input = seededNoise(size, size);
      const fft = new RealFft(size);
      const out = new Float64Array(size / 2);
      fft.magnitudes(input, out);
      const reference = naiveMagnitudes(input);
      for (let k = 0; k < size / 2; k++)
        expect(Math.abs((out[k] as number) - (reference[k] as number))).toBeLessThan(1e-8 * size);
    }
  });

  it('finds a bin-centred sine at its bin for the large sizes (8192 … 32768)', () => {
    for (let size = 8192; size <= MAX_FFT_SIZE; size *= 2) {
      const bin = size / 8;
      const input = new Float64Array(size);
      for (let t = 0; t < size; t++) input[t] = Math.cos((2 * Math.PI * bin * t) / size);
      const out = new Float64Array(size / 2);
      new RealFft(size).magnitudes(input, out);
      expect(out[bin]).toBeCloseTo(size / 2, 6);
      expect(out[bin + 3]).toBeLessThan(1e-6 * size);
    }
  });
});

describe('SpectrumAnalyser', () => {
  it('scales by 1/fftSize and reports a full-scale bin-centred sine near -7.5 dB', () => {
    const size = 1024;
    const analyser = new SpectrumAnalyser(size, 0);
    const input = new Float64Array(size);
    for (let t = 0; t < size; t++) input[t] = Math.cos((2 * Math.PI * 64 * t) / size);
    const db = analyser.analyse(input);
    // |X| = 0.5 · a0 = 0.21 for a windowed unit cosine → 20·log10(0.21).
    expect(db[64]).toBeCloseTo(20 * Math.log10(0.21), 6);
  });

  it('gives -Infinity for silence, never NaN', () => {
    const analyser = new SpectrumAnalyser(256, 0.8);
    const db = analyser.analyse(new Float64Array(256));
    for (const value of db) expect(value).toBe(-Infinity);
  });

  it('smooths linear magnitude against the previous analysis', () => {
    const size = 64;
    const analyser = new SpectrumAnalyser(size, 0.6);
    const input = new Float64Array(size);
    for (let t = 0; t < size; t++) input[t] = Math.cos((2 * Math.PI * 8 * t) / size);
    analyser.analyse(input);
    const first = analyser.smoothed[8] as number;
    analyser.analyse(input);
    const second = analyser.smoothed[8] as number;
    const magnitude = analyser.magnitudes[8] as number;
    expect(first).toBeCloseTo(0.4 * magnitude, 12);
    expect(second).toBeCloseTo(0.6 * first + 0.4 * magnitude, 12);
  });

  it('reads a circular buffer from any start index', () => {
    const size = 128;
    const linear = seededNoise(size, 7);
    const ring = new Float64Array(size);
    const start = 37;
    for (let i = 0; i < size; i++) ring[(start + i) % size] = linear[i] as number;
    const a = new SpectrumAnalyser(size, 0).analyse(linear).slice();
    const b = new SpectrumAnalyser(size, 0).analyse(ring, start);
    for (let k = 0; k < size / 2; k++) expect(b[k]).toBeCloseTo(a[k] as number, 9);
  });

  it('rejects an fftSize the spec does not allow, with a prefixed message', () => {
    expect(() => new SpectrumAnalyser(1000)).toThrow(
      'lipsync-live: fftSize must be a power of two between 32 and 32768 (got 1000)',
    );
    expect(() => new SpectrumAnalyser(MIN_FFT_SIZE / 2)).toThrow(/power of two/);
    expect(() => new SpectrumAnalyser(MAX_FFT_SIZE * 2)).toThrow(/power of two/);
    expect(() => new SpectrumAnalyser(1024, 1.5)).toThrow(
      'lipsync-live: smoothingTimeConstant must be a number in [0, 1] (got 1.5)',
    );
  });
});
