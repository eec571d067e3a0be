import { PaperModel } from './paper-model.js';
import { DefaultModel, type DefaultModelFeatures } from './default-model.js';
import {
  assertSampleRate,
  mergeOptions,
  resolveOptions,
  type LipSyncOptions,
  type ResolvedOptions,
} from './options.js';
import type { LipWeights } from './rules.js';
import { analysisDelaySeconds } from './delay.js';
import { copyVowels, silentVowels, type VowelWeights } from './vowels.js';

/**
 * One analysis frame: the three weights at an instant of audio time.
 *
 * The engine reuses one frame object (and its arrays) for every frame it emits, so
 * that the steady state allocates nothing: copy what you keep beyond the callback
 * (see {@link copyFrame}).
 */
export interface LipSyncFrame extends LipWeights {
  /** End of the analysed audio in seconds since the first sample pushed. */
  time: number;
  /**
   * Band energies E[m] (present when `includeEnergies` is set). Under the `default` model: its six features, in the
   * order of `DEFAULT_FEATURE_NAMES` (read them by name from `features`).
   */
  energies?: Float64Array;
  /** The `default` model's features by name (present when `includeEnergies` is set and that model runs). */
  features?: DefaultModelFeatures;
  /** Processed spectrum Ŷ[k], one value per FFT bin (present when `includeSpectrum` is set). */
  spectrum?: Float64Array;
  /**
   * The five vowel weights a i u e o, each in [0, 1] (present when the option `vowels` is on: by default under the
   * `default` model, opt-in under the paper's). They sum to the voiced level: all 0 in silence and on closed lips.
   */
  vowels?: VowelWeights;
}

/** Receives each frame; the frame is only valid during the call. */
export type FrameListener = (frame: Readonly<LipSyncFrame>) => void;

/**
 * Returns a deep copy of a frame, safe to keep after the listener returns.
 *
 * @param frame - A frame emitted by the engine.
 */
export function copyFrame(frame: Readonly<LipSyncFrame>): LipSyncFrame {
  return copyFrameInto(frame, { time: 0, kiss: 0, lipsClosed: 0, mouthOpen: 0 });
}

/**
 * @internal {@link copyFrame} into an earlier copy, reusing its arrays and objects where they fit (an offline
 * analysis then allocates nothing per frame in its steady state); what `frame` lacks, `into` loses.
 *
 * @param frame - A frame emitted by the engine.
 * @param into - The copy to overwrite.
 * @returns `into`.
 */
export function copyFrameInto(frame: Readonly<LipSyncFrame>, into: LipSyncFrame): LipSyncFrame {
  into.time = frame.time;
  into.kiss = frame.kiss;
  into.lipsClosed = frame.lipsClosed;
  into.mouthOpen = frame.mouthOpen;
  // Options can change between frames (engine.setOptions): what this frame lacks, its copy lacks too.
  if (frame.energies) into.energies = copyArray(frame.energies, into.energies);
  else if (into.energies) delete into.energies;
  if (frame.features) into.features = Object.assign(into.features ?? {}, frame.features);
  else if (into.features) delete into.features;
  if (frame.spectrum) into.spectrum = copyArray(frame.spectrum, into.spectrum);
  else if (into.spectrum) delete into.spectrum;
  if (frame.vowels) into.vowels = copyVowels(frame.vowels, into.vowels ?? silentVowels());
  else if (into.vowels) delete into.vowels;
  return into;
}

function copyArray(from: Float64Array, into: Float64Array | undefined): Float64Array {
  if (into === undefined || into.length !== from.length) return from.slice();
  into.set(from);
  return into;
}

/**
 * The lip-sync engine: push blocks of samples of any length, get frames at a fixed hop
 * in audio time. The same engine runs in the AudioWorklet, in the CLI and in
 * {@link analyzeBuffer}, so the same samples give the same frames everywhere.
 *
 * Frame i (i = 1, 2, …) ends at sample `i·hopSize`, or at `round(i·sampleRate/frameRate)`
 * when a frame rate is set, so fractional hops never drift. Each frame analyses the
 * fftSize samples before its end; before the first fftSize samples the missing
 * history is silence, as in a new AnalyserNode.
 *
 * @example
 * ```ts
 * const engine = new LipSyncEngine(48000, { preset: 'paper' });
 * engine.push(samples, (frame) => console.log(frame.time, frame.mouthOpen));
 * ```
 */
export class LipSyncEngine {
  /** Sample rate in Hz. */
  readonly sampleRate: number;
  private resolved: ResolvedOptions;
  private model: PaperModel | DefaultModel;
  private ring: Float32Array;
  private writeIndex = 0;
  private samplesIn = 0;
  private frameIndex = 0;
  private nextFrameEnd = 0;
  private clockOrigin = 0;
  private readonly frame: LipSyncFrame = { time: 0, kiss: 0, lipsClosed: 0, mouthOpen: 0 };

  /**
   * @param sampleRate - Sample rate of the pushed audio in Hz, 3000 … 768000.
   * @param options - Engine options; default `{}` (the default preset).
   * @throws {@link LipSyncError} for an invalid sample rate or option.
   */
  constructor(sampleRate: number, options: LipSyncOptions = {}) {
    assertSampleRate(sampleRate);
    this.sampleRate = sampleRate;
    this.resolved = resolveOptions(options);
    this.model = this.createModel(this.resolved);
    this.ring = new Float32Array(this.model.historyLength);
    this.attachOutputs();
    this.nextFrameEnd = this.frameEnd(1);
  }

  /** The options in force, resolved against the preset. */
  get options(): ResolvedOptions {
    return this.resolved;
  }

  /** Number of samples pushed since construction or the last {@link LipSyncEngine.reset}. */
  get samplesProcessed(): number {
    return this.samplesIn;
  }

  /** Hop between frames in seconds (the mean hop when a frame rate does not divide the sample rate). */
  get hopSeconds(): number {
    const { hopSize, frameRate } = this.resolved;
    return hopSize !== null ? hopSize / this.sampleRate : 1 / (frameRate as number);
  }

  /**
   * Samples each frame analyses: `fftSize` for the paper model, 16 ms of audio for the default model (256 at
   * 16 kHz, 706 at 44.1 kHz), whatever `options.fftSize` says.
   */
  get windowSamples(): number {
    return this.model.historyLength;
  }

  /**
   * How late the frames are against the audio they describe, in seconds: half the analysis window plus the
   * group delay of the model's smoothing, from the options in force (see {@link analysisDelaySeconds}).
   * Offline analysis ({@link OfflineAnalysis}, `analyzeBuffer`) shifts the frames earlier by this much.
   */
  get delaySeconds(): number {
    return analysisDelaySeconds(this.resolved, this.model.historyLength, this.sampleRate, this.hopSeconds);
  }

  /**
   * Changes options while running. δ, τ, γ and the band edges (same count) change
   * without losing state; a new preset, fftSize or band count rebuilds the analysis
   * (its smoothing restarts) but keeps the audio history and the frame clock.
   * Options not named keep their current values, unless `preset` is given, in
   * which case unnamed ones take the new preset's values.
   *
   * @param changes - The options to change.
   * @throws {@link LipSyncError} for an invalid option; the engine is then unchanged.
   */
  setOptions(changes: LipSyncOptions): void {
    const current = this.resolved;
    const next = mergeOptions(current, changes);
    const rebuild =
      next.model !== current.model ||
      next.fftSize !== current.fftSize ||
      next.bandEdges.length !== current.bandEdges.length;
    this.resolved = next;
    if (rebuild) {
      this.model = this.createModel(next);
      if (this.model.historyLength !== this.ring.length) this.resizeRing(this.model.historyLength);
    } else {
      this.model.update(next, this.sampleRate, this.hopSeconds);
    }
    this.attachOutputs();
    if (next.hopSize !== current.hopSize || next.frameRate !== current.frameRate) {
      this.frameIndex = 0;
      this.restartClockAt(this.samplesIn);
    }
  }

  /** Forgets all audio and smoothing state; the next sample pushed is time 0 again. */
  reset(): void {
    this.model.reset();
    this.ring.fill(0);
    this.writeIndex = 0;
    this.samplesIn = 0;
    this.frameIndex = 0;
    this.clockOrigin = 0;
    this.nextFrameEnd = this.frameEnd(1);
  }

  /**
   * Feeds samples and emits every frame whose end falls inside them, in order.
   * Non-finite samples (NaN, ±Infinity) are treated as silence.
   *
   * @param samples - Mono samples, linear, full scale ±1, any length (0 is fine).
   * @param onFrame - Called once per completed frame with the reused frame object.
   * @returns The number of frames emitted.
   */
  push(samples: ArrayLike<number>, onFrame: FrameListener): number {
    const length = samples.length;
    const ring = this.ring;
    const size = ring.length;
    let emitted = 0;
    let offset = 0;
    // A typed array is copied with set(), which converts each value to float32 exactly as the loop below does.
    const typed = ArrayBuffer.isView(samples) ? (samples as unknown as Float32Array) : null;
    while (offset < length) {
      const untilFrame = this.nextFrameEnd - this.samplesIn;
      const count = Math.min(length - offset, untilFrame);
      let write = this.writeIndex;
      let done = 0;
      while (done < count) {
        const run = Math.min(count - done, size - write);
        const from = offset + done;
        // Non-finite samples are silenced when the analyser reads the ring, not here. set() with a view allocates
        // the view, yet copies a few hundred samples about four times as fast as a loop.
        if (typed !== null) ring.set(typed.subarray(from, from + run), write);
        else for (let i = 0; i < run; i++) ring[write + i] = samples[from + i] as number;
        done += run;
        write = write + run === size ? 0 : write + run;
      }
      this.writeIndex = write;
      this.samplesIn += count;
      offset += count;
      if (this.samplesIn === this.nextFrameEnd) {
        this.emit(onFrame);
        emitted++;
      }
    }
    return emitted;
  }

  private createModel(options: ResolvedOptions): PaperModel | DefaultModel {
    const hop = options.hopSize !== null ? options.hopSize / this.sampleRate : 1 / (options.frameRate as number);
    return options.model === 'default'
      ? new DefaultModel(options, this.sampleRate, hop)
      : new PaperModel(options, this.sampleRate, hop);
  }

  private frameEnd(index: number): number {
    const { hopSize, frameRate } = this.resolved;
    const hops = hopSize !== null ? index * hopSize : Math.round((index * this.sampleRate) / (frameRate as number));
    return this.clockOrigin + Math.max(hops, 1);
  }

  private restartClockAt(sample: number): void {
    this.clockOrigin = sample;
    this.nextFrameEnd = this.frameEnd(1);
  }

  private emit(onFrame: FrameListener): void {
    const frame = this.frame;
    this.model.analyse(this.ring, this.writeIndex, frame);
    frame.time = this.samplesIn / this.sampleRate;
    this.frameIndex++;
    let next = this.frameEnd(this.frameIndex + 1);
    // With a frame rate above the sample rate two frames can round to the same sample; keep the hop ≥ 1.
    while (next <= this.samplesIn) {
      this.frameIndex++;
      next = this.frameEnd(this.frameIndex + 1);
    }
    this.nextFrameEnd = next;
    onFrame(frame);
  }

  private attachOutputs(): void {
    const frame = this.frame;
    if (this.resolved.includeEnergies) frame.energies = this.model.energies;
    else delete frame.energies;
    if (this.resolved.includeEnergies && this.model instanceof DefaultModel) frame.features = this.model.features;
    else delete frame.features;
    if (this.resolved.includeSpectrum) frame.spectrum = this.model.processed;
    else delete frame.spectrum;
    const vowels = this.model.vowels;
    if (vowels) frame.vowels = vowels;
    else delete frame.vowels;
  }

  private resizeRing(size: number): void {
    const old = this.ring;
    const next = new Float32Array(size);
    const keep = Math.min(size, old.length);
    for (let i = 0; i < keep; i++) {
      const from = (this.writeIndex - keep + i + old.length) % old.length;
      next[size - keep + i] = old[from] as number;
    }
    this.ring = next;
    this.writeIndex = 0;
  }
}
