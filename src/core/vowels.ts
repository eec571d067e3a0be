import { clamp01, type LipWeights } from './rules.js';
import { RealFft } from './fft.js';
import { FormantSpacing, VOCAL_TRACT_ESTIMATION } from './vocal-tract.js';
import { VOWELS_TABLE } from './tables/vowels.js';

/**
 * The vowel stage's constants (prototypes, weights, time constants). Data: `src/core/tables/vowels.json`, which the
 * Python twin reads too; each constant is documented there.
 */
export const VOWEL_TUNING: typeof VOWELS_TABLE = VOWELS_TABLE;

/** The five vowel classes, in the order of the VRM expressions `aa ih ou ee oh`. */
export const VOWEL_NAMES = ['a', 'i', 'u', 'e', 'o'] as const;
/** One of {@link VOWEL_NAMES}. */
export type VowelName = (typeof VOWEL_NAMES)[number];

/**
 * Five vowel weights, each in [0, 1]: how much the mouth shows each vowel. Their sum is the voiced level (0 in
 * silence and on closed lips, up to 1 in a vowel), split between the vowels by the formants.
 */
export interface VowelWeights {
  /** The /a/ of "father", "cat", "nut"; Spanish a (VRM `aa`, Oculus `viseme_aa`). */
  a: number;
  /** The /i/ of "beat", "bit"; Spanish i (VRM `ih`, Oculus `viseme_I`). */
  i: number;
  /** The /u/ of "food", "book"; Spanish u (VRM `ou`, Oculus `viseme_U`). */
  u: number;
  /** The /e/ of "bed", "bait"; Spanish e (VRM `ee`, Oculus `viseme_E`). */
  e: number;
  /** The /o/ of "thought", "go"; Spanish o (VRM `oh`, Oculus `viseme_O`). */
  o: number;
}

/**
 * Five vowel weights as the engine keeps them. A class of its own, not an object literal: V8 shares one hidden class
 * among all plain objects with the keys a i u e o, and the tables' vowel prototypes (objects under those keys) make
 * it store every number there as a new heap object, a few allocations per frame.
 */
class VowelValues implements VowelWeights {
  a = 0;
  i = 0;
  u = 0;
  e = 0;
  o = 0;
}

/** All five weights 0 (a new object). */
export function silentVowels(): VowelWeights {
  return new VowelValues();
}

/**
 * @internal Copies five vowel weights into `into` and returns it. Property by property: a loop over
 * {@link VOWEL_NAMES} reads and writes by a computed key, which boxes every number on the way.
 */
export function copyVowels(from: Readonly<VowelWeights>, into: VowelWeights): VowelWeights {
  into.a = from.a;
  into.i = from.i;
  into.u = from.u;
  into.e = from.e;
  into.o = from.o;
  return into;
}

/** @internal Writes `from + (to − from)·share` of each vowel weight into `into` (share 0 … 1) and returns it. */
export function mixVowels(
  from: Readonly<VowelWeights>,
  to: Readonly<VowelWeights>,
  share: number,
  into: VowelWeights,
): VowelWeights {
  into.a = from.a + (to.a - from.a) * share;
  into.i = from.i + (to.i - from.i) * share;
  into.u = from.u + (to.u - from.u) * share;
  into.e = from.e + (to.e - from.e) * share;
  into.o = from.o + (to.o - from.o) * share;
  return into;
}

const PROTOTYPES = VOWEL_NAMES.map((name) => {
  const p = VOWEL_TUNING.prototypes[name];
  return { logF1: Math.log(p.f1Hz), logF2: Math.log(p.f2Hz), rounding: p.rounding };
});

/**
 * The formants of the speech frames, read from each frame's power spectrum by an LPC envelope
 * ({@link FormantSpacing}), with the reader chosen for the voice's band: the full 0–5 kHz reader on wideband audio,
 * a lower-order reader of 0 … `bandLimitHz` below 10 kHz and for telephone-band audio played at a wideband rate
 * (found by the running band ratio). The default model's kiss and the vowel stage share one tracker per frame.
 */
export class FormantTracker {
  /** Highest spectrum bin the formant reading needs. */
  readonly topBin: number;
  private readonly wide: FormantSpacing;
  private readonly narrow: FormantSpacing | null;
  private readonly bandTopBin: number;
  private readonly bandLimitBin: number;
  private bandRatioDb = 0;
  private bandRate = 1;
  private freshFrame = false;
  private lastWideSpacing: number | null = null;

  /**
   * @param sampleRate - Sample rate in Hz.
   * @param fftSize - Transform length of the power spectra passed to {@link FormantTracker.measure}.
   */
  constructor(sampleRate: number, fftSize: number) {
    const t = VOWEL_TUNING;
    const binHz = sampleRate / fftSize;
    // Below 10 kHz the formant band stops at Nyquist, under the estimator's 5 kHz: fewer formants, fewer poles.
    const narrow = sampleRate < 2 * VOCAL_TRACT_ESTIMATION.analysisBandHz;
    this.wide = new FormantSpacing(
      binHz,
      fftSize >> 1,
      narrow ? t.narrowBandLpcOrder : VOCAL_TRACT_ESTIMATION.lpcOrder,
    );
    // Telephone-band audio played at a wideband rate (an 8 kHz call or headset in a 48 kHz context) is as empty above
    // 4 kHz as an 8 kHz file: it is read with the narrow reader once the running band ratio says so.
    this.narrow = narrow ? null : new FormantSpacing(binHz, fftSize >> 1, t.narrowBandLpcOrder, t.bandLimitHz);
    this.bandTopBin = Math.min((fftSize >> 1) - 1, Math.round(VOCAL_TRACT_ESTIMATION.analysisBandHz / binHz));
    this.bandLimitBin = Math.min(this.bandTopBin, Math.round(t.bandLimitHz / binHz));
    this.topBin = Math.max(this.wide.topBin, this.bandTopBin);
  }

  /** The running level of `bandLimitHz` … 5 kHz against 0 … `bandLimitHz` on speech frames, in dB (0 before any). */
  get bandRatio(): number {
    return this.bandRatioDb;
  }

  /** Whether the voice is read as band-limited (nothing above `bandLimitHz`), with the narrow-band reader. */
  get bandLimited(): boolean {
    return this.narrow !== null && this.bandRatioDb < VOWEL_TUNING.bandLimitedBelowDb;
  }

  /**
   * F1, F2, F3 in Hz of the last frame that gave three formants, from the reader in use (all 0 before any).
   * The array is the reader's own: read it, don't keep it.
   */
  get formants(): Float64Array {
    return this.bandLimited ? (this.narrow as FormantSpacing).formants : this.wide.formants;
  }

  /** Whether the last {@link FormantTracker.measure} read this frame's formants. */
  get fresh(): boolean {
    return this.freshFrame;
  }

  /** LPC order and highest bin of the full 0–5 kHz reader (order 8 and Nyquist below 10 kHz). */
  get wideReader(): { readonly order: number; readonly topBin: number } {
    return this.wide;
  }

  /**
   * The formant spacing the full reader returned for the frame of the last {@link FormantTracker.measure}, in Hz
   * (NaN when it found fewer than three formants), or null when that frame was not read with it (not speech, or
   * read as band-limited). A reader of the same order and band would return the same number for that frame.
   */
  get wideSpacing(): number | null {
    return this.lastWideSpacing;
  }

  /**
   * Sets the hop (the band ratio's time step).
   *
   * @param hopSeconds - Hop between frames in s.
   */
  setHop(hopSeconds: number): void {
    this.bandRate = 1 - Math.exp(-hopSeconds / VOWEL_TUNING.bandRatioSeconds);
  }

  /** Forgets the band ratio (the formants of the last frame stay until the next speech frame replaces them). */
  reset(): void {
    this.bandRatioDb = 0;
    this.freshFrame = false;
    this.lastWideSpacing = null;
  }

  /**
   * Reads one frame's formants when it is speech.
   *
   * @param power - Power spectrum of the frame (any scale), bins 0 … {@link FormantTracker.topBin} at least.
   * @param voicing - How surely the frame is speech (0–1: the default model's speech gate, the paper's level);
   *   formants are read when it is at least `measureGate`.
   * @returns Whether this frame gave formants ({@link FormantTracker.fresh}).
   */
  measure(power: ArrayLike<number>, voicing: number): boolean {
    this.freshFrame = false;
    this.lastWideSpacing = null;
    if (voicing < VOWEL_TUNING.measureGate) return false;
    if (this.narrow) {
      // The running level of bandLimitHz … 5 kHz against 0 … bandLimitHz on speech frames, in dB.
      let low = 0;
      let high = 0;
      for (let k = 1; k < this.bandLimitBin; k++) low += power[k] as number;
      for (let k = this.bandLimitBin; k <= this.bandTopBin; k++) high += power[k] as number;
      const ratio = 10 * Math.log10((high + 1e-30) / (low + 1e-30));
      this.bandRatioDb += (ratio - this.bandRatioDb) * this.bandRate;
    }
    const reader = this.bandLimited ? (this.narrow as FormantSpacing) : this.wide;
    const spacing = reader.measure(power);
    if (reader === this.wide) this.lastWideSpacing = spacing;
    this.freshFrame = Number.isFinite(spacing);
    return this.freshFrame;
  }
}

/**
 * The vowel stage: a causal estimate of vowel quality per frame, a nearest-prototype rule in the plane of the
 * first two formants divided by the vocal-tract factor γ (so one set of five points serves men, women and
 * children), with the frame's rounding as a third coordinate (it tells a fronted English /u/ from /e/ and /i/, and
 * an /o/ from an /ɑ/).
 *
 * Per frame: on a speech frame (gate ≥ `measureGate`) the formants F1, F2 come from the LPC envelope
 * ({@link FormantTracker}); each class gets exp(−d²/T) with d² = (ln F1/γF1ₚ)² + (ln F2/γF2ₚ)² + w·(r − rₚ)²
 * (r the rounding, clamped to `roundingRange`),
 * normalised over the five (the mix); the mix follows with the vowel attack/release, and other frames keep it.
 * The weights are the mix times the voiced level, which follows its target with the model's attack/release, so
 * silence and closed lips give all five 0. No calibration, no training: the five points are data.
 */
export class VowelEstimator {
  /** The weights of the last frame (updated in place). */
  readonly weights: VowelWeights = silentVowels();
  /** The formant reader: the estimator's own, or one it shares with its owner (who then measures each frame first). */
  readonly tracker: FormantTracker;
  private readonly ownsTracker: boolean;
  private readonly mix = new Float64Array(VOWEL_NAMES.length);
  private readonly target = new Float64Array(VOWEL_NAMES.length);
  private level = 0;
  private mixAttack = 1;
  private mixRelease = 1;
  private levelAttack = 1;
  private levelRelease = 1;

  /**
   * @param sampleRate - Sample rate in Hz.
   * @param fftSize - Transform length of the power spectra passed to {@link VowelEstimator.analyse}.
   * @param tracker - A formant tracker the caller measures every frame before {@link VowelEstimator.analyse}
   *   (the default model shares its own); default a new one, measured by `analyse`.
   */
  constructor(sampleRate: number, fftSize: number, tracker?: FormantTracker) {
    this.ownsTracker = !tracker;
    this.tracker = tracker ?? new FormantTracker(sampleRate, fftSize);
  }

  /** Highest spectrum bin the formant reading needs. */
  get topBin(): number {
    return this.tracker.topBin;
  }

  /** The tracker's running band ratio in dB ({@link FormantTracker.bandRatio}). */
  get bandRatio(): number {
    return this.tracker.bandRatio;
  }

  /** Whether the voice is read as band-limited ({@link FormantTracker.bandLimited}). */
  get bandLimited(): boolean {
    return this.tracker.bandLimited;
  }

  /**
   * Sets the time steps: the vowel mix's own attack/release (from the table) per hop, and the voiced level's.
   *
   * @param hopSeconds - Hop between frames in s.
   * @param levelAttack - Share of the way the level moves towards a higher target per frame (0–1; 1 = at once).
   * @param levelRelease - The same towards a lower target.
   */
  setRates(hopSeconds: number, levelAttack: number, levelRelease: number): void {
    if (this.ownsTracker) this.tracker.setHop(hopSeconds);
    this.mixAttack = 1 - Math.exp(-hopSeconds / (VOWEL_TUNING.attackMs / 1000));
    this.mixRelease = 1 - Math.exp(-hopSeconds / (VOWEL_TUNING.releaseMs / 1000));
    this.levelAttack = levelAttack;
    this.levelRelease = levelRelease;
  }

  /** Forgets the mix and the level (all weights 0). */
  reset(): void {
    this.mix.fill(0);
    this.level = 0;
    if (this.ownsTracker) this.tracker.reset();
    this.write();
  }

  /**
   * Analyses one frame.
   *
   * @param power - Power spectrum of the frame (any scale), bins 0 … {@link VowelEstimator.topBin} at least.
   * @param gamma - The vocal-tract factor γ in use.
   * @param rounding - The frame's rounding in kiss units: 0 where kiss starts, 1 where it is full, below 0 for a spread
   *   vowel (the default model's rounding score over its span, unclamped; under the paper model its kiss weight).
   * @param levelTarget - The voiced level this frame calls for (0–1).
   * @param voicing - How surely the frame is speech (0–1: the default model's speech gate, the paper's level);
   *   formants are read when it is at least `measureGate` (by the estimator's own tracker; a shared tracker has
   *   been measured by its owner, and this is not used).
   */
  analyse(power: ArrayLike<number>, gamma: number, rounding: number, levelTarget: number, voicing: number): void {
    const t = VOWEL_TUNING;
    const fresh = this.ownsTracker ? this.tracker.measure(power, voicing) : this.tracker.fresh;
    if (fresh) {
      const f = this.tracker.formants;
      const logF1 = Math.log((f[0] as number) / gamma);
      const logF2 = Math.log((f[1] as number) / gamma);
      // Indexed, not destructured: destructuring an array allocates an iterator on every frame.
      const r = Math.min(t.roundingRange[1], Math.max(t.roundingRange[0], rounding));
      const target = this.target;
      let nearest = Infinity;
      for (let c = 0; c < PROTOTYPES.length; c++) {
        const p = PROTOTYPES[c] as (typeof PROTOTYPES)[number];
        const d1 = logF1 - p.logF1;
        const d2 = logF2 - p.logF2;
        const dr = r - p.rounding;
        target[c] = d1 * d1 + d2 * d2 + t.roundingWeight * dr * dr;
        if ((target[c] as number) < nearest) nearest = target[c] as number;
      }
      // Relative to the nearest class, so the exponentials cannot all underflow.
      let sum = 0;
      for (let c = 0; c < target.length; c++) {
        target[c] = Math.exp(-((target[c] as number) - nearest) / t.temperature);
        sum += target[c] as number;
      }
      const mix = this.mix;
      let total = 0;
      for (let c = 0; c < mix.length; c++) {
        const share = (target[c] as number) / sum;
        const now = mix[c] as number;
        mix[c] = now + (share - now) * (share > now ? this.mixAttack : this.mixRelease);
        total += mix[c] as number;
      }
      // A rising share moves faster than a falling one: rescaled, the five always split the level exactly.
      for (let c = 0; c < mix.length; c++) mix[c] = (mix[c] as number) / total;
    }
    this.level += (levelTarget - this.level) * (levelTarget > this.level ? this.levelAttack : this.levelRelease);
    this.write();
  }

  /**
   * The mix's mean of one value per vowel class: Σ share × value (0 before any speech frame gave formants).
   *
   * @param values - One value per class, by {@link VOWEL_NAMES}.
   * @returns The mean weighted by the current mix.
   */
  meanOver(values: Readonly<VowelWeights>): number {
    const m = this.mix;
    return (
      (m[0] as number) * values.a +
      (m[1] as number) * values.i +
      (m[2] as number) * values.u +
      (m[3] as number) * values.e +
      (m[4] as number) * values.o
    );
  }

  private write(): void {
    const w = this.weights;
    const level = clamp01(this.level);
    w.a = clamp01((this.mix[0] as number) * level);
    w.i = clamp01((this.mix[1] as number) * level);
    w.u = clamp01((this.mix[2] as number) * level);
    w.e = clamp01((this.mix[3] as number) * level);
    w.o = clamp01((this.mix[4] as number) * level);
  }
}

/** Length of the vowel stage's own window under the paper model, in s (the default model's 16 ms). */
export const PAPER_VOWEL_WINDOW_S = 0.016;

/**
 * The vowel stage on the paper model's path (opt-in, option `vowels: true`): the paper's spectrum is smoothed over
 * frames and too coarse at low rates for formants, so this reads the newest 16 ms of the same audio history with its
 * own Hann window and transform. The paper's three weights are untouched; the voiced level is the paper's mouthOpen
 * times `paperLevelGain` (clamped), already smoothed by the paper's τ, and γ is the preset's.
 */
export class PaperVowels {
  /** The vowel estimator (its weights are the frame's). */
  readonly estimator: VowelEstimator;
  private readonly fft: RealFft;
  private readonly window: Float64Array;
  private readonly input: Float64Array;
  private readonly power: Float64Array;

  /**
   * @param sampleRate - Sample rate in Hz.
   * @param historyLength - Samples of history the engine keeps (the paper's fftSize); the window is at most this long.
   * @param hopSeconds - Hop between frames in s.
   */
  constructor(sampleRate: number, historyLength: number, hopSeconds: number) {
    const length = Math.max(16, Math.min(historyLength, Math.round(sampleRate * PAPER_VOWEL_WINDOW_S)));
    let size = 32;
    while (size < length) size *= 2;
    this.fft = new RealFft(size);
    this.window = new Float64Array(length);
    for (let n = 0; n < length; n++) this.window[n] = 0.5 - 0.5 * Math.cos((2 * Math.PI * (n + 0.5)) / length);
    this.input = new Float64Array(size);
    this.power = new Float64Array(size >> 1);
    this.estimator = new VowelEstimator(sampleRate, size);
    this.estimator.setRates(hopSeconds, 1, 1);
  }

  /** Sets the hop (the vowel mix's time steps). */
  setHop(hopSeconds: number): void {
    this.estimator.setRates(hopSeconds, 1, 1);
  }

  /**
   * Analyses the newest samples of the engine's history after the paper model has written the frame's weights.
   *
   * @param ring - The engine's circular history.
   * @param start - Index of the oldest sample in `ring`.
   * @param weights - The paper's weights of this frame.
   * @param gamma - The preset's γ.
   */
  analyse(ring: Float32Array, start: number, weights: Readonly<LipWeights>, gamma: number): void {
    const length = this.window.length;
    const size = ring.length;
    const input = this.input;
    // The newest `length` samples, oldest first; non-finite samples are silence, as everywhere.
    let index = (start + size - length) % size;
    for (let n = 0; n < length; n++) {
      const x = ring[index] as number;
      input[n] = x - x === 0 ? x * (this.window[n] as number) : 0;
      index = index + 1 === size ? 0 : index + 1;
    }
    this.fft.power(input, this.power, this.estimator.topBin + 1, 4 / (length * length));
    const level = clamp01(clamp01(weights.mouthOpen) * VOWEL_TUNING.paperLevelGain);
    this.estimator.analyse(this.power, gamma, clamp01(weights.kiss), level, level);
  }
}
