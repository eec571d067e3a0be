// A source for audio that arrives in chunks (streaming TTS, a voice agent's WebSocket): a jitter buffer and gapless
// player on the audio thread (`pcm-player.processor.ts`), heard through the visual lead like the other playback
// sources, with the underrun, drain and barge-in events a conversation needs.
import { LipSyncError } from '../core/errors.js';
import { assertSampleRate } from '../core/options.js';
import { TypedEmitter, type Unsubscribe } from './events.js';
import { LipSyncWebError } from './errors.js';
import type { LipSyncNode } from './lipsync-node.js';
import { chunkToFloat, decodeBase64, type PcmChunk, type PcmFormat } from './pcm-chunks.js';
import { PLAYER_PROCESSOR_NAME, type FromPlayer, type PlayerConfig, type ToPlayer } from './protocol.js';
import { wirePlayback, withPlaybackControls, type PlaybackOptions, type PlaybackSource } from './sources.js';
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
/** Length of the fade that silences the heard path on an interrupt, in seconds: short enough to be "at once", long enough not to click. */
const INTERRUPT_FADE_SECONDS = 0.003;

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

class Stream implements PcmStream {
  readonly kind = 'pcm-stream';
  readonly player: AudioWorkletNode;
  readonly output: AudioNode;
  readonly sampleRate: number;
  declare readonly leadNode: DelayNode | null;
  declare leadMs: number;
  declare volume: number;
  declare readonly volumeNode: GainNode | null;
  private readonly emitter = new TypedEmitter<PcmStreamEvents>();
  private readonly gate: GainNode | null;
  private readonly ringFrames: number;
  private readonly disconnect: () => void;
  private readonly forget: () => void;
  private currentState: PcmStreamState = 'buffering';
  private endCalled = false;
  private disposed = false;
  /** Input frames pushed since creation (sent to the audio thread or waiting here). */
  private pushed = 0;
  /** Input frames sent to the audio thread. */
  private sent = 0;
  /** Input frames the audio thread has released (reported), so the ring's free space is `ringFrames - (sent - consumed)`. */
  private consumed = 0;
  /** Chunks waiting for room in the ring. */
  private readonly backlog: Float32Array<ArrayBuffer>[] = [];
  /** Last report of the audio thread: input frames passed (played or dropped), at which context frame, playing or not. */
  private passedAt = { passed: 0, frame: 0, playing: false };
  private dropped = 0;
  private utteranceStart = 0;
  private endTimer: ReturnType<typeof setTimeout> | null = null;

  constructor(
    private readonly node: LipSyncNode,
    private readonly options: PcmStreamOptions,
    private readonly channels: number,
    private readonly format: PcmFormat,
    thresholdMs: number,
    capacitySeconds: number,
  ) {
    const context = node.context;
    this.sampleRate = options.sampleRate;
    this.ringFrames = Math.ceil(capacitySeconds * options.sampleRate);
    for (const key of Object.keys(options.listeners ?? {}) as (keyof PcmStreamEvents)[]) {
      const listener = options.listeners?.[key];
      if (listener) this.emitter.on(key, listener as (value: unknown) => void);
    }
    const config: PlayerConfig = {
      inputRate: options.sampleRate,
      channels,
      ringFrames: this.ringFrames,
      startFrames: Math.round((thresholdMs / 1000) * options.sampleRate),
    };
    this.player = new AudioWorkletNode(context, PLAYER_PROCESSOR_NAME, {
      numberOfInputs: 0,
      numberOfOutputs: 1,
      outputChannelCount: [channels],
      processorOptions: config,
    });
    this.player.port.onmessage = (event: MessageEvent<FromPlayer>) => this.receive(event.data);
    this.output = this.player;
    // The gate sits after the lead delay, so an interrupt silences what the delay still holds.
    const heard = options.output ?? true;
    this.gate = heard ? context.createGain() : null;
    this.gate?.connect(options.destination ?? context.destination);
    const playback = { ...options, ...(this.gate ? { destination: this.gate } : {}) };
    const wired = wirePlayback(node, this.player, this.player, playback, true);
    this.disconnect = wired.disconnect;
    withPlaybackControls(this, wired.leadNode, wired.volumeNode, options);
    Object.defineProperty(this, 'leadNode', { enumerable: true, value: wired.leadNode });
    this.forget = node.attachSource({
      kind: 'PCM stream',
      // A stream is silent while it waits for audio: never a fault of the input.
      describeSilence: () => null,
      checkEnded: () => null,
      dispose: () => this.dispose(),
    });
  }

  get state(): PcmStreamState {
    return this.currentState;
  }

  get bufferedSeconds(): number {
    return Math.max(0, this.pushed - this.passedEstimate()) / this.sampleRate;
  }

  get playedSeconds(): number {
    return Math.max(0, this.passedEstimate() - this.dropped) / this.sampleRate;
  }

  on<K extends keyof PcmStreamEvents>(type: K, listener: (value: PcmStreamEvents[K]) => void): Unsubscribe {
    return this.emitter.on(type, listener);
  }

  push(chunk: PcmChunk): void {
    this.assertOpen();
    this.enqueue(chunkToFloat(chunk, this.format, this.channels));
  }

  pushBase64(text: string): void {
    this.assertOpen();
    this.enqueue(chunkToFloat(decodeBase64(text), this.format, this.channels));
  }

  end(): void {
    if (this.endCalled || this.disposed) return;
    this.endCalled = true;
    this.post({ type: 'end' });
  }

  interrupt(): void {
    if (this.disposed || this.currentState === 'ended') return;
    this.backlog.length = 0;
    this.pushed = this.sent;
    // Everything sent so far is now played or dropped; the audio thread's reply says which.
    this.passedAt = { passed: this.sent, frame: 0, playing: false };
    this.post({ type: 'interrupt' });
    const gain = this.gate?.gain;
    if (gain) {
      const now = this.node.context.currentTime;
      gain.cancelScheduledValues(now);
      gain.setValueAtTime(gain.value, now);
      gain.linearRampToValueAtTime(0, now + INTERRUPT_FADE_SECONDS);
    }
    if (this.node.state !== 'disposed') this.node.reset();
    if (!this.endCalled) this.setState('buffering');
  }

  dispose(): void {
    if (this.disposed) return;
    this.disposed = true;
    if (this.endTimer) clearTimeout(this.endTimer);
    this.post({ type: 'dispose' });
    this.player.port.onmessage = null;
    this.disconnect();
    this.player.disconnect();
    this.gate?.disconnect();
    this.forget();
    const wasEnded = this.currentState === 'ended';
    this.currentState = 'ended';
    if (!wasEnded) this.emitter.emit('ended', { playedSeconds: this.playedSeconds });
    this.emitter.clear();
  }

  private assertOpen(): void {
    if (this.disposed) throw new LipSyncWebError('push after the PCM stream was disposed', 'stream-ended');
    if (this.endCalled)
      throw new LipSyncWebError('push after end(): create a new stream for new audio', 'stream-ended');
  }

  private post(message: ToPlayer, transfer: Transferable[] = []): void {
    if (!this.disposed || message.type === 'dispose') this.player.port.postMessage(message, transfer);
  }

  private enqueue(samples: Float32Array<ArrayBuffer>): void {
    if (samples.length === 0) return;
    this.pushed += samples.length / this.channels;
    this.backlog.push(samples);
    this.feed();
  }

  /** Sends what waits here into the ring, as far as it has room (never overwriting frames the player still reads). */
  private feed(): void {
    while (this.backlog.length > 0) {
      const room = this.ringFrames - (this.sent - this.consumed);
      if (room <= 0) return;
      const head = this.backlog[0] as Float32Array<ArrayBuffer>;
      const frames = head.length / this.channels;
      const part = frames <= room ? head : head.slice(0, room * this.channels);
      if (part === head) this.backlog.shift();
      else this.backlog[0] = head.slice(room * this.channels);
      this.sent += part.length / this.channels;
      this.post({ type: 'chunk', samples: part }, [part.buffer]);
    }
  }

  /** Input frames passed (played or dropped) now: the last report, advanced along the context clock while playing. */
  private passedEstimate(): number {
    const at = this.passedAt;
    if (!at.playing) return at.passed;
    const rate = this.node.context.sampleRate;
    const since = Math.max(0, this.node.context.currentTime - at.frame / rate);
    return Math.min(this.sent, at.passed + Math.floor(since * this.sampleRate));
  }

  private moment(frame: number, passed: number): PcmStreamMoment {
    return {
      contextTime: frame / this.node.context.sampleRate,
      playedSeconds: (passed - this.dropped) / this.sampleRate,
    };
  }

  private receive(message: FromPlayer): void {
    if (this.disposed) return;
    switch (message.type) {
      case 'progress':
        this.consumed = message.consumed;
        this.feed();
        return;
      case 'playing':
        this.passedAt = { passed: message.played, frame: message.frame, playing: true };
        this.setState('playing');
        this.emitter.emit('playing', this.moment(message.frame, message.played));
        return;
      case 'underrun':
        this.passedAt = { passed: message.played, frame: message.frame, playing: false };
        this.setState('starved');
        this.emitter.emit('underrun', this.moment(message.frame, message.played));
        return;
      case 'interrupted':
        this.onInterrupted(message);
        return;
      case 'drained':
        this.passedAt = { passed: message.played, frame: message.frame, playing: false };
        this.setState('drained');
        this.emitter.emit('drained', this.moment(message.frame, message.played));
        // Ended once the last sample has also left the lead delay.
        this.endTimer = setTimeout(() => this.dispose(), (this.leadNode ? this.leadMs : 0) + 20);
        return;
    }
  }

  private onInterrupted(message: Extract<FromPlayer, { type: 'interrupted' }>): void {
    const rate = this.node.context.sampleRate;
    const moment = this.moment(message.frame, message.played);
    const playedTotal = message.played - this.dropped;
    const utterance = (playedTotal - this.utteranceStart) / this.sampleRate;
    const leadSeconds = this.leadNode ? this.leadMs / 1000 : 0;
    this.consumed = message.consumed;
    this.passedAt = { passed: message.played + message.dropped, frame: message.frame, playing: false };
    this.dropped += message.dropped;
    this.utteranceStart = playedTotal;
    // The delay holds the last `lead` of audio played before the cut: the gate opens again once that has passed.
    this.gate?.gain.setValueAtTime(1, Math.max(this.node.context.currentTime, message.frame / rate + leadSeconds));
    this.emitter.emit('interrupted', {
      ...moment,
      utteranceSeconds: utterance,
      heardSeconds: Math.max(0, utterance - leadSeconds),
      droppedSeconds: message.dropped / this.sampleRate,
    });
    this.feed();
  }

  private setState(state: PcmStreamState): void {
    this.currentState = state;
  }
}
