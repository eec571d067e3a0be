import { blackmanWindow, windowRing } from './window.js';
import { RealFft } from './fft.js';
import { LipSyncError } from './errors.js';

/** Smallest fftSize the Web Audio spec allows for an AnalyserNode. */
export const MIN_FFT_SIZE = 32;
/** Largest fftSize the Web Audio spec allows for an AnalyserNode. */
export const MAX_FFT_SIZE = 32768;

/**
 * @internal Throws a {@link LipSyncError} unless `fftSize` is a power of two in
 * [{@link MIN_FFT_SIZE}, {@link MAX_FFT_SIZE}].
 *
 * @param fftSize - The candidate size in samples.
 */
export function assertFftSize(fftSize: number): void {
  const isPowerOfTwo = Number.isInteger(fftSize) && fftSize > 0 && (fftSize & (fftSize - 1)) === 0;
  if (!isPowerOfTwo || fftSize < MIN_FFT_SIZE || fftSize > MAX_FFT_SIZE) {
    throw new LipSyncError(
      `fftSize must be a power of two between ${MIN_FFT_SIZE} and ${MAX_FFT_SIZE} (got ${String(fftSize)})`,
    );
  }
}

/**
 * A pure-TypeScript model of the Web Audio AnalyserNode's frequency analysis
 * (`getFloatFrequencyData`), step by step as the spec writes it:
 *
 * 1. Blackman window (α = 0.16) over the most recent fftSize samples;
 * 2. real FFT, magnitude scaled by 1/fftSize: |X[k]|;
 * 3. temporal smoothing on linear magnitude: X̂[k] = τ·X̂₋₁[k] + (1 − τ)·|X[k]|;
 * 4. dB: Y[k] = 20·log10(X̂[k]) (−Infinity for an exact zero, never NaN).
 *
 * Each call to {@link SpectrumAnalyser.analyse} is one "computation" in the spec's
 * sense: it smooths against the previous call, exactly as one read per animation
 * frame does in a browser page.
 */
export class SpectrumAnalyser {
  /** Transform length in samples. */
  readonly fftSize: number;
  /** Number of frequency bins, fftSize / 2 (bin k is centred on k·fs/fftSize Hz). */
  readonly frequencyBinCount: number;
  /** Smoothing constant τ in [0, 1]; 0 = no smoothing. Default 0.8 (the spec's default). */
  smoothingTimeConstant: number;
  /** Windowed input of the last analysis. */
  readonly windowed: Float64Array;
  /** |X[k]| / fftSize of the last analysis, before smoothing. */
  readonly magnitudes: Float64Array;
  /** X̂[k], the smoothed linear magnitudes (the state carried between analyses). */
  readonly smoothed: Float64Array;
  /** Y[k] in dB of the last analysis. */
  readonly decibels: Float64Array;
  private readonly window: Float64Array;
  private readonly fft: RealFft;
  private lastActiveBins: number;

  /**
   * @param fftSize - Transform length in samples: a power of two in 32 … 32768. Default 2048 (the spec's default).
   * @param smoothingTimeConstant - τ in [0, 1]. Default 0.8 (the spec's default).
   */
  constructor(fftSize = 2048, smoothingTimeConstant = 0.8) {
    assertFftSize(fftSize);
    if (!(smoothingTimeConstant >= 0 && smoothingTimeConstant <= 1)) {
      throw new LipSyncError(`smoothingTimeConstant must be a number in [0, 1] (got ${String(smoothingTimeConstant)})`);
    }
    this.fftSize = fftSize;
    this.frequencyBinCount = fftSize >> 1;
    this.smoothingTimeConstant = smoothingTimeConstant;
    this.window = blackmanWindow(fftSize);
    this.fft = new RealFft(fftSize);
    this.windowed = new Float64Array(fftSize);
    this.magnitudes = new Float64Array(this.frequencyBinCount);
    this.smoothed = new Float64Array(this.frequencyBinCount);
    this.decibels = new Float64Array(this.frequencyBinCount);
    this.lastActiveBins = this.frequencyBinCount;
  }

  /** Forgets the smoothing state, as a newly created AnalyserNode. */
  reset(): void {
    this.smoothed.fill(0);
  }

  /**
   * Analyses one block and updates {@link SpectrumAnalyser.decibels}.
   *
   * The block is read from a circular buffer so that a streaming caller need not
   * copy its history: sample i of the block (0 = oldest) is
   * `ring[(start + i) % fftSize]`. For a plain array pass `start = 0`.
   *
   * @param ring - At least fftSize samples (linear amplitude, full scale ±1); non-finite values count as 0.
   * @param start - Index in `ring` of the oldest sample; default 0.
   * @param activeBins - Smooth and convert only bins [0, activeBins); default all bins. Bins above keep
   *   their previous values, and a bin that becomes active again restarts its smoothing from zero, as in
   *   a new AnalyserNode. The engine passes the last band edge here: the bins above it are never read,
   *   and the square root and logarithm per bin cost about as much as the FFT itself.
   * @returns {@link SpectrumAnalyser.decibels}, the dB spectrum (fftSize / 2 values).
   */
  analyse(ring: ArrayLike<number>, start = 0, activeBins = this.frequencyBinCount): Float64Array {
    const n = this.fftSize;
    const window = this.window;
    const windowed = this.windowed;
    windowRing(ring, start, window, windowed);

    const bins = Math.max(0, Math.min(activeBins, this.frequencyBinCount));
    const smoothed = this.smoothed;
    if (bins > this.lastActiveBins) smoothed.fill(0, this.lastActiveBins, bins);
    this.lastActiveBins = bins;
    this.fft.magnitudes(windowed, this.magnitudes, bins);
    const scale = 1 / n;
    const tau = this.smoothingTimeConstant;
    const magnitudes = this.magnitudes;
    const decibels = this.decibels;
    for (let k = 0; k < bins; k++) {
      const magnitude = (magnitudes[k] as number) * scale;
      magnitudes[k] = magnitude;
      let value = tau * (smoothed[k] as number) + (1 - tau) * magnitude;
      // The spec resets a non-finite smoothing state so that one bad block cannot poison the rest.
      if (value - value !== 0) value = 0;
      smoothed[k] = value;
      decibels[k] = value === 0 ? -Infinity : 20 * Math.log10(value);
    }
    return decibels;
  }
}
