import { describe, expect, it } from 'vitest';
import { analyzeBuffer } from '../../src/core/index.js';
import { readWav } from '../helpers/wav.js';

/**
 * An independent, deliberately plain transcription of the authors' browser code
 * (AnalyserNode → threshold → bands → rules), sharing nothing with src/core: a direct
 * DFT instead of an FFT, no ring buffer, the window recomputed from its definition.
 */
function referencePaper(samples: Float32Array, fs: number, gamma: number, threshold = 0.5, smoothing = 0.6) {
  const N = 1024;
  const bins = N / 2;
  const cos = new Float64Array(N);
  const sin = new Float64Array(N);
  for (let i = 0; i < N; i++) {
    cos[i] = Math.cos((2 * Math.PI * i) / N);
    sin[i] = Math.sin((2 * Math.PI * i) / N);
  }
  const blackman = (n: number) => 0.42 - 0.5 * Math.cos((2 * Math.PI * n) / N) + 0.08 * Math.cos((4 * Math.PI * n) / N);
  const fBins = [0, 500, 700, 3000, 6000].map((f) => f * gamma);
  const smoothed = new Array<number>(bins).fill(0);
  const results: { kiss: number; lipsClosed: number; mouthOpen: number }[] = [];
  for (let frame = 1; ; frame++) {
    const end = Math.round((frame * fs) / 60);
    if (end > samples.length) break;
    const x: number[] = [];
    for (let n = 0; n < N; n++) {
      const at = end - N + n;
      x.push((at >= 0 ? (samples[at] as number) : 0) * blackman(n));
    }
    const data: number[] = [];
    for (let k = 0; k < bins; k++) {
      let re = 0;
      let im = 0;
      for (let n = 0; n < N; n++) {
        const idx = (k * n) % N;
        re += (x[n] as number) * (cos[idx] as number);
        im -= (x[n] as number) * (sin[idx] as number);
      }
      const magnitude = Math.sqrt(re * re + im * im) / N;
      smoothed[k] = smoothing * (smoothed[k] as number) + (1 - smoothing) * magnitude;
      data.push(20 * Math.log10(smoothed[k] as number));
    }
    const energy = [0, 0, 0, 0];
    for (let b = 0; b < 4; b++) {
      const indxIn = Math.round(((fBins[b] as number) * bins) / (fs / 2));
      const indxEnd = Math.round(((fBins[b + 1] as number) * bins) / (fs / 2));
      for (let i = indxIn; i < indxEnd; i++) {
        const value = threshold + ((data[i] as number) + 20) / 140;
        energy[b] = (energy[b] as number) + (value > 0 ? value : 0);
      }
      energy[b] = (energy[b] as number) / (indxEnd - indxIn);
    }
    const [, e1, e2, e3] = energy as [number, number, number, number];
    let kiss = (0.5 - e2) * 2;
    if (e1 < 0.2) kiss = kiss * (e1 * 5);
    results.push({
      kiss: Math.max(0, Math.min(kiss, 1)),
      lipsClosed: Math.max(0, Math.min(e3 * 3, 1)),
      mouthOpen: Math.max(0, Math.min(e1 * 0.8 - e3 * 0.8, 1)),
    });
  }
  return results;
}

describe('paper preset vs an independent transcription of the authors’ formulas', () => {
  it.each([
    ['speech-44100.wav', 'paper', 1],
    ['speech-22050.wav', 'paper-male', 0.8],
  ] as const)(
    '%s with %s: max weight difference ≤ 1e-6',
    (file, preset, gamma) => {
      const { samples, sampleRate } = readWav(new URL(`../fixtures/${file}`, import.meta.url));
      const clip = samples.subarray(0, Math.round(sampleRate * 2.5));
      const reference = referencePaper(clip, sampleRate, gamma);
      const frames = analyzeBuffer(clip, sampleRate, { causal: true, preset });
      expect(frames.length).toBe(reference.length);
      let worst = 0;
      let moving = 0;
      frames.forEach((frame, i) => {
        const r = reference[i] as { kiss: number; lipsClosed: number; mouthOpen: number };
        worst = Math.max(
          worst,
          Math.abs(frame.kiss - r.kiss),
          Math.abs(frame.lipsClosed - r.lipsClosed),
          Math.abs(frame.mouthOpen - r.mouthOpen),
        );
        if (r.mouthOpen > 0.05 || r.kiss > 0.05) moving++;
      });
      expect(moving).toBeGreaterThan(frames.length / 4);
      expect(worst).toBeLessThanOrEqual(1e-6);
    },
    60_000,
  );
});
