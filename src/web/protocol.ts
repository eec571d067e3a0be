import type { LipSyncOptions } from '../core/options.js';
import { silentVowels, type VowelWeights } from '../core/vowels.js';

/** @internal Name under which the processor registers itself in the AudioWorkletGlobalScope. */
export const PROCESSOR_NAME = 'lipsync-live';

/**
 * Values per frame record in messages and in the shared ring, before the optional energies
 * and spectrum: time (s since the node began), contextTime (s on the context clock),
 * kiss, lipsClosed, mouthOpen, then the five vowel weights a i u e o (NaN when the frame has none).
 */
export const FRAME_HEADER = 10;

/** Index in a frame record of the first vowel weight (a; then i, u, e, o). */
export const VOWEL_SLOT = 5;

/** Writes a frame's vowel weights into a record at `at` (its start), NaN when it has none. */
export function writeVowels(vowels: Readonly<VowelWeights> | undefined, data: Float64Array, at: number): void {
  const slot = at + VOWEL_SLOT;
  data[slot] = vowels ? vowels.a : Number.NaN;
  data[slot + 1] = vowels ? vowels.i : Number.NaN;
  data[slot + 2] = vowels ? vowels.u : Number.NaN;
  data[slot + 3] = vowels ? vowels.e : Number.NaN;
  data[slot + 4] = vowels ? vowels.o : Number.NaN;
}

/**
 * Reads the vowel weights of the record at `at` into `target.vowels` (an object kept and updated in place), or
 * deletes `target.vowels` when the record has none.
 */
export function readVowels(data: Float64Array, at: number, target: { vowels?: VowelWeights }): void {
  const slot = at + VOWEL_SLOT;
  const a = data[slot] as number;
  if (Number.isNaN(a)) {
    delete target.vowels;
    return;
  }
  const vowels = (target.vowels ??= silentVowels());
  vowels.a = a;
  vowels.i = data[slot + 1] as number;
  vowels.u = data[slot + 2] as number;
  vowels.e = data[slot + 3] as number;
  vowels.o = data[slot + 4] as number;
}

/** Frames the shared ring holds; the main thread must read at least this often (0.68 s at hop 128, 48 kHz). */
export const SHARED_CAPACITY = 256;

/** Int32 slots before the frame data in the shared buffer: [0] frames written so far. */
export const SHARED_HEADER_INTS = 2;

/** Bytes of the shared buffer for {@link SHARED_CAPACITY} frames of {@link FRAME_HEADER} values. */
export const SHARED_BYTES = SHARED_HEADER_INTS * 4 + SHARED_CAPACITY * FRAME_HEADER * 8;

/** `processorOptions` of the lip-sync AudioWorkletNode. */
export interface ProcessorConfig {
  /** Engine options, already validated on the main thread. */
  options: LipSyncOptions;
  /** Exact-zero input longer than this, in seconds, is reported; 0 disables the check. */
  silenceSeconds: number;
  /** Where frames go when the page is cross-origin isolated; `null` for messages. */
  shared: SharedArrayBuffer | null;
}

/** Messages from the main thread to the processor. */
export type ToProcessor =
  | { type: 'options'; options: LipSyncOptions }
  | { type: 'reset' }
  | { type: 'pause' }
  | { type: 'resume' }
  /** Start judging silence afresh (a source was attached): forget the zeros counted so far. */
  | { type: 'watch-silence' }
  | { type: 'dispose' };

/** Messages from the processor to the main thread. */
export type FromProcessor =
  | {
      type: 'frames';
      /** Frame records back to back, `stride` values each. */
      data: Float64Array;
      stride: number;
      energies: number;
      spectrum: number;
    }
  | { type: 'input'; silent: boolean; contextTime: number }
  | { type: 'error'; message: string }
  | { type: 'disposed'; quanta: number; discontinuities: number };

/** @internal Name of the PCM stream player's processor, registered by the same module. */
export const PLAYER_PROCESSOR_NAME = 'lipsync-live-pcm-player';

/** @internal `processorOptions` of the PCM stream player. */
export interface PlayerConfig {
  /** Rate of the pushed audio in Hz (the processor resamples it to the context's rate). */
  inputRate: number;
  /** Interleaved channels per frame. */
  channels: number;
  /** Frames of input the ring holds (at the input rate). */
  ringFrames: number;
  /** Input frames buffered before playback starts or resumes after an underrun. */
  startFrames: number;
}

/** @internal Messages from the main thread to the player. */
export type ToPlayer =
  /** Interleaved float samples at the input rate, whole frames; the main thread never overfills the ring. */
  { type: 'chunk'; samples: Float32Array } | { type: 'end' } | { type: 'interrupt' } | { type: 'dispose' };

/**
 * @internal Messages from the player. `frame` is a context frame (`currentFrame` units), `consumed` the input
 * frames the ring has released so far (absolute, including dropped ones), `played` the input frames played.
 */
export type FromPlayer =
  | { type: 'playing'; frame: number; played: number }
  | { type: 'underrun'; frame: number; played: number }
  | { type: 'progress'; consumed: number }
  | { type: 'drained'; frame: number; played: number }
  | { type: 'interrupted'; frame: number; played: number; dropped: number; consumed: number };
