import { readFileSync } from 'node:fs';
import { describe, expect, it } from 'vitest';
import { analyzeBuffer, resolveOptions, type LipSyncFrame, type PresetName } from '../../src/core/index.js';
import {
  applySensitivity,
  paperBandBins,
  bandEnergies,
  blackmanWindow,
  clamp01,
  FormantSpacing,
  paperRules,
  RealFft,
  SpectrumAnalyser,
  VocalTractEstimator,
} from '../../src/core/dsp.js';
import { DefaultModel, DEFAULT_MODEL_TUNING } from '../../src/core/default-model.js';

const root = new URL('../../test-vectors/', import.meta.url);
const load = (file: string) => JSON.parse(readFileSync(new URL(file, root), 'utf8'));
const manifest = load('manifest.json') as {
  windows: string[];
  inputs: string[];
  expected: string[];
  vocalTract: string[];
  vowels: string[];
};
const tolerances = load('tolerances.json') as Record<string, number>;

const dbOf = (value: number | null) => (value === null ? -Infinity : value);

/** Each frame's five vowel weights (a i u e o) against the expected rows, within the vowels' tolerance. */
function expectVowels(frames: readonly LipSyncFrame[], expected: ArrayLike<number | null>[]) {
  frames.forEach((frame, i) => {
    const v = frame.vowels;
    expectClose(
      v ? [v.a, v.i, v.u, v.e, v.o] : [],
      expected[i] as ArrayLike<number | null>,
      tolerances['vowels'] as number,
      `vowels@${i}`,
    );
  });
}

function expectClose(actual: ArrayLike<number>, expected: ArrayLike<number | null>, tolerance: number, stage: string) {
  expect(actual.length, stage).toBe(expected.length);
  for (let i = 0; i < expected.length; i++) {
    const want = dbOf(expected[i] as number | null);
    const got = actual[i] as number;
    if (!Number.isFinite(want)) expect(got, `${stage}[${i}]`).toBe(want);
    else expect(Math.abs(got - want), `${stage}[${i}]`).toBeLessThanOrEqual(tolerance * Math.max(1, Math.abs(want)));
  }
}

describe('test vectors', () => {
  it.each(manifest.windows)('%s', (file) => {
    const vector = load(file);
    expectClose(blackmanWindow(vector.fftSize, vector.alpha), vector.window, tolerances['window'] as number, 'window');
  });

  it.each(manifest.expected)('%s: every stage', (file) => {
    const expected = load(file);
    const input = load(expected.input);
    const samples = Float32Array.from(input.samples as number[]);
    const options = resolveOptions({ preset: expected.preset as PresetName });
    const isDefault = options.model === 'default';
    const frames = analyzeBuffer(samples, input.sampleRate, {
      causal: true,
      preset: expected.preset,
      includeEnergies: true,
      includeSpectrum: isDefault,
    });
    expect(frames.map((f) => Math.round(f.time * input.sampleRate))).toEqual(expected.frames.end);
    frames.forEach((frame, i) => {
      expectClose(
        frame.energies as Float64Array,
        expected.frames.energies[i],
        tolerances['energies'] as number,
        `energies@${i}`,
      );
      expectClose(
        [frame.kiss, frame.lipsClosed, frame.mouthOpen],
        expected.frames.weights[i],
        tolerances['weights'] as number,
        `weights@${i}`,
      );
    });
    if (isDefault) {
      expectVowels(frames, expected.frames.vowels);
      for (const spectrum of expected.spectra as { frame: number; powerDb: number[] }[]) {
        const frame = frames[spectrum.frame];
        expectClose(frame?.spectrum as Float64Array, spectrum.powerDb, tolerances['powerDb'] as number, 'powerDb');
      }
      return;
    }
    const bins = paperBandBins(options, input.sampleRate);
    expect([...bins]).toEqual(expected.bandBins);

    const analyser = new SpectrumAnalyser(options.fftSize, options.smoothing);
    const block = new Float64Array(options.fftSize);
    const picked = new Map<number, Record<string, number[]>>(
      expected.spectra.map((s: { frame: number }) => [s.frame, s]),
    );
    expected.frames.end.forEach((end: number, index: number) => {
      block.fill(0);
      for (let i = 0; i < options.fftSize; i++) {
        const at = end - options.fftSize + i;
        if (at >= 0) block[i] = samples[at] as number;
      }
      const decibels = analyser.analyse(block);
      const want = picked.get(index);
      if (!want) return;
      expectClose(
        analyser.magnitudes,
        want['magnitudes'] as number[],
        tolerances['magnitudes'] as number,
        'magnitudes',
      );
      expectClose(analyser.smoothed, want['smoothed'] as number[], tolerances['smoothed'] as number, 'smoothed');
      expectClose(decibels, want['decibels'] as number[], tolerances['decibels'] as number, 'decibels');
      const processed = applySensitivity(decibels, options.sensitivity, new Float64Array(decibels.length));
      expectClose(processed, want['processed'] as number[], tolerances['processed'] as number, 'processed');
      const energies = bandEnergies(processed, bins, new Float64Array(bins.length - 1));
      expectClose(energies, want['energies'] as number[], tolerances['energies'] as number, 'energies');
      const w = paperRules(energies, { kiss: 0, lipsClosed: 0, mouthOpen: 0 });
      expectClose(
        [w.kiss, w.lipsClosed, w.mouthOpen],
        want['weights'] as number[],
        tolerances['weights'] as number,
        'weights',
      );
    });
  });

  it.each(manifest.vowels)('%s: the opt-in vowel stage on the paper path', (file) => {
    const expected = load(file);
    const input = load(expected.input);
    const samples = Float32Array.from(input.samples as number[]);
    const frames = analyzeBuffer(samples, input.sampleRate, { causal: true, preset: expected.preset, vowels: true });
    const plain = analyzeBuffer(samples, input.sampleRate, { causal: true, preset: expected.preset });
    expect(frames.map((f) => Math.round(f.time * input.sampleRate))).toEqual(expected.frames.end);
    // Opting in leaves the paper's three weights bit-exact.
    expect(frames.map((f) => [f.kiss, f.lipsClosed, f.mouthOpen])).toEqual(
      plain.map((f) => [f.kiss, f.lipsClosed, f.mouthOpen]),
    );
    expect(plain.every((f) => f.vowels === undefined)).toBe(true);
    expectVowels(frames, expected.frames.vowels);
  });

  it.each(manifest.vocalTract)('%s: formant spacing and γ estimate', (file) => {
    const expected = load(file);
    const input = load(expected.input);
    const sampleRate = input.sampleRate as number;
    const samples = Float32Array.from(input.samples as number[]);
    const options = resolveOptions({ preset: 'default', includeSpectrum: true });
    const frames = analyzeBuffer(samples, sampleRate, {
      causal: true,
      preset: 'default',
      includeEnergies: true,
      includeSpectrum: true,
    });
    expect(frames.map((f) => Math.round(f.time * sampleRate))).toEqual(expected.frames.end);
    const hop = 1 / (options.frameRate as number);
    const model = new DefaultModel(options, sampleRate, hop);
    const length = model.historyLength;
    expect([length, model.fftSize]).toEqual([expected.windowLength, expected.fftSize]);
    const fft = new RealFft(model.fftSize);
    const block = new Float64Array(model.fftSize);
    const power = new Float64Array(model.fftSize >> 1);
    const spacing = new FormantSpacing(sampleRate / model.fftSize, model.fftSize >> 1);
    expect(spacing.topBin).toBe(expected.topBin);
    const estimator = new VocalTractEstimator();
    const t = DEFAULT_MODEL_TUNING;
    const stages = expected.frames as {
      formantSpacing: (number | null)[];
      formants: (number[] | null)[];
      vowel: boolean[];
      gamma: number[];
    };
    frames.forEach((frame, i) => {
      const end = expected.frames.end[i] as number;
      block.fill(0);
      for (let n = 0; n < length; n++) {
        const at = end - length + n;
        const w = 0.5 - 0.5 * Math.cos((2 * Math.PI * (n + 0.5)) / length);
        block[n] = at >= 0 ? (samples[at] as number) * w : 0;
      }
      fft.power(block, power);
      const scale = 4 / (length * length);
      for (let k = 0; k < power.length; k++) power[k] = (power[k] as number) * scale;
      // The rebuilt spectrum is the model's own, bin for bin.
      expect(Array.from(power, (p) => 10 * Math.log10(p + 1e-14))).toEqual(Array.from(frame.spectrum as Float64Array));
      const dF = spacing.measure(power);
      const want = stages.formantSpacing[i] ?? null;
      if (want === null) expect(dF, `formantSpacing@${i}`).toBeNaN();
      else {
        expectClose([dF], [want], tolerances['formantSpacing'] as number, `formantSpacing@${i}`);
        expectClose(
          spacing.formants,
          stages.formants[i] as number[],
          tolerances['formants'] as number,
          `formants@${i}`,
        );
      }
      const energies = frame.energies as Float64Array;
      const openLevel = clamp01(((energies[1] as number) + t.openRangeDb) / t.openRangeDb);
      const vowel = (energies[4] as number) >= t.vowelGate && openLevel >= t.vowelLevel;
      expect(vowel, `vowel@${i}`).toBe(stages.vowel[i]);
      // The inputs are too short for the settled regime (generate.mjs checks it): every vowel frame counts.
      if (vowel) estimator.addSpacing(dF, hop);
      expectClose([estimator.gamma], [stages.gamma[i] as number], tolerances['gammaEstimate'] as number, `gamma@${i}`);
    });
  });
});
