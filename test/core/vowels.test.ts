import { readFileSync } from 'node:fs';
import { describe, expect, it, vi } from 'vitest';
import {
  analyzeBuffer,
  copyFrame,
  LipSyncEngine,
  LipSyncError,
  VOWEL_NAMES,
  type LipSyncFrame,
  type VowelName,
} from '../../src/core/index.js';
import { FormantSpacing, FormantTracker, RealFft, VOWEL_TUNING, VowelEstimator } from '../../src/core/dsp.js';
import { readWav } from '../helpers/wav.js';

/** Peterson & Barney's (1952) mean formants of men, in Hz: father, beat, boot, bet, bought. */
const MEN: Record<VowelName, [number, number, number]> = {
  a: [730, 1090, 2440],
  i: [270, 2290, 3010],
  u: [300, 870, 2240],
  e: [530, 1840, 2480],
  o: [570, 840, 2410],
};

/**
 * A sequence of steady vowels, each `seconds` long with 10 ms fades and `gap` s of digital silence before it:
 * harmonics of f0 below 5 kHz shaped by three resonances (bandwidths 80/120/180 Hz), every formant × `scale`.
 */
function vowels(sampleRate: number, order: VowelName[], scale: number, f0: number, seconds = 0.25, gap = 0.1) {
  const vowel = Math.round(seconds * sampleRate);
  const pause = Math.round(gap * sampleRate);
  const out = new Float32Array((vowel + pause) * order.length + pause);
  const ramp = Math.round(0.01 * sampleRate);
  order.forEach((name, index) => {
    const formants = MEN[name].map((f) => f * scale);
    const at = pause + index * (vowel + pause);
    for (let h = 1; h * f0 < Math.min(5000, sampleRate / 2); h++) {
      const f = h * f0;
      const gain = formants.reduce((g, centre, n) => g + 1 / (1 + ((f - centre) / [80, 120, 180][n]!) ** 2), 0) / h;
      for (let i = 0; i < vowel; i++) out[at + i]! += 0.05 * gain * Math.sin((2 * Math.PI * f * i) / sampleRate);
    }
    for (let i = 0; i < vowel; i++) out[at + i]! *= Math.min(1, i / ramp, (vowel - 1 - i) / ramp);
  });
  return { samples: out, starts: order.map((_, index) => (pause + index * (vowel + pause)) / sampleRate), seconds };
}

const argmax = (v: Record<VowelName, number>) =>
  VOWEL_NAMES.reduce((best, name) => (v[name] > v[best] ? name : best), 'a' as VowelName);

/** The mean vowel weights over [from, to) s of live frames. */
function meanOver(frames: LipSyncFrame[], from: number, to: number): Record<VowelName, number> {
  const inside = frames.filter((f) => f.time >= from && f.time < to);
  const mean = { a: 0, i: 0, u: 0, e: 0, o: 0 };
  for (const f of inside) for (const name of VOWEL_NAMES) mean[name] += (f.vowels as Record<VowelName, number>)[name];
  for (const name of VOWEL_NAMES) mean[name] /= inside.length;
  return mean;
}

describe('the vowel weights of the default model', () => {
  const order: VowelName[] = ['a', 'i', 'u', 'e', 'o', 'a', 'e', 'i', 'o', 'u'];

  it('name every vowel of a man’s formants at 16 kHz once γ has settled, and the front and open ones at once', () => {
    const speech = vowels(16000, order, 1, 120);
    const frames = analyzeBuffer(speech.samples, 16000, { preset: 'default', causal: true });
    const named = speech.starts.map((start) => argmax(meanOver(frames, start + 0.08, start + speech.seconds - 0.03)));
    // The first /o/ comes while γ still leans on the first three vowels (0.87 here, a man's is about 0.97).
    expect(named.slice(5)).toEqual(order.slice(5));
    expect(named.slice(0, 5).filter((_, i) => ['a', 'i', 'e'].includes(order[i] as string))).toEqual(['a', 'i', 'e']);
  });

  it('name the six vowels of the child-like voice of the test vectors (formants 30 % above a man’s): γ takes the scale away', () => {
    // test-vectors/inputs/child-vowels.json: /a i o e a u/, 0.17 s each after 50 ms of silence, at 44.1 kHz.
    const input = JSON.parse(
      readFileSync(new URL('../../test-vectors/inputs/child-vowels.json', import.meta.url), 'utf8'),
    ) as { sampleRate: number; samples: number[] };
    const frames = analyzeBuffer(Float32Array.from(input.samples), input.sampleRate, {
      preset: 'default',
      causal: true,
      includeEnergies: true,
    });
    const named = [0, 1, 2, 3, 4, 5].map((i) => {
      const start = 0.05 + i * 0.22;
      return argmax(meanOver(frames, start + 0.06, start + 0.15));
    });
    expect(named).toEqual(['a', 'i', 'o', 'e', 'a', 'u']);
    expect(frames[frames.length - 1]?.features?.vocalTract).toBeGreaterThan(1.1);
  });

  it('name the front and open vowels of a man on an 8 kHz telephone line', () => {
    const speech = vowels(8000, order, 1, 110);
    const frames = analyzeBuffer(speech.samples, 8000, { preset: 'default', causal: true });
    const named = speech.starts.map((start) => argmax(meanOver(frames, start + 0.08, start + speech.seconds - 0.03)));
    // Below 4 kHz the close F1 and F2 of these synthetic back vowels merge into one LPC peak (the README's
    // telephone figures: /u o/ recall about 0.7 on recorded speech); /a i e/ keep theirs.
    const front = order.flatMap((name, i) => (['a', 'i', 'e'].includes(name) ? [named[i]] : []));
    expect(front).toEqual(order.filter((name) => ['a', 'i', 'e'].includes(name)));
  });

  it('are all 0 in silence and sum to the voiced level in a vowel, each in [0, 1]', () => {
    const speech = vowels(16000, ['a', 'i'], 1, 120);
    const frames = analyzeBuffer(speech.samples, 16000, { preset: 'default', causal: true });
    const sum = (f: LipSyncFrame) => VOWEL_NAMES.reduce((s, n) => s + (f.vowels as Record<VowelName, number>)[n], 0);
    // The first 100 ms are digital silence; the frames there have not heard anything.
    for (const f of frames.filter((f) => f.time < 0.1)) expect(sum(f)).toBe(0);
    // 80–100 ms into the pause between the two vowels: the level's release (18 ms) has run four time constants.
    for (const f of frames.filter((f) => f.time > 0.43 && f.time < 0.45)) expect(sum(f)).toBeLessThan(0.02);
    for (const f of frames) {
      for (const n of VOWEL_NAMES) {
        const v = (f.vowels as Record<VowelName, number>)[n];
        expect(v).toBeGreaterThanOrEqual(0);
        expect(v).toBeLessThanOrEqual(1);
      }
      expect(sum(f)).toBeLessThanOrEqual(1 + 1e-12);
    }
    const inVowel = frames.filter((f) => f.time > 0.18 && f.time < 0.3);
    expect(Math.min(...inVowel.map(sum))).toBeGreaterThan(0.9);
  });

  it('hold one vowel through a steady vowel (no flicker between neighbours)', () => {
    const speech = vowels(22050, ['e', 'o'], 1, 130, 0.4);
    const frames = analyzeBuffer(speech.samples, 22050, { preset: 'default', causal: true });
    for (const [index, start] of speech.starts.entries()) {
      const steady = frames.filter((f) => f.time >= start + 0.05 && f.time < start + 0.37);
      const named = new Set(steady.map((f) => argmax(f.vowels as Record<VowelName, number>)));
      expect([...named]).toEqual([['e', 'o'][index]]);
    }
  });

  it('rise and fall with the attack/release of the table (a one-frame crossfade at 100 frames/s)', () => {
    expect([VOWEL_TUNING.attackMs, VOWEL_TUNING.releaseMs]).toEqual([5, 10]);
    const speech = vowels(16000, ['a', 'i'], 1, 120, 0.25, 0);
    const frames = analyzeBuffer(speech.samples, 16000, { preset: 'default', causal: true });
    // The /a/ → /i/ switch: the /i/ share passes a half within three frames of the first frame where it leads.
    const lead = frames.findIndex((f) => f.time > 0.3 && (f.vowels as Record<VowelName, number>).i > 0.05);
    const share = (f: LipSyncFrame) => {
      const v = f.vowels as Record<VowelName, number>;
      return v.i / VOWEL_NAMES.reduce((s, n) => s + v[n], 0);
    };
    expect(lead).toBeGreaterThan(0);
    expect(share(frames[lead + 3] as LipSyncFrame)).toBeGreaterThan(0.5);
  });
});

describe('the option vowels', () => {
  const speech = vowels(16000, ['a', 'u'], 1, 120);

  it('is on under the default model and off under the paper model, whose weights it leaves bit-exact', () => {
    expect(analyzeBuffer(speech.samples, 16000, { preset: 'default' })[30]?.vowels).toBeDefined();
    expect(analyzeBuffer(speech.samples, 16000, { preset: 'default', vowels: false })[30]?.vowels).toBeUndefined();
    const paper = analyzeBuffer(speech.samples, 16000, { preset: 'paper', causal: true });
    const opted = analyzeBuffer(speech.samples, 16000, { preset: 'paper', causal: true, vowels: true });
    expect(paper.every((f) => f.vowels === undefined)).toBe(true);
    expect(opted.map((f) => [f.time, f.kiss, f.lipsClosed, f.mouthOpen])).toEqual(
      paper.map((f) => [f.time, f.kiss, f.lipsClosed, f.mouthOpen]),
    );
  });

  it('under the paper model, opted in, reads the vowels of recorded speech from the same audio', () => {
    const { sampleRate, samples } = readWav(new URL('../fixtures/speech-22050.wav', import.meta.url));
    const frames = analyzeBuffer(samples, sampleRate, { preset: 'paper', vowels: true, causal: true });
    // "Bob bought a blue balloon for his mom": mostly /o/ (bought, for, mom, Bob) and /u/ (blue, balloon).
    const led = { a: 0, i: 0, u: 0, e: 0, o: 0 };
    for (const f of frames) {
      const best = argmax(f.vowels as Record<VowelName, number>);
      if ((f.vowels as Record<VowelName, number>)[best] > 0.3) led[best]++;
    }
    expect(led.o + led.u).toBeGreaterThan(0.5 * frames.length);
    expect(led.i).toBeLessThan(led.o);
  });

  it('can be switched while running, and copyFrame copies the weights', () => {
    const engine = new LipSyncEngine(16000, { preset: 'default' });
    let last: LipSyncFrame | null = null;
    engine.push(speech.samples.subarray(0, 4000), (frame) => {
      last = copyFrame(frame);
    });
    const kept = last as unknown as LipSyncFrame;
    expect(kept.vowels).toBeDefined();
    const before = { ...kept.vowels };
    engine.push(speech.samples.subarray(4000, 6000), () => undefined);
    expect(kept.vowels).toEqual(before);
    engine.setOptions({ vowels: false });
    let seen: boolean | null = null;
    engine.push(speech.samples.subarray(6000, 6400), (frame) => {
      seen = frame.vowels !== undefined;
    });
    expect(seen).toBe(false);
    engine.setOptions({ vowels: true });
    engine.push(speech.samples.subarray(6400, 6800), (frame) => {
      seen = frame.vowels !== undefined;
    });
    expect(seen).toBe(true);
  });

  it('refuses anything but true or false with a prefixed message', () => {
    expect(() => new LipSyncEngine(16000, { vowels: 'yes' as unknown as boolean })).toThrow(LipSyncError);
    expect(() => new LipSyncEngine(16000, { vowels: 1 as unknown as boolean })).toThrow(
      /^lipsync-live: vowels must be true or false \(got 1\)/,
    );
  });
});

describe('band-limited voices at wideband rates', () => {
  /** Runs a VowelEstimator over 16 ms Hann windows every 10 ms of a test-vector input; returns it. */
  function readInput(name: string): VowelEstimator {
    const input = JSON.parse(
      readFileSync(new URL(`../../test-vectors/inputs/${name}.json`, import.meta.url), 'utf8'),
    ) as { sampleRate: number; samples: number[] };
    const rate = input.sampleRate;
    const length = Math.round(0.016 * rate);
    const size = 1024;
    const fft = new RealFft(size);
    const block = new Float64Array(size);
    const power = new Float64Array(size >> 1);
    const estimator = new VowelEstimator(rate, size);
    estimator.setRates(0.01, 1, 1);
    for (let end = length; end <= input.samples.length; end += Math.round(0.01 * rate)) {
      for (let n = 0; n < length; n++) {
        block[n] =
          (input.samples[end - length + n] as number) * (0.5 - 0.5 * Math.cos((2 * Math.PI * (n + 0.5)) / length));
      }
      fft.power(block, power, size >> 1, 4 / (length * length));
      let sum = 0;
      for (const p of power) sum += p;
      estimator.analyse(power, 1, 0, 1, sum > 1e-9 ? 1 : 0);
    }
    return estimator;
  }

  it('read a voice with nothing above 3.4 kHz at 48 kHz with the narrow-band reader, a wideband voice without', () => {
    const telephone = readInput('telephone-vowels-48k');
    expect(telephone.bandRatio).toBeLessThan(VOWEL_TUNING.bandLimitedBelowDb);
    expect(telephone.bandLimited).toBe(true);
    const wideband = readInput('child-vowels');
    expect(wideband.bandRatio).toBeGreaterThan(VOWEL_TUNING.bandLimitedBelowDb);
    expect(wideband.bandLimited).toBe(false);
  });
});

describe('the formant tracker', () => {
  const rate = 16000;
  const size = 512;
  const length = Math.round(0.016 * rate);
  /** Power spectra of 16 ms Hann windows every 10 ms of `samples`. */
  function spectra(samples: Float32Array): Float64Array[] {
    const fft = new RealFft(size);
    const block = new Float64Array(size);
    const out: Float64Array[] = [];
    for (let end = length; end <= samples.length; end += 160) {
      for (let n = 0; n < length; n++) {
        block[n] = (samples[end - length + n] as number) * (0.5 - 0.5 * Math.cos((2 * Math.PI * (n + 0.5)) / length));
      }
      const power = new Float64Array(size >> 1);
      fft.power(block, power, size >> 1, 4 / (length * length));
      out.push(power);
    }
    return out;
  }

  it('reads F1 F2 F3 of a speech frame, marks it fresh, and keeps them (not fresh) on frames below measureGate', () => {
    const { samples } = vowels(rate, ['a'], 1, 120, 0.3, 0.05);
    const frames = spectra(samples);
    const tracker = new FormantTracker(rate, size);
    tracker.setHop(0.01);
    expect([...tracker.formants]).toEqual([0, 0, 0]);
    expect(tracker.measure(frames[20] as Float64Array, 1)).toBe(true);
    expect(tracker.fresh).toBe(true);
    const [f1, f2, f3] = tracker.formants as unknown as [number, number, number];
    // Peterson & Barney's /ɑ/: 730, 1090, 2440 Hz (the LPC envelope of a 120 Hz voice reads them within 15 %).
    expect(Math.abs(f1 / 730 - 1)).toBeLessThan(0.15);
    expect(Math.abs(f2 / 1090 - 1)).toBeLessThan(0.15);
    expect(Math.abs(f3 / 2440 - 1)).toBeLessThan(0.15);
    const kept = [...tracker.formants];
    expect(tracker.measure(frames[21] as Float64Array, VOWEL_TUNING.measureGate - 0.01)).toBe(false);
    expect(tracker.fresh).toBe(false);
    expect([...tracker.formants]).toEqual(kept);
  });

  it("gives its full reader's formant spacing of a speech frame, as a reader of the same order and band reads it", () => {
    const { samples } = vowels(rate, ['a'], 1, 120, 0.3, 0.05);
    const frames = spectra(samples);
    const tracker = new FormantTracker(rate, size);
    tracker.setHop(0.01);
    expect(tracker.wideSpacing).toBeNull();
    const same = new FormantSpacing(rate / size, size >> 1);
    expect([tracker.wideReader.order, tracker.wideReader.topBin]).toEqual([same.order, same.topBin]);
    for (const frame of frames.slice(15, 25)) {
      tracker.measure(frame, 1);
      expect(tracker.wideSpacing).toBe(same.measure(frame));
    }
    expect(tracker.measure(frames[21] as Float64Array, VOWEL_TUNING.measureGate - 0.01)).toBe(false);
    expect(tracker.wideSpacing).toBeNull();
  });

  it("lends the default model's γ estimator its reading: with γ auto, one reader measures the frames", () => {
    // A short vocal tract (formants × 1.2): the estimate has to move off γ = 1, so the estimator did get spacings.
    const { samples } = vowels(rate, ['a', 'u', 'i', 'e', 'o', 'a'], 1.2, 220);
    const measure = vi.spyOn(FormantSpacing.prototype, 'measure');
    try {
      const frames = analyzeBuffer(samples, rate, { preset: 'default', vocalTract: 'auto', includeEnergies: true });
      expect(measure.mock.calls.length).toBeGreaterThan(50);
      expect(new Set(measure.mock.contexts).size).toBe(1);
      expect(frames.at(-1)?.features?.vocalTract).toBeGreaterThan(1.05);
    } finally {
      measure.mockRestore();
    }
  });

  it('is read once per frame by the default model, for its kiss and its vowel stage alike', () => {
    const { samples } = vowels(rate, ['a', 'u', 'i'], 1, 120);
    const count = (vowelsOn: boolean) => {
      const measure = vi.spyOn(FormantSpacing.prototype, 'measure');
      try {
        // γ fixed: its own estimator reads formants too, and is not what is counted here.
        analyzeBuffer(samples, rate, { preset: 'default', vocalTract: 1, vowels: vowelsOn });
        return measure.mock.calls.length;
      } finally {
        measure.mockRestore();
      }
    };
    const withVowels = count(true);
    expect(withVowels).toBeGreaterThan(50);
    expect(count(false)).toBe(withVowels);
  });
});
