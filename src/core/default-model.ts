import { windowRing } from './window.js';
import { RealFft } from './fft.js';
import { clamp01, type LipWeights } from './rules.js';
import type { ResolvedOptions } from './options.js';
import { FormantSpacing, VocalTractEstimator } from './vocal-tract.js';
import { DEFAULT_MODEL_TABLE } from './tables/default-model.js';
import { FormantTracker, VOWEL_TUNING, VowelEstimator, type VowelWeights } from './vowels.js';

/**
 * The constants of the `default` model, in physical units. They were chosen by measurement on the
 * evaluation corpus (see the README's "Accuracy" section) and are kept few and round on purpose. Data:
 * `src/core/tables/default-model.json`, which the Python twin reads too; each constant is documented there.
 */
export const DEFAULT_MODEL_TUNING: typeof DEFAULT_MODEL_TABLE = DEFAULT_MODEL_TABLE;

const POWER_EPSILON = 1e-14;

function toDb(power: number): number {
  return 10 * Math.log10(power + POWER_EPSILON);
}

function nextPowerOfTwo(value: number): number {
  let size = 32;
  while (size < value) size *= 2;
  return size;
}

/**
 * The project's own model (preset `default`): the paper's band-energy idea made self-normalising so that
 * it needs no hand tuning. Per frame, on a 16 ms Hann window (power spectrum, no temporal smoothing):
 *
 * - band powers in dB: jaw band 0.7–2.5 kHz (F1 region above the voicing band), rounding bands
 *   0.3–0.9 and 2.4–3 kHz, F1 bands 0.2–0.5 and 0.55–1.1 kHz, fricative band 3.5–8 kHz, speech band 0.25–4 kHz;
 * - a noise floor that falls at once and rises slowly, and a running speech peak that rises at once and
 *   decays slowly, so any input level maps to the same mouth range (δ becomes a trim);
 * - a soft speech gate: open when the speech band is well above its floor and within 35 dB of the peak;
 * - mouthOpen = jaw-band level within 30 dB of its running peak × a jaw weight (open vowels have a high F1 and
 *   most of their energy in the jaw band: the mean of the F1 balance and the jaw-over-speech-band balance, blended
 *   half and half with the openness of the vowel stage's mix, which tells which vowel it is) × the
 *   gate × a voicing weight after a pause (the 0.3–0.9 kHz band within 15 dB of its running peak and within 5 dB
 *   of the speech band, until it has been: a voiceless onset such as a word-initial /s/ does not open the jaw) × a
 *   reverberation closure (in a room, whose tail holds the jaw band up through a /b/, a fall of the jaw band below
 *   its maximum of the last 80 ms closes the mouth; how reverberant the input is comes from the steepest fall of the
 *   voice heard so far); and at least a small share of the fricative weight (a sibilant keeps the teeth apart);
 * - kiss = a rounding score over its span × the gate × a little jaw-band level × a low-F1 weight (an open vowel's
 *   high F1 is no rounding). The score is the low-over-high rounding balance (rounding lowers F2 and F3) above a
 *   running reference (the median balance of the voice's vowel nuclei, which takes away spectral tilt), plus how far
 *   the frame's LPC formants F1, F2, F3 (divided by γ) lie below a neutral vowel's, in dB, F2 counted twice;
 * - lipsClosed = fricative-over-jaw balance × the fricative band's own gate × the speech gate;
 * - attack/release smoothing with time constants in seconds, applied per hop of audio time, so any
 *   frame rate gives the same motion (τ keeps the paper's meaning at 60 frames/s).
 */
/**
 * The default model's features of one frame, by name (the same six values as the frame's `energies` array, in the
 * order of {@link DEFAULT_FEATURE_NAMES}).
 */
export interface DefaultModelFeatures {
  /** Speech band over its noise floor, in dB (0 before any signal). */
  speechSnrDb: number;
  /** Jaw-band level relative to its running peak, in dB (≤ 0). */
  jawLevelDb: number;
  /** Rounding balance: the low band over the high band, in dB (higher = more rounded). */
  roundingBalanceDb: number;
  /** Fricative balance: the 3.5–8 kHz band over the jaw band, in dB. */
  fricativeBalanceDb: number;
  /** The speech gate, 0 (silence or noise) … 1 (speech). */
  gate: number;
  /** The vocal-tract factor γ in use (the estimate when `vocalTract` is `'auto'`). */
  vocalTract: number;
}

/** Names of the default model's features, in the order its `energies` array holds them. */
export const DEFAULT_FEATURE_NAMES = [
  'speechSnrDb',
  'jawLevelDb',
  'roundingBalanceDb',
  'fricativeBalanceDb',
  'gate',
  'vocalTract',
] as const satisfies readonly (keyof DefaultModelFeatures)[];

/**
 * Reads the default model's features from its `energies` array (as frames carry it, also across the worklet).
 *
 * @param energies - The six values, in the order of {@link DEFAULT_FEATURE_NAMES}.
 * @param out - Filled in place; default a new object.
 * @returns `out`.
 */
export function readDefaultFeatures(
  energies: ArrayLike<number>,
  out: DefaultModelFeatures = {
    speechSnrDb: 0,
    jawLevelDb: 0,
    roundingBalanceDb: 0,
    fricativeBalanceDb: 0,
    gate: 0,
    vocalTract: 1,
  },
): DefaultModelFeatures {
  // By name, in the order of DEFAULT_FEATURE_NAMES: a computed key would box each number, on every frame.
  out.speechSnrDb = energies[0] as number;
  out.jawLevelDb = energies[1] as number;
  out.roundingBalanceDb = energies[2] as number;
  out.fricativeBalanceDb = energies[3] as number;
  out.gate = energies[4] as number;
  out.vocalTract = energies[5] as number;
  return out;
}

export class DefaultModel {
  /** Samples of history the model reads per frame. */
  readonly historyLength: number;
  /** Transform length (window zero-padded). */
  readonly fftSize: number;
  /** Power spectrum in dB of the last frame (for plots). */
  readonly processed: Float64Array;
  /**
   * Features of the last frame: [speech SNR dB, jaw level dB below peak, rounding balance dB, fricative balance dB, gate 0–1, γ in use].
   */
  readonly energies: Float64Array;
  /** The same features by name, updated in place with {@link DefaultModel.energies}. */
  readonly features: DefaultModelFeatures = readDefaultFeatures([0, 0, 0, 0, 0, 1]);
  private readonly fft: RealFft;
  private readonly window: Float64Array;
  private readonly input: Float64Array;
  private readonly power: Float64Array;
  private readonly sampleRate: number;
  private hopSeconds: number;
  private gamma = 1;
  private autoGamma = false;
  private measuredSeconds = 0;
  private sinceMeasured = 0;
  private readonly formantSpacing: FormantSpacing;
  /** Whether the formant tracker's full reader is configured as {@link DefaultModel.formantSpacing} (10 kHz and up). */
  private readonly spacingFromTracker: boolean;
  private readonly vocalTract: VocalTractEstimator;
  private trimDb = 0;
  /** Bin ranges [lo, hi) of the bands: jaw, low rounding, high rounding, fricative, F1 low, F1 high, speech. */
  private readonly bands = new Int32Array(14);
  /** Levels of the frame's bands in dB, trim included, in the order of {@link DefaultModel.bands}. */
  private readonly bandLevels = new Float64Array(7);
  private activeBins = 1;
  private withSpectrum = false;
  private attackRate = 1;
  private releaseRate = 1;
  private speechFloor = 0;
  private fricativeFloor = 0;
  private peak = 0;
  private openPeak = 0;
  private voicePeak = 0;
  private voicedOnset = false;
  private lastGate = 0;
  private lastSpeechDb = Number.NaN;
  private steepestFall: number = DEFAULT_MODEL_TUNING.roomFallStartDb;
  private recentJaw = new Float64Array(1);
  private recentJawNext = 0;
  private recentJawCount = 0;
  private framesSeen = 0;
  private sawDigitalSilence = false;
  private primed = false;
  private smoothOpen = 0;
  private smoothKiss = 0;
  private smoothClosed = 0;
  private roundReference: number = DEFAULT_MODEL_TUNING.roundReferenceDb;
  private readonly formants: FormantTracker;
  private readonly kissFormantReferenceDb: Float64Array;
  /** The vowel stage: its mix feeds the jaw weight whatever the option; the option only decides the output. */
  private readonly vowelStage: VowelEstimator;
  private vowelsOut = false;

  /**
   * @param options - Resolved engine options.
   * @param sampleRate - Sample rate in Hz.
   * @param hopSeconds - Hop between frames in s.
   */
  constructor(options: ResolvedOptions, sampleRate: number, hopSeconds: number) {
    this.sampleRate = sampleRate;
    this.hopSeconds = hopSeconds;
    this.historyLength = Math.max(16, Math.round((sampleRate * DEFAULT_MODEL_TUNING.windowMs) / 1000));
    this.fftSize = nextPowerOfTwo(this.historyLength);
    this.fft = new RealFft(this.fftSize);
    this.window = new Float64Array(this.historyLength);
    for (let n = 0; n < this.historyLength; n++) {
      this.window[n] = 0.5 - 0.5 * Math.cos((2 * Math.PI * (n + 0.5)) / this.historyLength);
    }
    this.input = new Float64Array(this.fftSize);
    this.power = new Float64Array(this.fftSize >> 1);
    this.processed = new Float64Array(this.fftSize >> 1);
    this.energies = new Float64Array(6);
    this.formantSpacing = new FormantSpacing(sampleRate / this.fftSize, this.fftSize >> 1);
    this.vocalTract = new VocalTractEstimator();
    this.formants = new FormantTracker(sampleRate, this.fftSize);
    const wide = this.formants.wideReader;
    this.spacingFromTracker = wide.order === this.formantSpacing.order && wide.topBin === this.formantSpacing.topBin;
    this.kissFormantReferenceDb = Float64Array.from(
      DEFAULT_MODEL_TUNING.kissFormantReferenceHz,
      (hz) => 20 * Math.log10(hz),
    );
    this.vowelStage = new VowelEstimator(sampleRate, this.fftSize, this.formants);
    this.update(options, sampleRate, hopSeconds);
  }

  /**
   * Applies δ (a level trim: 0.5 is neutral, each 0.1 adds 3 dB), τ (the release time constant, as the
   * paper's τ at 60 frames/s: −(1/60)/ln τ s) and γ (the band scale, or `'auto'` to follow the voice's
   * estimated vocal-tract factor; switching to `'auto'` keeps what has been heard).
   *
   * @param options - Resolved options.
   * @param sampleRate - Sample rate in Hz (unchanged).
   * @param hopSeconds - Hop between frames in s.
   */
  update(options: ResolvedOptions, sampleRate: number, hopSeconds: number): void {
    this.hopSeconds = hopSeconds;
    this.trimDb = (options.sensitivity - 0.5) * 30;
    this.withSpectrum = options.includeSpectrum;
    const releaseS = options.smoothing > 0 ? -1 / 60 / Math.log(options.smoothing) : 0;
    const attackS = releaseS * DEFAULT_MODEL_TUNING.attackRatio;
    this.releaseRate = releaseS > 0 ? 1 - Math.exp(-hopSeconds / releaseS) : 1;
    this.attackRate = attackS > 0 ? 1 - Math.exp(-hopSeconds / attackS) : 1;
    this.autoGamma = options.vocalTract === 'auto';
    this.formants.setHop(hopSeconds);
    this.vowelsOut = options.vowels;
    // The jaw-band levels of the frames within closureDipWindowMs, the newest included.
    const recent = Math.max(1, Math.round(DEFAULT_MODEL_TUNING.closureDipWindowMs / 1000 / hopSeconds)) + 1;
    if (recent !== this.recentJaw.length) {
      this.recentJaw = new Float64Array(recent);
      this.recentJawNext = this.recentJawCount = 0;
    }
    this.vowelStage.setRates(hopSeconds, this.attackRate, this.releaseRate);
    this.setGamma(options.vocalTract === 'auto' ? this.vocalTract.gamma : options.vocalTract);
  }

  private setGamma(gamma: number): void {
    this.gamma = gamma;
    const binHz = this.sampleRate / this.fftSize;
    const last = this.fftSize >> 1;
    const bin = (hz: number) => Math.min(last, Math.max(1, Math.round(hz / binHz)));
    const t = DEFAULT_MODEL_TUNING;
    const edges = [t.openBand, t.lowBand, t.highBand, t.fricativeBand, t.f1LowBand, t.f1HighBand];
    edges.forEach(([lo, hi], i) => {
      this.bands[2 * i] = bin(lo * gamma);
      this.bands[2 * i + 1] = Math.max(bin(hi * gamma), (this.bands[2 * i] as number) + 1);
    });
    this.bands[12] = bin(t.speechBand[0]);
    this.bands[13] = bin(t.speechBand[1]);
    let top = this.formants.topBin + 1;
    if (this.autoGamma) top = Math.max(top, this.formantSpacing.topBin + 1);
    for (const edge of this.bands) top = Math.max(top, edge);
    this.activeBins = this.withSpectrum ? last : Math.min(last, top);
  }

  /** Forgets floors, peaks, smoothing and the voice's estimated γ. */
  reset(): void {
    this.measuredSeconds = 0;
    this.sinceMeasured = 0;
    this.vocalTract.reset();
    if (this.autoGamma) this.setGamma(this.vocalTract.gamma);
    this.primed = false;
    this.roundReference = DEFAULT_MODEL_TUNING.roundReferenceDb;
    this.framesSeen = 0;
    this.sawDigitalSilence = false;
    this.voicedOnset = false;
    this.smoothOpen = this.smoothKiss = this.smoothClosed = 0;
    this.lastSpeechDb = Number.NaN;
    this.steepestFall = DEFAULT_MODEL_TUNING.roomFallStartDb;
    this.recentJawNext = this.recentJawCount = 0;
    this.formants.reset();
    this.vowelStage.reset();
  }

  /** The five vowel weights of the last frame (updated in place), or null when the option `vowels` is off. */
  get vowels(): VowelWeights | null {
    return this.vowelsOut ? this.vowelStage.weights : null;
  }

  /** Writes the level in dB (trim included) of each band of {@link DefaultModel.bands} into `bandLevels`. */
  private measureBands(): void {
    const power = this.power;
    const bands = this.bands;
    const levels = this.bandLevels;
    // One call for all seven: a level returned per call would be boxed, seven times a frame.
    for (let band = 0; band < levels.length; band++) {
      let sum = 0;
      const hi = bands[2 * band + 1] as number;
      for (let k = bands[2 * band] as number; k < hi; k++) sum += power[k] as number;
      levels[band] = toDb(sum) + this.trimDb;
    }
  }

  /**
   * Analyses the most recent {@link DefaultModel.historyLength} samples.
   *
   * @param ring - Circular buffer of exactly historyLength samples.
   * @param start - Index of the oldest sample in `ring`.
   * @param out - Weights to write.
   */
  analyse(ring: Float32Array, start: number, out: LipWeights): void {
    const length = this.historyLength;
    const input = this.input;
    const window = this.window;
    windowRing(ring, start, window, input);
    const power = this.power;
    // |2X[k]/L|²: a full-scale sine reads about 0 dB whatever the window length.
    this.fft.power(input, power, this.activeBins, 4 / (length * length));

    this.measureBands();
    const levels = this.bandLevels;
    const openDb = levels[0] as number;
    const lowDb = levels[1] as number;
    const highDb = levels[2] as number;
    const fricativeDb = levels[3] as number;
    const f1Balance = (levels[5] as number) - (levels[4] as number);
    const speechDb = levels[6] as number;

    const t = DEFAULT_MODEL_TUNING;
    const dt = this.hopSeconds;
    this.framesSeen++;
    // Until the window holds real audio its level is too low and would set the floor too low; digital
    // silence says nothing about the room's noise either.
    const filled = this.framesSeen * dt * this.sampleRate >= length;
    const hasSignal = filled && speechDb > t.digitalSilenceDb + this.trimDb;
    if (filled && !hasSignal) this.sawDigitalSilence = true;
    if (hasSignal && !this.primed) {
      this.peak = Math.max(speechDb, t.initialPeakDb + this.trimDb);
      this.openPeak = this.peak - (speechDb - openDb);
      this.voicePeak = this.peak - (speechDb - lowDb);
      // A live input starts with its own noise, which is the floor. Audio that starts in digital silence
      // (a file, a TTS voice) begins with speech instead: its floor is put where the relative gate starts, below the peak.
      const below = this.sawDigitalSilence ? this.peak - t.relativeGateDb - speechDb : 0;
      this.speechFloor = speechDb + Math.min(0, below);
      this.fricativeFloor = fricativeDb + Math.min(0, below);
      this.primed = true;
    }
    let gate = 0;
    if (hasSignal) {
      const decay = t.peakDecayDbPerS * this.lastGate + t.silentPeakDecayDbPerS * (1 - this.lastGate);
      this.peak = Math.max(speechDb, this.peak - decay * dt);
      const rise = t.floorRiseDbPerS * dt;
      this.speechFloor = Math.max(Math.min(speechDb, this.speechFloor + rise), this.peak - t.maxRangeDb);
      this.fricativeFloor = Math.min(fricativeDb, this.fricativeFloor + rise);
      const overFloor = clamp01((speechDb - this.speechFloor - t.gateLowDb) / (t.gateHighDb - t.gateLowDb));
      const belowPeak = clamp01((speechDb - this.peak + t.relativeGateDb) / t.relativeGateSpanDb);
      gate = Math.min(overFloor, belowPeak);
      this.openPeak = Math.max(openDb, this.openPeak - t.peakDecayDbPerS * dt * gate);
      this.voicePeak = Math.max(lowDb, this.voicePeak - t.peakDecayDbPerS * dt * gate);
    }
    const previousGate = this.lastGate;
    this.lastGate = gate;

    const openLevel = clamp01((openDb - this.openPeak + t.openRangeDb) / t.openRangeDb);
    // Rounding lowers F2 and F3: energy leaves 2.4–3 kHz while the F1 region (0.3–0.9 kHz) keeps it. The
    // balance is a level ratio, so it needs no calibration of the level; the voice's (and microphone's)
    // spectral tilt shifts it for every vowel alike, which the running reference takes away.
    const rounding = lowDb - highDb;
    // Rounding (and protrusion: a longer tube) also lowers the formants themselves. The frame's LPC formants,
    // divided by γ, add how far each is below a neutral vowel's, in dB, weighted (F2 most): the band balance alone
    // reads an /ɑ/ (F1 and F2 both low-band) and a schwa as half rounded. A frame whose formants could not be read
    // adds nothing (the last frame's may belong to another vowel).
    let formantLowering = 0;
    if (this.formants.measure(power, gate)) {
      const f = this.formants.formants;
      const weights = t.kissFormantWeights;
      for (let n = 0; n < 3; n++) {
        const levelDb = 20 * Math.log10((f[n] as number) / this.gamma);
        formantLowering += (weights[n] as number) * ((this.kissFormantReferenceDb[n] as number) - levelDb);
      }
    }
    const voicedVowel = t.kissLevelGain > 0 ? clamp01(openLevel * t.kissLevelGain) : 1;
    // An open back vowel (/ɑ/ of "hot") has its F1 and F2 in the low band too, so it balances like a rounded one;
    // its high F1 tells it apart (rounded vowels are close or mid: /u ʊ o ɔ/), so kiss fades as the F1 balance rises.
    const lowF1 = 1 - clamp01((f1Balance - t.kissF1StartDb) / t.kissF1SpanDb);
    const roundingScore = rounding - this.roundReference + formantLowering;
    const kissTarget = clamp01((roundingScore - t.roundStartDb) / t.roundSpanDb) * gate * voicedVowel * lowF1;
    const vowelNucleus = gate >= t.vowelGate && openLevel >= t.vowelLevel;
    // The reference walks towards the median balance of the voice's vowel nuclei (most of them unrounded), but never
    // above where it starts: a bright microphone lowers every vowel's balance, which would hide every kiss, while the
    // median rises with the rounded vowels heard and with a dark voice, neither of which should lower the kiss.
    if (vowelNucleus) {
      const step = (rounding > this.roundReference ? 1 : -1) * t.roundAdaptDbPerS * dt;
      this.roundReference = Math.min(t.roundReferenceDb, this.roundReference + step);
    }

    this.sinceMeasured += dt;
    const settled = this.measuredSeconds >= t.gammaSettleSeconds;
    const interval = t.gammaSettledIntervalMs / 1000;
    // The margin keeps a hop that divides the interval from slipping to the next frame by rounding.
    const due = !settled || this.sinceMeasured >= interval - 1e-9;
    if (this.autoGamma && due && vowelNucleus) {
      this.sinceMeasured = 0;
      // A vowel nucleus is a speech frame, so the tracker has read it already; its full reader's spacing is this
      // reader's whenever the two are alike.
      const read = this.spacingFromTracker ? this.formants.wideSpacing : null;
      const spacing = read ?? this.formantSpacing.measure(power);
      if (Number.isFinite(spacing)) this.measuredSeconds += dt;
      // Once settled, one measured frame stands for the whole interval, so the median weighs the voice as before.
      this.vocalTract.addSpacing(spacing, settled ? Math.max(dt, interval) : dt);
      const estimate = this.vocalTract.gamma;
      // The new bands apply from the next frame on; small steps are not worth moving the bin edges for.
      if (Math.abs(estimate - this.gamma) >= t.gammaStep) this.setGamma(estimate);
    }

    // The vowels split the voiced level, which saturates early: a close /i u/ is as much a vowel as an /a/.
    this.vowelStage.analyse(
      power,
      this.gamma,
      (roundingScore - t.roundStartDb) / t.roundSpanDb,
      clamp01(openLevel * VOWEL_TUNING.levelGain) * gate,
      gate,
    );

    // Two balances tell an open vowel: a high F1 (the F1 balance) and most of the voice in the jaw band (the jaw
    // balance). Each alone is tilted by the microphone and the voice; their mean errs less.
    const f1Weight = t.f1Floor + (1 - t.f1Floor) * clamp01((f1Balance - t.f1StartDb) / t.f1SpanDb);
    const bandWeight =
      t.f1Floor + (1 - t.f1Floor) * clamp01((openDb - speechDb - t.jawBalanceStartDb) / t.jawBalanceSpanDb);
    // Which vowel it is (the vowel stage's mix, from the formants over γ and the rounding) tells /e/ from /i/ and
    // /o/ from /a/, where the bands differ little: its openness makes up part of the weight.
    const jawWeight =
      t.vowelJawShare * this.vowelStage.meanOver(t.vowelJawOpenness) +
      (1 - t.vowelJawShare) * ((f1Weight + bandWeight) / 2);
    // A voiceless onset (the /s/ of "saved", a breath) has its noise in the jaw band but little at 0.3–0.9 kHz
    // (voicing and F1): after a pause the mouth waits for that band to be both near its running peak and a fair
    // share of the speech band. Once it was, the weight stays 1 until the gate closes again, so the voiceless
    // consonants inside words keep their jaw.
    if (gate < t.voicedOnsetGate) this.voicedOnset = false;
    const voicedLevel = Math.min(
      clamp01((lowDb - this.voicePeak - t.voicedLevelStartDb) / t.voicedLevelSpanDb),
      clamp01((lowDb - speechDb - t.voicedBalanceStartDb) / t.voicedBalanceSpanDb),
    );
    if (voicedLevel >= 1) this.voicedOnset = true;
    const voiced = this.voicedOnset ? 1 : voicedLevel;
    const voicedTarget = openLevel * gate * jawWeight * voiced * this.roomClosure(speechDb, openDb, previousGate, dt);

    const fricativeGate = hasSignal
      ? clamp01((fricativeDb - this.fricativeFloor - t.gateLowDb) / (t.gateHighDb - t.gateLowDb))
      : 0;
    const fricativeBalance = fricativeDb - openDb;
    const closedTarget = clamp01((fricativeBalance - t.fricativeStartDb) / t.fricativeSpanDb) * fricativeGate * gate;
    // A sibilant or a stop's burst is made with the teeth a little apart, while its energy, above the jaw band, leaves
    // the jaw level near 0: the fricative weight keeps a small opening instead of a closed mouth.
    const openTarget = Math.max(voicedTarget, t.fricativeJawFloor * closedTarget);

    this.smoothOpen = this.follow(this.smoothOpen, openTarget);
    this.smoothKiss = this.follow(this.smoothKiss, kissTarget);
    this.smoothClosed = this.follow(this.smoothClosed, closedTarget);
    out.mouthOpen = clamp01(this.smoothOpen);
    out.kiss = clamp01(this.smoothKiss);
    out.lipsClosed = clamp01(this.smoothClosed);

    const e = this.energies;
    e[0] = hasSignal ? speechDb - this.speechFloor : 0;
    e[1] = openDb - this.openPeak;
    e[2] = rounding;
    e[3] = fricativeBalance;
    e[4] = gate;
    e[5] = this.gamma;
    readDefaultFeatures(e, this.features);
    if (this.withSpectrum) {
      for (let k = 0; k < power.length; k++) this.processed[k] = toDb(power[k] as number);
    }
  }

  /**
   * The closure a reverberant room hides (1 = none, towards 0 = close the mouth). In a dry recording the voice falls
   * 12–50 dB within 10 ms at a closure or an offset, and the jaw-band level follows; in a room the direct sound stops
   * but the tail keeps the band up, decaying at 60 dB per RT60 (1.5 dB per 10 ms at RT60 0.4 s), so a /b/ between two
   * vowels never looks closed. The steepest fall of the speech band heard in speech (dB per 10 ms, a peak that decays
   * slowly) says how reverberant the input is; the more it is, the more a fall of the jaw band below its maximum of the
   * last `closureDipWindowMs` closes the mouth.
   */
  private roomClosure(speechDb: number, openDb: number, previousGate: number, dt: number): number {
    const t = DEFAULT_MODEL_TUNING;
    if (!Number.isNaN(this.lastSpeechDb) && previousGate >= t.roomFallGate) {
      const fall = ((this.lastSpeechDb - speechDb) * 0.01) / dt;
      this.steepestFall = Math.max(fall, this.steepestFall - t.roomFallDecayDbPerS * dt);
    }
    this.lastSpeechDb = speechDb;
    const recent = this.recentJaw;
    recent[this.recentJawNext] = openDb;
    this.recentJawNext = (this.recentJawNext + 1) % recent.length;
    this.recentJawCount = Math.min(recent.length, this.recentJawCount + 1);
    let highest = -Infinity;
    for (let i = 0; i < this.recentJawCount; i++) highest = Math.max(highest, recent[i] as number);
    const reverberant = clamp01((t.roomDryFallDb - this.steepestFall) / (t.roomDryFallDb - t.roomWetFallDb));
    const dip = clamp01(1 + (openDb - highest + t.closureDipStartDb) / t.closureDipSpanDb);
    return 1 - reverberant * (1 - dip);
  }

  private follow(previous: number, target: number): number {
    return previous + (target - previous) * (target > previous ? this.attackRate : this.releaseRate);
  }
}
