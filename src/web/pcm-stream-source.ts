// The PCM stream's main-thread half (see pcm-stream.ts for its API): flow control into the audio thread's ring,
// the clock estimates between the player's reports, the events, and the gate that makes an interrupt silent at once.
import { TypedEmitter, type Unsubscribe } from './events.js';
import { LipSyncWebError } from './errors.js';
import type { LipSyncNode } from './lipsync-node.js';
import { chunkToFloat, decodeBase64, type PcmChunk, type PcmFormat } from './pcm-chunks.js';
import type { PcmStream, PcmStreamEvents, PcmStreamMoment, PcmStreamOptions, PcmStreamState } from './pcm-stream.js';
import { PLAYER_PROCESSOR_NAME, type FromPlayer, type PlayerConfig, type ToPlayer } from './protocol.js';
import { wirePlayback, withPlaybackControls } from './sources.js';

/** Length of the fade that silences the heard path on an interrupt, in seconds: short enough to be "at once", long enough not to click. */
const INTERRUPT_FADE_SECONDS = 0.003;

/** @internal The {@link PcmStream} that `createPcmStream` returns. */
export class Stream implements PcmStream {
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
    if (this.disposed) return;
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
    // The mouth rests now; the reset is repeated once the audio thread has cut (see onInterrupted).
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
    this.currentState = 'ended';
    this.emitter.emit('ended', { playedSeconds: this.playedSeconds });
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
    // The node's reset in interrupt() may have reached its processor a quantum before the cut, and analysed speech
    // since: reset again, now that the player is silent, so the mouth rests whatever order the two messages took.
    if (this.node.state !== 'disposed') this.node.reset();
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
