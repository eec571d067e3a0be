// The public face of the PCM stream (options, events, the factory; the class is in pcm-stream-source.ts): a source for audio that arrives in chunks (streaming TTS, a voice agent's WebSocket): a jitter buffer and gapless
// player on the audio thread (`pcm-player.processor.ts`), heard through the visual lead like the other playback
// sources, with the underrun, drain and barge-in events a conversation needs.
import { LipSyncError } from '../core/errors.js';
import { assertSampleRate } from '../core/options.js';
import type { Unsubscribe } from './events.js';
import { LipSyncWebError } from './errors.js';
import type { LipSyncNode } from './lipsync-node.js';
import type { PcmChunk, PcmFormat } from './pcm-chunks.js';
import { Stream } from './pcm-stream-source.js';
import type { PlaybackOptions, PlaybackSource } from './sources.js';
import { ensureLipSyncWorklet } from './worklet-loader.js';

/**
 * Default start threshold of a PCM stream, in milliseconds of audio buffered before playback starts (and resumes
 * after an underrun). A WebSocket on a sound connection delivers TTS chunks with tens of milliseconds of jitter;
 * 100 ms absorbs that while adding little to the delay before the first word. Raise it on mobile networks.
 */
export const DEFAULT_START_THRESHOLD_MS = 100;

/**
 * Default size of the stream's ring on the audio thread, in seconds of input. Audio pushed further ahead waits on
 * the main thread and moves into the ring as it plays, so a TTS that sends a long answer faster than real time
 * loses nothing; the ring only bounds what the audio thread holds.
 */
export const DEFAULT_STREAM_CAPACITY_SECONDS = 10;

/** Where a stream is: waiting for its start threshold, playing, starved (underrun), played out, or ended. */
export type PcmStreamState = 'buffering' | 'playing' | 'starved' | 'drained' | 'ended';

/** What a stream event tells: when, on the context clock, and how far the stream had played. */
export interface PcmStreamMoment {
  /** Context time (`AudioContext.currentTime` units, s) of the event's sample on the analysis path; heard `leadMs` later. */
  contextTime: number;
  /** Seconds of the stream's audio played into the lip-sync node so far (interrupted audio not counted). */
  playedSeconds: number;
}

/** What {@link PcmStream.interrupt} cut. */
export interface PcmStreamInterruption extends PcmStreamMoment {
  /** Seconds of the interrupted utterance (the audio pushed since creation or the previous interrupt) played. */
  utteranceSeconds: number;
  /**
   * Seconds of that utterance the listener heard: `utteranceSeconds` minus what was still in the lead delay, which
   * the interrupt silenced too. What a voice agent reports as the point of interruption (e.g. to truncate its reply).
   */
  heardSeconds: number;
  /** Seconds of pushed audio dropped unplayed. */
  droppedSeconds: number;
}

/** Events of a {@link PcmStream}. */
export interface PcmStreamEvents {
  /** Playback started or resumed: the start threshold was reached (or `end()` was called with less). */
  playing: PcmStreamMoment;
  /** The buffer ran dry before `end()`: playback is starved (silence, the mouth closes) until it refills. */
  underrun: PcmStreamMoment;
  /** After `end()`: the last sample has been played into the lip-sync node. */
  drained: PcmStreamMoment;
  /** The stream is over: the last sample has been heard (drained plus the lead) or it was disposed. */
  ended: { playedSeconds: number };
  /** {@link PcmStream.interrupt} took effect on the audio thread. */
  interrupted: PcmStreamInterruption;
}

/** Options of {@link createPcmStream}. */
export interface PcmStreamOptions extends PlaybackOptions {
  /** Rate of the pushed audio in Hz, an integer 3000 … 768000 (required); resampled to the context's rate. */
  sampleRate: number;
  /** Interleaved channels per frame, 1 … 8; default 1. */
  channels?: number;
  /** Sample format of raw bytes (ArrayBuffer, Uint8Array, base64); default `'s16'` (little-endian). */
  format?: PcmFormat;
  /** Milliseconds of audio buffered before playback starts or resumes after an underrun, 0 … 10000; default {@link DEFAULT_START_THRESHOLD_MS}. */
  startThresholdMs?: number;
  /** Seconds of input the audio thread's ring holds, 1 … 600; default {@link DEFAULT_STREAM_CAPACITY_SECONDS}. */
  capacitySeconds?: number;
  /** URL of `lipsync.worklet.js` when the node did not load it (the analyser backend); default: next to this module. */
  workletUrl?: string | URL;
  /** Listeners attached before anything can happen. */
  listeners?: { [K in keyof PcmStreamEvents]?: (value: PcmStreamEvents[K]) => void };
}

/** A chunked PCM source, returned by {@link createPcmStream}. */
export interface PcmStream extends PlaybackSource {
  readonly kind: 'pcm-stream';
  /** The player (an AudioWorkletNode with one output of `channels` channels). */
  readonly player: AudioWorkletNode;
  /** Rate of the pushed audio in Hz. */
  readonly sampleRate: number;
  /** Where the stream is. */
  readonly state: PcmStreamState;
  /** Seconds of pushed audio not yet played (an estimate between the audio thread's reports, exact at them). */
  readonly bufferedSeconds: number;
  /** Seconds of audio played into the lip-sync node so far (interrupted audio not counted). */
  readonly playedSeconds: number;
  /**
   * Queues a chunk. An `Int16Array` is taken as 16-bit samples and a `Float32Array` as float samples; raw bytes
   * (ArrayBuffer, Uint8Array, DataView) are read in the stream's `format`. Frames are interleaved.
   *
   * @throws {@link LipSyncWebError} `bad-chunk` for another type, a partial frame (an odd byte length for `s16`) or
   *   a non-finite sample; `stream-ended` after {@link PcmStream.end} or dispose.
   */
  push(chunk: PcmChunk): void;
  /** Queues base64-encoded bytes in the stream's `format` (see {@link decodeBase64Pcm16}); throws as {@link PcmStream.push}. */
  pushBase64(text: string): void;
  /** No more audio will come: what is buffered plays out (even below the start threshold), then `drained` and `ended`. */
  end(): void;
  /**
   * Barge-in: drops what is buffered and silences the sound at once (the lead delay's contents too, with a 3 ms
   * fade), and resets the lip-sync node's analysis so that the mouth is at rest from the next frames. The stream
   * stays open: audio pushed afterwards starts a new utterance after the start threshold.
   */
  interrupt(): void;
  /**
   * Subscribes to an event.
   *
   * @returns A function that unsubscribes.
   */
  on<K extends keyof PcmStreamEvents>(type: K, listener: (value: PcmStreamEvents[K]) => void): Unsubscribe;
}

const MAX_CHANNELS = 8;

function assertRange(name: string, value: number, min: number, max: number, unit: string): number {
  if (typeof value !== 'number' || !(value >= min && value <= max)) {
    throw new LipSyncError(`${name} must be a number${unit} in [${min}, ${max}] (got ${String(value)})`);
  }
  return value;
}

/**
 * Creates a source for audio that arrives in chunks: push PCM as it comes (a TTS stream, a voice agent's
 * WebSocket), and it plays gaplessly in the node's context, into the lip-sync node and, delayed by the visual lead,
 * to the speakers. Playback starts once `startThresholdMs` is buffered; if the chunks fall behind, it reports an
 * `underrun`, plays silence (the mouth closes) and resumes cleanly once the threshold is buffered again. The audio
 * thread plays exactly `resamplePcm` of the concatenated chunks, with silence only where it starved.
 *
 * @example
 * ```ts
 * const stream = await createPcmStream(lipsync, { sampleRate: 24000 });
 * socket.onmessage = (event) => stream.pushBase64(JSON.parse(event.data).delta);
 * userStartsTalking(() => stream.interrupt());
 * ```
 *
 * @param node - The lip-sync node; its context plays the stream (realtime, or offline for rendering).
 * @param options - Format, buffering and playback; `sampleRate` is required.
 * @throws {@link LipSyncError} `invalid-option` for an invalid option; {@link LipSyncWebError} `worklet-unavailable`
 *   when the context has no AudioWorklet.
 */
export async function createPcmStream(node: LipSyncNode, options: PcmStreamOptions): Promise<PcmStream> {
  if (options === null || typeof options !== 'object') {
    throw new LipSyncError('createPcmStream needs options with the sampleRate of the pushed audio');
  }
  if (!Number.isInteger(options.sampleRate)) {
    throw new LipSyncError(`sampleRate must be an integer number of Hz (got ${String(options.sampleRate)})`);
  }
  assertSampleRate(options.sampleRate);
  const channels = options.channels ?? 1;
  if (!Number.isInteger(channels) || channels < 1 || channels > MAX_CHANNELS) {
    throw new LipSyncError(`channels must be an integer in [1, ${MAX_CHANNELS}] (got ${String(channels)})`);
  }
  const format = options.format ?? 's16';
  if (format !== 's16' && format !== 'f32')
    throw new LipSyncError(`format must be "s16" or "f32" (got ${String(format)})`);
  const thresholdMs = assertRange(
    'startThresholdMs',
    options.startThresholdMs ?? DEFAULT_START_THRESHOLD_MS,
    0,
    10000,
    ' of milliseconds',
  );
  const capacity = assertRange(
    'capacitySeconds',
    options.capacitySeconds ?? DEFAULT_STREAM_CAPACITY_SECONDS,
    1,
    600,
    ' of seconds',
  );
  if (!Number.isInteger(node.context.sampleRate))
    throw new LipSyncWebError('the context rate is not an integer number of Hz', 'not-supported');
  await ensureLipSyncWorklet(node.context, options.workletUrl);
  if (node.state === 'disposed') throw new LipSyncWebError('the lip-sync node was disposed', 'disposed');
  return new Stream(node, options, channels, format, thresholdMs, capacity);
}
