import type { LipWeights } from '../rules.js';
import type { RigWeights } from '../rigs.js';
import { VOWEL_NAMES, copyVowels, silentVowels, type VowelWeights } from '../vowels.js';

/** Where a baked track came from and how it was made; every exporter writes what its format can hold. */
export interface TrackMetadata {
  /** The input's file name without its folders (no absolute paths leave the machine). */
  readonly source: string;
  /** Length of the decoded audio in seconds. */
  readonly duration: number;
  /** Sample rate of the decoded audio in Hz. */
  readonly sampleRate: number;
  /** Output frames per second, in Hz. */
  readonly frameRate: number;
  /** Engine preset name. */
  readonly preset: string;
  /** Engine parameters in force (sensitivity δ, smoothing τ, vocal-tract γ as a number or `auto`, fftSize, analysis frame rate in Hz, band edges in Hz). */
  readonly params: Readonly<Record<string, number | string | readonly number[]>>;
  /**
   * `true`: the frames are the live engine's (late by the analysis delay); `false`: the offline bake, aligned
   * with the audio (see `OfflineAnalysis`). Absent in tracks made before it existed.
   */
  readonly causal?: boolean;
  /** How much earlier than the live engine's the weights were taken, in seconds (0 when causal). */
  readonly shift?: number;
  /** Name and version of the program that wrote the file, e.g. `lipsync-live 0.1.0`. */
  readonly generator: string;
}

/**
 * A baked track: the three paper weights (and the five vowel weights, when the model gave them) sampled at a fixed
 * output frame rate.
 * Frame `k` (k = 0 … frameCount − 1) is at time `k / frameRate` seconds.
 */
export interface LipTrack {
  /** Provenance and parameters. */
  readonly metadata: TrackMetadata;
  /** Number of output frames. */
  readonly frameCount: number;
  /** Kiss weight per output frame, in [0, 1]. */
  readonly kiss: Float32Array;
  /** Lips-closed weight per output frame, in [0, 1]. */
  readonly lipsClosed: Float32Array;
  /** Mouth-open weight per output frame, in [0, 1]. */
  readonly mouthOpen: Float32Array;
  /** The five vowel weights per output frame, in [0, 1]; absent when the frames had none. */
  readonly vowels?: Readonly<Record<keyof VowelWeights, Float32Array>>;
}

/** Time in seconds of output frame `index` of a track. */
export function frameTime(track: LipTrack, index: number): number {
  return index / track.metadata.frameRate;
}

/**
 * Reads the weights of output frame `index` into `out` and returns it: the three, and the five vowel weights into
 * `out.vowels` (an object kept and reused) when the track has them.
 */
export function frameWeights(track: LipTrack, index: number, out: RigWeights): RigWeights {
  out.kiss = track.kiss[index] as number;
  out.lipsClosed = track.lipsClosed[index] as number;
  out.mouthOpen = track.mouthOpen[index] as number;
  const vowels = track.vowels;
  if (vowels) {
    const into = (out.vowels ??= silentVowels()) as VowelWeights;
    readVowelColumns(vowels, index, into);
  } else delete out.vowels;
  return out;
}

/**
 * Receives one output frame of a {@link TrackBuilder}: its index k (time k / frameRate s) and its weights (with
 * `vowels` when the track carries them), stored as the track stores them (float32); the weights object is reused
 * after the call.
 */
export type OutputFrameListener = (index: number, weights: Readonly<RigWeights>) => void;

/**
 * Resamples analysis frames (at the engine's own hop) onto a fixed output frame rate by
 * sample-and-hold: output frame k at t_k = k / frameRate takes the weights of the latest
 * analysis frame whose time (end of its analysed audio) is at or before t_k + tolerance, and
 * zeros (the rest pose) while no analysis frame has ended yet. The tolerance is half a sample
 * period in the CLI: the engine rounds frame ends to whole samples, so at equal rates every
 * analysis frame maps to its own output frame instead of lagging by one on every other frame. Output frames run from t_0 = 0 to the last
 * t_k ≤ duration. Memory: 12 bytes per output frame, so one hour at 60 frames/s is 2.6 MB.
 *
 * @example
 * ```ts
 * const builder = new TrackBuilder(30);
 * engine.push(samples, (frame) => builder.add(frame));
 * const track = builder.finish(metadata);
 * ```
 */
export class TrackBuilder {
  /** Output frames per second, in Hz. */
  readonly frameRate: number;
  private kiss = new Float32Array(1024);
  private lipsClosed = new Float32Array(1024);
  private mouthOpen = new Float32Array(1024);
  private vowels: Record<keyof VowelWeights, Float32Array> | null = null;
  private count = 0;
  private held: LipWeights = { kiss: 0, lipsClosed: 0, mouthOpen: 0 };
  private readonly heldVowels: VowelWeights = silentVowels();
  private readonly stored: RigWeights = { kiss: 0, lipsClosed: 0, mouthOpen: 0 };

  private readonly tolerance: number;
  private readonly onOutputFrame: OutputFrameListener | null;

  /**
   * @param frameRate - Output frames per second in Hz, finite and > 0.
   * @param toleranceSeconds - How much later than t_k an analysis frame may end and still count for
   *   frame k, in seconds, ≥ 0; default 1e-9 (float rounding only).
   * @param onOutputFrame - Called with each output frame as soon as it is decided (by the first analysis frame
   *   after it, or by {@link TrackBuilder.finish}), for output that streams; default none.
   */
  constructor(frameRate: number, toleranceSeconds = 1e-9, onOutputFrame?: OutputFrameListener) {
    if (!Number.isFinite(frameRate) || frameRate <= 0) {
      throw new RangeError(`frameRate must be > 0 Hz (got ${frameRate})`);
    }
    if (!(toleranceSeconds >= 0 && toleranceSeconds < 1 / frameRate)) {
      throw new RangeError(`toleranceSeconds must be in [0, 1/frameRate) (got ${toleranceSeconds})`);
    }
    this.frameRate = frameRate;
    this.tolerance = toleranceSeconds;
    this.onOutputFrame = onOutputFrame ?? null;
  }

  /** Output frames so far. */
  get frameCount(): number {
    return this.count;
  }

  /**
   * Adds one analysis frame; frames must come in time order.
   *
   * @param frame - Its `time` (seconds, end of the analysed audio) and weights (with `vowels` when the model gives
   *   them: the track then carries them from its first frame on, 0 before); copied, so the engine's reused frame is fine.
   */
  add(frame: Readonly<RigWeights> & { readonly time: number }): void {
    // Vowel arrays before the frames this one decides: those frames then stream with the zero vowels the
    // finished track gives them, not with the rig's no-vowel fallback.
    if (frame.vowels) this.vowels ??= vowelArrays(this.kiss.length);
    this.emitUntil(frame.time, false);
    this.held.kiss = frame.kiss;
    this.held.lipsClosed = frame.lipsClosed;
    this.held.mouthOpen = frame.mouthOpen;
    if (frame.vowels) copyVowels(frame.vowels, this.heldVowels);
  }

  /**
   * Ends the track: emits the output frames up to the audio's duration and returns the track.
   *
   * @param metadata - The track's metadata; its `duration` (s) bounds the last frame and its `frameRate` must equal this builder's.
   */
  finish(metadata: TrackMetadata): LipTrack {
    this.emitUntil(metadata.duration, true);
    return {
      metadata,
      frameCount: this.count,
      kiss: this.kiss.subarray(0, this.count),
      lipsClosed: this.lipsClosed.subarray(0, this.count),
      mouthOpen: this.mouthOpen.subarray(0, this.count),
      ...(this.vowels
        ? {
            vowels: Object.fromEntries(
              VOWEL_NAMES.map((name) => [
                name,
                (this.vowels as Record<string, Float32Array>)[name]!.subarray(0, this.count),
              ]),
            ) as Record<keyof VowelWeights, Float32Array>,
          }
        : {}),
    };
  }

  private emitUntil(time: number, inclusive: boolean): void {
    for (;;) {
      const t = this.count / this.frameRate;
      if (inclusive ? t > time + 1e-9 : t + this.tolerance >= time) return;
      this.push();
    }
  }

  private push(): void {
    if (this.count === this.kiss.length) {
      this.kiss = grow(this.kiss);
      this.lipsClosed = grow(this.lipsClosed);
      this.mouthOpen = grow(this.mouthOpen);
      if (this.vowels) for (const name of VOWEL_NAMES) this.vowels[name] = grow(this.vowels[name]);
    }
    const vowels = this.vowels;
    if (vowels) {
      const held = this.heldVowels;
      vowels.a[this.count] = held.a;
      vowels.i[this.count] = held.i;
      vowels.u[this.count] = held.u;
      vowels.e[this.count] = held.e;
      vowels.o[this.count] = held.o;
    }
    this.kiss[this.count] = this.held.kiss;
    this.lipsClosed[this.count] = this.held.lipsClosed;
    this.mouthOpen[this.count] = this.held.mouthOpen;
    if (this.onOutputFrame !== null) {
      // The stored (float32) values, so that a streamed frame carries exactly the numbers of the finished track.
      const stored = this.stored;
      stored.kiss = this.kiss[this.count] as number;
      stored.lipsClosed = this.lipsClosed[this.count] as number;
      stored.mouthOpen = this.mouthOpen[this.count] as number;
      if (vowels) readVowelColumns(vowels, this.count, (stored.vowels ??= silentVowels()) as VowelWeights);
      this.onOutputFrame(this.count, stored);
    }
    this.count++;
  }
}

/** Reads output frame `index` of the five vowel columns into `into` (property by property: no boxing per frame). */
function readVowelColumns(
  columns: Readonly<Record<keyof VowelWeights, Float32Array>>,
  index: number,
  into: VowelWeights,
): void {
  into.a = columns.a[index] as number;
  into.i = columns.i[index] as number;
  into.u = columns.u[index] as number;
  into.e = columns.e[index] as number;
  into.o = columns.o[index] as number;
}

function vowelArrays(length: number): Record<keyof VowelWeights, Float32Array> {
  return Object.fromEntries(VOWEL_NAMES.map((name) => [name, new Float32Array(length)])) as Record<
    keyof VowelWeights,
    Float32Array
  >;
}

function grow(array: Float32Array): Float32Array<ArrayBuffer> {
  const next = new Float32Array(array.length * 2);
  next.set(array);
  return next;
}
