import { describe, expect, it, vi } from 'vitest';
import { analyzeBuffer, LipSyncEngine, type LipSyncFrame, LipSyncError, resolveOptions } from '../../src/core/index.js';
import {
  paperBandBins,
  DEFAULT_MODEL_TUNING,
  FormantSpacing,
  RealFft,
  REFERENCE_FORMANT_SPACING_HZ,
  VOCAL_TRACT_ESTIMATION,
  VocalTractEstimator,
} from '../../src/core/dsp.js';
import { readWav } from '../helpers/wav.js';

const SPEED_OF_SOUND = VOCAL_TRACT_ESTIMATION.speedOfSoundCmPerS;

/**
 * A sustained vowel: harmonics of f0 (falling 6 dB/octave: a glottal source with lip radiation) through a cascade of
 * second-order resonances at the given formants (bandwidth 80 Hz each).
 */
function vowel(formants: readonly number[], f0: number, sampleRate: number, seconds: number): Float32Array {
  const out = new Float32Array(Math.round(seconds * sampleRate));
  const harmonics: { hz: number; amplitude: number; phase: number }[] = [];
  for (let k = 1; k * f0 < sampleRate / 2 - 200; k++) {
    const hz = k * f0;
    let gain = 1 / k;
    for (const formant of formants) {
      const ratio = hz / formant;
      gain /= Math.hypot(1 - ratio * ratio, (hz * 80) / (formant * formant));
    }
    harmonics.push({ hz, amplitude: gain, phase: (k * k * 0.7) % (2 * Math.PI) });
  }
  let peak = 0;
  for (let n = 0; n < out.length; n++) {
    let sum = 0;
    for (const h of harmonics) sum += h.amplitude * Math.sin((2 * Math.PI * h.hz * n) / sampleRate + h.phase);
    out[n] = sum;
    peak = Math.max(peak, Math.abs(sum));
  }
  for (let n = 0; n < out.length; n++) out[n] = ((out[n] as number) / peak) * 0.5;
  return out;
}

/** Formants of a uniform tube of `lengthCm` closed at one end: Fn = (2n − 1)·c / 4L. */
function tube(lengthCm: number, count = 5): number[] {
  return Array.from({ length: count }, (_, i) => ((2 * i + 1) * SPEED_OF_SOUND) / (4 * lengthCm));
}

/** The default model's view of a frame: a 16 ms Hann window, zero-padded, power spectrum. */
function framePower(samples: Float32Array, sampleRate: number, start: number): { power: Float64Array; binHz: number } {
  const length = Math.round(sampleRate * 0.016);
  let size = 32;
  while (size < length) size *= 2;
  const input = new Float64Array(size);
  for (let n = 0; n < length; n++) {
    input[n] = (samples[start + n] as number) * (0.5 - 0.5 * Math.cos((2 * Math.PI * (n + 0.5)) / length));
  }
  const power = new Float64Array(size / 2);
  new RealFft(size).power(input, power);
  return { power, binHz: sampleRate / size };
}

describe('FormantSpacing', () => {
  for (const sampleRate of [16000, 44100]) {
    for (const [who, lengthCm, f0] of [
      ['a man', 17.5, 110],
      ['a woman', 14.5, 200],
      ['a child', 12, 260],
    ] as const) {
      it(`reads the formant spacing of ${who}'s neutral vowel (${lengthCm} cm, f0 ${f0} Hz) at ${sampleRate} Hz`, () => {
        const samples = vowel(tube(lengthCm), f0, sampleRate, 0.2);
        const { power, binHz } = framePower(samples, sampleRate, Math.round(sampleRate * 0.05));
        const spacing = new FormantSpacing(binHz, power.length);
        const measured = spacing.measure(power);
        const expected = SPEED_OF_SOUND / (2 * lengthCm);
        expect(Math.abs(measured / expected - 1)).toBeLessThan(0.06);
        const formants = [...spacing.formants];
        tube(lengthCm, 3).forEach((hz, i) => expect(Math.abs((formants[i] as number) / hz - 1)).toBeLessThan(0.1));
      });
    }
  }

  it('scales with the voice: the same vowel with every formant 25 % higher reads a 25 % wider spacing', () => {
    const sampleRate = 22050;
    const open = [730, 1090, 2440, 3400, 4200];
    const low = vowel(open, 120, sampleRate, 0.2);
    const high = vowel(
      open.map((hz) => hz * 1.25),
      150,
      sampleRate,
      0.2,
    );
    const measure = (samples: Float32Array) => {
      const { power, binHz } = framePower(samples, sampleRate, 1000);
      return new FormantSpacing(binHz, power.length).measure(power);
    };
    expect(measure(high) / measure(low)).toBeCloseTo(1.25, 1);
  });

  it('returns NaN for silence and for a spectrum without three formants', () => {
    const spacing = new FormantSpacing(43.07, 512);
    expect(spacing.measure(new Float64Array(512))).toBeNaN();
    const flat = new Float64Array(512).fill(1);
    expect(spacing.measure(flat)).toBeNaN();
  });
});

describe('VocalTractEstimator', () => {
  const hop = 0.01;
  let state = 7;
  const random = () => {
    state = (Math.imul(state, 1664525) + 1013904223) >>> 0;
    return state / 2 ** 32;
  };

  it('starts at exactly γ = 1 and ignores non-finite spacings', () => {
    const estimator = new VocalTractEstimator();
    expect(estimator.gamma).toBe(1);
    estimator.addSpacing(Number.NaN, hop);
    estimator.addSpacing(Number.POSITIVE_INFINITY, hop);
    estimator.addSpacing(-5, hop);
    expect(estimator.gamma).toBe(1);
  });

  it('converges within a second of vowels despite 30 % misread frames, and then holds still', () => {
    const estimator = new VocalTractEstimator();
    const target = 1.3;
    const history: number[] = [];
    for (let i = 0; i < 400; i++) {
      const misread = random() < 0.3;
      const gamma = misread ? 0.7 + random() * 0.9 : target * (1 + 0.16 * (random() - 0.5));
      estimator.addSpacing(gamma * REFERENCE_FORMANT_SPACING_HZ, hop);
      history.push(estimator.gamma);
    }
    expect(Math.abs((history[99] as number) / target - 1)).toBeLessThan(0.06);
    const settled = history.slice(300);
    expect(Math.abs((settled[settled.length - 1] as number) / target - 1)).toBeLessThan(0.04);
    expect(Math.max(...settled) - Math.min(...settled)).toBeLessThan(0.03);
  });

  it('follows a new speaker within its memory, and forgets everything on reset', () => {
    const estimator = new VocalTractEstimator();
    for (let i = 0; i < 500; i++) estimator.addSpacing(1.2 * REFERENCE_FORMANT_SPACING_HZ, hop);
    expect(estimator.gamma).toBeCloseTo(1.2, 1);
    const framesOfMemory = VOCAL_TRACT_ESTIMATION.memorySeconds / hop;
    for (let i = 0; i < framesOfMemory; i++) estimator.addSpacing(0.9 * REFERENCE_FORMANT_SPACING_HZ, hop);
    expect(estimator.gamma).toBeCloseTo(0.9, 1);
    estimator.reset();
    expect(estimator.gamma).toBe(1);
  });

  it('stays inside its range for voices beyond it', () => {
    const estimator = new VocalTractEstimator();
    for (let i = 0; i < 300; i++) estimator.addSpacing(5 * REFERENCE_FORMANT_SPACING_HZ, hop);
    expect(estimator.gamma).toBeLessThanOrEqual(VOCAL_TRACT_ESTIMATION.gammaRange[1]);
    expect(estimator.gamma).toBeGreaterThan(1.5);
  });
});

describe('automatic γ in the default model', () => {
  const speech = readWav(new URL('../fixtures/speech-22050.wav', import.meta.url));
  const finalGamma = (sampleRate: number, vocalTract?: number | 'auto') => {
    const frames = analyzeBuffer(speech.samples, sampleRate, {
      preset: 'default',
      includeEnergies: true,
      ...(vocalTract === undefined ? {} : { vocalTract }),
    });
    return frames.map((frame) => frame.energies?.[5] as number);
  };

  it('is the default preset’s: γ leaves 1 once vowels are heard and stays within the adult range on real speech', () => {
    expect(resolveOptions({ preset: 'default' }).vocalTract).toBe('auto');
    const gammas = finalGamma(speech.sampleRate);
    expect(gammas[0]).toBe(1);
    const last = gammas[gammas.length - 1] as number;
    expect(last).not.toBe(1);
    expect(last).toBeGreaterThan(0.75);
    expect(last).toBeLessThan(1.35);
  });

  it('tracks a shorter vocal tract: the same speech with every frequency 25 % higher gets a γ about 25 % higher', () => {
    const original = finalGamma(speech.sampleRate);
    const raised = finalGamma(speech.sampleRate * 1.25);
    const ratio = (raised[raised.length - 1] as number) / (original[original.length - 1] as number);
    expect(ratio).toBeGreaterThan(1.12);
    expect(ratio).toBeLessThan(1.35);
  });

  it('takes a number as an override that stays put', () => {
    const gammas = finalGamma(speech.sampleRate, 1.1);
    expect(new Set(gammas)).toEqual(new Set([1.1]));
  });

  it('keeps what it has heard through an override: setOptions back to auto resumes the estimate, not 1', () => {
    const engine = new LipSyncEngine(speech.sampleRate, { preset: 'default', includeEnergies: true });
    let gamma = Number.NaN;
    const onFrame = (frame: LipSyncFrame) => void (gamma = frame.energies?.[5] as number);
    const half = Math.floor(speech.samples.length / 2);
    engine.push(speech.samples.subarray(0, half), onFrame);
    const heard = gamma;
    expect(heard).not.toBe(1);
    engine.setOptions({ vocalTract: 1.3 });
    engine.push(speech.samples.subarray(half), onFrame);
    expect(gamma).toBe(1.3);
    engine.setOptions({ vocalTract: 'auto' });
    engine.push(new Float32Array(441), onFrame);
    // The bands follow the estimate in steps of gammaStep, so the γ in use before may trail it by less than one.
    expect(Math.abs(gamma - heard)).toBeLessThanOrEqual(DEFAULT_MODEL_TUNING.gammaStep);
    engine.reset();
    engine.push(new Float32Array(441), onFrame);
    expect(gamma).toBe(1);
  });

  it('once a second of vowels has given formants, measures one vowel frame per 40 ms and holds the same estimate', () => {
    const long = new Float32Array(speech.samples.length * 5);
    for (let i = 0; i < 5; i++) long.set(speech.samples, i * speech.samples.length);
    const tuning = DEFAULT_MODEL_TUNING as unknown as Record<string, number>;
    const run = (intervalMs: number) => {
      const saved = tuning['gammaSettledIntervalMs'] as number;
      tuning['gammaSettledIntervalMs'] = intervalMs;
      // Each γ measurement hands one frame's spacing to the estimator (the kiss and the vowels read formants on
      // every speech frame with a reader of their own, which this does not count).
      const measure = vi.spyOn(VocalTractEstimator.prototype, 'addSpacing');
      try {
        const frames = analyzeBuffer(long, speech.sampleRate, { preset: 'default', includeEnergies: true });
        return { calls: measure.mock.calls.length, gamma: frames[frames.length - 1]?.energies?.[5] as number };
      } finally {
        measure.mockRestore();
        tuning['gammaSettledIntervalMs'] = saved;
      }
    };
    const everyFrame = run(10);
    const settled = run(DEFAULT_MODEL_TUNING.gammaSettledIntervalMs);
    expect(settled.calls).toBeLessThan(everyFrame.calls * 0.45);
    expect(Math.abs(settled.gamma - everyFrame.gamma)).toBeLessThan(0.03);
  });

  it("gives the paper's band bins a number only: paperBandBins refuses γ 'auto' with a prefixed message", () => {
    const paper = resolveOptions({ preset: 'paper-male' });
    expect([...paperBandBins(paper, 44100)]).toEqual([0, 9, 13, 56, 111]);
    const auto = resolveOptions({ preset: 'default' });
    expect(() => paperBandBins(auto, 44100)).toThrow(/^lipsync-live: vocalTract 'auto' needs the default model$/);
  });

  it('refuses auto for the paper presets with a prefixed message', () => {
    expect(() => resolveOptions({ preset: 'paper', vocalTract: 'auto' })).toThrow(LipSyncError);
    expect(() => resolveOptions({ preset: 'paper-male', vocalTract: 'auto' })).toThrow(
      /^lipsync-live: vocalTract 'auto' needs the default model \(preset "paper-male"/,
    );
    expect(() => resolveOptions({ preset: 'default', vocalTract: 'autom' as 'auto' })).toThrow(/vocalTract must be/);
  });
});

const SPECTRUM_RATE = 44100;
const SIZE = 1024;
const BIN_HZ = SPECTRUM_RATE / SIZE;

/** Power spectrum of `resonances` (Hz), each a Lorentzian 80 Hz wide, over a floor of 1e-6. */
function resonances(...centres: number[]): Float64Array {
  return Float64Array.from({ length: SIZE / 2 }, (_, k) =>
    centres.reduce((sum, centre) => sum + 1 / (1 + ((k * BIN_HZ - centre) / 80) ** 2), 1e-6),
  );
}

/** Power spectrum of a 440 Hz sine, amplitude 0.5, through the default model's 16 ms Hann window (706 samples). */
function sine(): Float64Array {
  const length = Math.round(0.016 * SPECTRUM_RATE);
  const power = new Float64Array(SIZE / 2);
  for (let k = 0; k < power.length; k++) {
    let re = 0;
    let im = 0;
    for (let n = 0; n < length; n++) {
      const x = 0.5 * Math.sin((2 * Math.PI * 440 * n) / SPECTRUM_RATE);
      const w = 0.5 - 0.5 * Math.cos((2 * Math.PI * (n + 0.5)) / length);
      re += x * w * Math.cos((2 * Math.PI * k * n) / SIZE);
      im -= x * w * Math.sin((2 * Math.PI * k * n) / SIZE);
    }
    power[k] = re * re + im * im;
  }
  return power;
}

describe('FormantSpacing on made-up spectra', () => {
  it('reads the spacing of a uniform tube, Fn = (n − ½)·1300 Hz', () => {
    const spacing = new FormantSpacing(BIN_HZ, SIZE / 2);
    expect(spacing.measure(resonances(650, 1950, 3250, 4550))).toBeCloseTo(1300, -2);
  });

  it('keeps the formants of the last frame that had three when a frame has fewer', () => {
    const spacing = new FormantSpacing(BIN_HZ, SIZE / 2);
    spacing.measure(resonances(650, 1950, 3250, 4550));
    const three = Array.from(spacing.formants);
    expect(spacing.measure(sine())).toBeNaN();
    expect(Array.from(spacing.formants)).toEqual(three);
  });
});
