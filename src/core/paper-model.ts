import { SpectrumAnalyser } from './analyser.js';
import { applySensitivity, bandBins, bandEnergies } from './bands.js';
import { paperRules, type LipWeights } from './rules.js';
import type { ResolvedOptions } from './options.js';
import { LipSyncError } from './errors.js';
import { PaperVowels, type VowelWeights } from './vowels.js';

/**
 * The paper model's band bins for resolved options (band edges × γ at this sample rate), for every path that
 * runs the paper's bands: the engine's model and the web node's AnalyserNode backend.
 *
 * @param options - Resolved options of a paper-model preset (γ a number).
 * @param sampleRate - Sample rate in Hz.
 * @param out - Output, one bin index per edge; allocated if omitted.
 * @returns The bin indices, as {@link bandBins}.
 * @throws {@link LipSyncError} for γ `'auto'`, which only the default model estimates.
 */
export function paperBandBins(options: ResolvedOptions, sampleRate: number, out?: Int32Array): Int32Array {
  if (options.vocalTract === 'auto') throw new LipSyncError("vocalTract 'auto' needs the default model");
  return bandBins(options.bandEdges, options.vocalTract, options.fftSize, sampleRate, out);
}

/**
 * One analysis frame of Llorach et al. (2016): spectrum (eqs. 1–2) → sensitivity (3) →
 * band bins (4–5) → band energies (6) → rules (7–9). It holds the analyser's smoothing
 * state, so it must see the frames in order.
 */
export class PaperModel {
  /** The spec-exact analyser (its smoothing constant is τ). */
  readonly analyser: SpectrumAnalyser;
  /** Ŷ[k] of the last frame. */
  readonly processed: Float64Array;
  /** Bin index of each band edge for the current γ and sample rate. */
  readonly bins: Int32Array;
  /** E[m] of the last frame. */
  readonly energies: Float64Array;
  private sensitivity: number;
  private decibelBins: number;
  private vocalTract = 1;
  private vowelStage: PaperVowels | null = null;
  private readonly sampleRate: number;

  /** Samples of history the model reads per frame (fftSize). */
  get historyLength(): number {
    return this.analyser.fftSize;
  }

  /**
   * @param options - Resolved engine options.
   * @param sampleRate - Sample rate in Hz.
   * @param hopSeconds - Hop between frames in s (the opt-in vowel stage's time step); default 1/60.
   */
  constructor(options: ResolvedOptions, sampleRate: number, hopSeconds = 1 / 60) {
    this.sampleRate = sampleRate;
    this.analyser = new SpectrumAnalyser(options.fftSize, options.smoothing);
    this.processed = new Float64Array(this.analyser.frequencyBinCount);
    this.bins = new Int32Array(options.bandEdges.length);
    this.energies = new Float64Array(options.bandEdges.length - 1);
    this.sensitivity = options.sensitivity;
    this.decibelBins = 0;
    this.configure(options, sampleRate);
    this.configureVowels(options, hopSeconds);
  }

  /** The five vowel weights of the last frame (updated in place), or null unless the option `vowels` is on. */
  get vowels(): VowelWeights | null {
    return this.vowelStage?.estimator.weights ?? null;
  }

  private configureVowels(options: ResolvedOptions, hopSeconds: number): void {
    if (!options.vowels) this.vowelStage = null;
    else if (this.vowelStage) this.vowelStage.setHop(hopSeconds);
    else this.vowelStage = new PaperVowels(this.sampleRate, options.fftSize, hopSeconds);
  }

  /**
   * Applies parameters that can change between frames without losing state
   * (δ, τ, γ). The window length and the band count cannot: build a new model for those.
   *
   * @param options - Resolved options with the same fftSize and band count.
   * @param sampleRate - Sample rate in Hz.
   * @param hopSeconds - Hop between frames in s; unused, since the paper smooths once per frame whatever the hop.
   */
  update(options: ResolvedOptions, sampleRate: number, hopSeconds?: number): void {
    if (hopSeconds !== undefined && !(hopSeconds > 0)) return;
    this.analyser.smoothingTimeConstant = options.smoothing;
    this.sensitivity = options.sensitivity;
    this.configure(options, sampleRate);
    if (hopSeconds !== undefined) this.configureVowels(options, hopSeconds);
  }

  private configure(options: ResolvedOptions, sampleRate: number): void {
    paperBandBins(options, sampleRate, this.bins);
    this.vocalTract = options.vocalTract as number;
    // Without a spectrum to show, only the bins the bands read need the logarithm.
    this.decibelBins = options.includeSpectrum
      ? this.analyser.frequencyBinCount
      : (this.bins[this.bins.length - 1] as number);
  }

  /** Forgets the smoothing state. */
  reset(): void {
    this.analyser.reset();
    this.vowelStage?.estimator.reset();
  }

  /**
   * Analyses the fftSize most recent samples.
   *
   * @param ring - Circular buffer of fftSize samples.
   * @param start - Index of the oldest sample in `ring`.
   * @param out - Weights to write.
   */
  analyse(ring: Float32Array, start: number, out: LipWeights): void {
    const decibels = this.analyser.analyse(ring, start, this.decibelBins);
    applySensitivity(decibels, this.sensitivity, this.processed, this.decibelBins);
    bandEnergies(this.processed, this.bins, this.energies);
    paperRules(this.energies, out);
    this.vowelStage?.analyse(ring, start, out, this.vocalTract);
  }
}
