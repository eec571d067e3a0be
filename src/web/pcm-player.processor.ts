/**
 * The PCM stream player's AudioWorkletProcessor (see `pcm-stream.ts`), bundled into `lipsync.worklet.js` beside the
 * lip-sync processor (which registers it) so that one module serves both.
 *
 * Why a worklet with a ring rather than one AudioBufferSourceNode per chunk: scheduled buffer sources are gapless
 * only when every start time falls on a sample (Chromium interpolates sub-sample starts), each resamples its chunk
 * alone (a seam at every join when the chunk's rate differs from the context's), every chunk costs a node and an
 * AudioBuffer on both threads, and an interrupt must find and stop each of them. Here the chunks are copied into
 * one ring preallocated at creation, read sample by sample through one resampler whose history spans the joins, so
 * the output is exactly `resamplePcm` of the concatenated stream, with zeros only where the stream starved; an
 * underrun, a start or an interrupt lands on a known context frame. `process()` allocates nothing per quantum or
 * chunk (it posts a message only when playback starts, starves or drains, and when a quarter of the ring has been
 * freed); the only per-chunk object on this thread is the message that carries the chunk, copied into the ring.
 */
import { PolyphaseResampler } from '../core/resampler.js';
import { PLAYER_PROCESSOR_NAME, type FromPlayer, type PlayerConfig, type ToPlayer } from './protocol.js';

interface WorkletProcessor {
  readonly port: MessagePort;
}
declare const AudioWorkletProcessor: {
  prototype: WorkletProcessor;
  new (options?: { processorOptions?: unknown }): WorkletProcessor;
};
declare function registerProcessor(
  name: string,
  processor: new (options: { processorOptions: PlayerConfig }) => WorkletProcessor,
): void;
declare const sampleRate: number;
declare const currentFrame: number;

type PlayerState = 'waiting' | 'playing' | 'starved' | 'done';

class PcmPlayerProcessor extends AudioWorkletProcessor {
  private readonly ring: Float32Array;
  private readonly ringFrames: number;
  private readonly channels: number;
  private readonly startFrames: number;
  private readonly resampler: PolyphaseResampler;
  /** Input frames written into the ring since creation. */
  private written = 0;
  /** Ring frame counter of the current utterance's first input frame (moves on at an interrupt). */
  private origin = 0;
  private state: PlayerState = 'waiting';
  private ended = false;
  private disposed = false;
  private reportedConsumed = 0;

  constructor(init: { processorOptions: PlayerConfig }) {
    super();
    const config = init.processorOptions;
    this.channels = config.channels;
    this.ringFrames = config.ringFrames;
    this.startFrames = config.startFrames;
    this.ring = new Float32Array(config.ringFrames * config.channels);
    this.resampler = new PolyphaseResampler(config.inputRate, sampleRate);
    this.port.onmessage = (event: MessageEvent<ToPlayer>) => this.receive(event.data);
  }

  private send(message: FromPlayer): void {
    this.port.postMessage(message);
  }

  /** Input frames of the current utterance known so far. */
  private get known(): number {
    return this.written - this.origin;
  }

  private get played(): number {
    return this.origin + Math.min(this.known, this.resampler.inputPosition);
  }

  private get consumed(): number {
    return this.origin + this.resampler.inputReleased;
  }

  private receive(message: ToPlayer): void {
    switch (message.type) {
      case 'chunk': {
        const samples = message.samples;
        const at = (this.written % this.ringFrames) * this.channels;
        const room = this.ring.length - at;
        if (samples.length <= room) this.ring.set(samples, at);
        else {
          this.ring.set(samples.subarray(0, room), at);
          this.ring.set(samples.subarray(room), 0);
        }
        this.written += samples.length / this.channels;
        break;
      }
      case 'end':
        this.ended = true;
        if (this.state !== 'playing' && this.resampler.finished(this.known)) this.finish(currentFrame);
        break;
      case 'interrupt': {
        const played = this.played;
        const dropped = this.written - played;
        this.origin = this.written;
        this.resampler.reset();
        this.reportedConsumed = this.written;
        this.send({ type: 'interrupted', frame: currentFrame, played, dropped, consumed: this.written });
        if (this.ended) this.finish(currentFrame);
        else this.state = 'waiting';
        break;
      }
      case 'dispose':
        this.disposed = true;
        this.port.onmessage = null;
        this.port.close();
        break;
    }
  }

  private finish(frame: number): void {
    this.state = 'done';
    this.send({ type: 'drained', frame, played: this.played });
  }

  process(_inputs: Float32Array[][], outputs: Float32Array[][]): boolean {
    if (this.disposed) return false;
    const output = outputs[0] as Float32Array[];
    const quantum = (output[0] as Float32Array).length;
    for (let c = 0; c < output.length; c++) (output[c] as Float32Array).fill(0);
    const resampler = this.resampler;
    if (this.state === 'waiting' || this.state === 'starved') {
      const ahead = this.known - resampler.inputNeeded + 1;
      const ready = this.ended ? !resampler.finished(this.known) : ahead >= Math.max(1, this.startFrames);
      if (!ready) return true;
      this.state = 'playing';
      this.send({ type: 'playing', frame: currentFrame, played: this.played });
    }
    if (this.state !== 'playing') return true;
    const known = this.known;
    for (let k = 0; k < quantum; k++) {
      if (this.ended ? resampler.finished(known) : resampler.inputNeeded > known) {
        if (this.ended) this.finish(currentFrame + k);
        else {
          this.state = 'starved';
          this.send({ type: 'underrun', frame: currentFrame + k, played: this.played });
        }
        break;
      }
      for (let c = 0; c < output.length; c++) {
        const channel = output[c] as Float32Array;
        channel[k] = resampler.sample(this.ring, this.ringFrames, this.channels, c % this.channels, this.origin, known);
      }
      resampler.advance();
    }
    // The main thread refills the ring from what it holds back once it hears that a quarter of it is free.
    if (this.consumed - this.reportedConsumed >= this.ringFrames / 4) {
      this.reportedConsumed = this.consumed;
      this.send({ type: 'progress', consumed: this.reportedConsumed });
    }
    return true;
  }
}

/** @internal Registers the player in the AudioWorkletGlobalScope; called by `lipsync.worklet.ts`. */
export function registerPcmPlayer(): void {
  registerProcessor(PLAYER_PROCESSOR_NAME, PcmPlayerProcessor);
}
