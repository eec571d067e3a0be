/**
 * The lip-sync AudioWorkletProcessor. It runs the core {@link LipSyncEngine} on the render thread:
 * each 128-sample render quantum is written into the engine's ring buffer (its analysis history),
 * and every time a hop completes the engine emits a frame, stamped with its audio time. Frames go
 * to the main thread as one message per quantum that produced any, or into a SharedArrayBuffer.
 *
 * This file is bundled self-contained (fft.js included) into `dist/web/lipsync.worklet.js`.
 */
import { LipSyncEngine } from '../core/engine.js';
import type { LipSyncFrame } from '../core/engine.js';
import {
  FRAME_HEADER,
  PROCESSOR_NAME,
  SHARED_CAPACITY,
  SHARED_HEADER_INTS,
  type FromProcessor,
  type ProcessorConfig,
  type ToProcessor,
  VOWEL_SLOT,
  writeVowels,
} from './protocol.js';
import { ZeroRunDetector } from './silence.js';
import { registerPcmPlayer } from './pcm-player.processor.js';

interface WorkletProcessor {
  readonly port: MessagePort;
}
declare const AudioWorkletProcessor: {
  prototype: WorkletProcessor;
  new (options?: { processorOptions?: unknown }): WorkletProcessor;
};
declare function registerProcessor(
  name: string,
  processor: new (options: { processorOptions: ProcessorConfig }) => WorkletProcessor,
): void;
declare const sampleRate: number;
declare const currentFrame: number;
declare const renderQuantumSize: number | undefined;

class LipSyncProcessor extends AudioWorkletProcessor {
  private readonly engine: LipSyncEngine;
  private readonly silence: ZeroRunDetector;
  private readonly sharedInts: Int32Array | null;
  private readonly sharedFrames: Float64Array | null;
  private originFrame = -1;
  private expectedFrame = -1;
  private quanta = 0;
  private discontinuities = 0;
  private paused = false;
  private disposed = false;
  private batch = new Float64Array(0);
  private batchCount = 0;
  private stride = FRAME_HEADER;
  private energyCount = 0;
  private spectrumCount = 0;
  private readonly silentQuantum = new Float32Array(typeof renderQuantumSize === 'number' ? renderQuantumSize : 128);
  private readonly collect = (frame: Readonly<LipSyncFrame>) => this.store(frame);

  constructor(init: { processorOptions: ProcessorConfig }) {
    super();
    const config = init.processorOptions;
    this.engine = new LipSyncEngine(sampleRate, config.options);
    this.silence = new ZeroRunDetector(Math.round(config.silenceSeconds * sampleRate));
    this.sharedInts = config.shared ? new Int32Array(config.shared, 0, SHARED_HEADER_INTS) : null;
    this.sharedFrames = config.shared
      ? new Float64Array(config.shared, SHARED_HEADER_INTS * 4, SHARED_CAPACITY * FRAME_HEADER)
      : null;
    this.port.onmessage = (event: MessageEvent<ToProcessor>) => this.receive(event.data);
  }

  private receive(message: ToProcessor): void {
    try {
      switch (message.type) {
        case 'options':
          this.engine.setOptions(message.options);
          break;
        case 'reset':
          this.engine.reset();
          this.originFrame = -1;
          break;
        case 'pause':
          this.paused = true;
          break;
        case 'resume':
          this.paused = false;
          this.engine.reset();
          this.originFrame = -1;
          break;
        case 'watch-silence':
          this.silence.restart();
          break;
        case 'dispose':
          this.disposed = true;
          this.send({ type: 'disposed', quanta: this.quanta, discontinuities: this.discontinuities });
          this.port.onmessage = null;
          this.port.close();
          break;
      }
    } catch (error) {
      this.send({ type: 'error', message: error instanceof Error ? error.message : String(error) });
    }
  }

  private send(message: FromProcessor, transfer: Transferable[] = []): void {
    this.port.postMessage(message, transfer);
  }

  process(inputs: Float32Array[][]): boolean {
    if (this.disposed) return false;
    if (this.paused) return true;
    const channel = inputs[0]?.[0];
    // With nothing connected the input has no channels; keep the clock running on silence.
    const block = channel ?? this.silentQuantum;
    if (this.originFrame < 0) {
      this.originFrame = currentFrame;
      this.expectedFrame = currentFrame;
    }
    // A gap in the frame counter means the render thread skipped quanta; the engine clock would drift from the context.
    if (currentFrame !== this.expectedFrame) {
      this.discontinuities++;
      // The quanta not rendered here were not analysed, so the engine's clock fell behind the context's: move the
      // origin by the gap so that `contextTime` stays the context time of the audio the frame analysed.
      this.originFrame += currentFrame - this.expectedFrame;
    }
    this.expectedFrame = currentFrame + block.length;
    this.quanta++;
    const silent = this.silence.push(block);
    if (silent !== null) this.send({ type: 'input', silent, contextTime: currentFrame / sampleRate });
    this.prepareBatch(block.length);
    this.engine.push(block, this.collect);
    this.flush();
    return true;
  }

  private prepareBatch(quantum: number): void {
    const options = this.engine.options;
    const hop = options.hopSize ?? Math.max(1, Math.floor(sampleRate / (options.frameRate as number)));
    const maxFrames = Math.ceil(quantum / hop) + 1;
    if (this.batch.length < maxFrames * this.stride) this.batch = new Float64Array(maxFrames * this.stride);
    this.batchCount = 0;
  }

  private store(frame: Readonly<LipSyncFrame>): void {
    const contextTime = this.originFrame / sampleRate + frame.time;
    // The model decides how many energies and spectrum bins a frame carries; a change starts a new batch.
    const energies = frame.energies?.length ?? 0;
    const spectrum = frame.spectrum?.length ?? 0;
    if (energies !== this.energyCount || spectrum !== this.spectrumCount) {
      this.flush();
      this.energyCount = energies;
      this.spectrumCount = spectrum;
      this.stride = FRAME_HEADER + energies + spectrum;
    }
    if (this.sharedInts && this.sharedFrames && this.stride === FRAME_HEADER) {
      const written = Atomics.load(this.sharedInts, 0);
      const at = (written % SHARED_CAPACITY) * FRAME_HEADER;
      const frames = this.sharedFrames;
      frames[at] = frame.time;
      frames[at + 1] = contextTime;
      frames[at + 2] = frame.kiss;
      frames[at + 3] = frame.lipsClosed;
      frames[at + 4] = frame.mouthOpen;
      writeVowels(frame.vowels, frames, at);
      Atomics.store(this.sharedInts, 0, written + 1);
      return;
    }
    let at = this.batchCount * this.stride;
    if (at + this.stride > this.batch.length) {
      const grown = new Float64Array(this.batch.length * 2 + this.stride);
      grown.set(this.batch);
      this.batch = grown;
    }
    const batch = this.batch;
    batch[at++] = frame.time;
    batch[at++] = contextTime;
    batch[at++] = frame.kiss;
    batch[at++] = frame.lipsClosed;
    batch[at++] = frame.mouthOpen;
    writeVowels(frame.vowels, batch, at - VOWEL_SLOT);
    at += FRAME_HEADER - VOWEL_SLOT;
    if (frame.energies) batch.set(frame.energies, at);
    if (frame.spectrum) batch.set(frame.spectrum, at + energies);
    this.batchCount++;
  }

  private flush(): void {
    if (this.batchCount === 0) return;
    const data = this.batch.slice(0, this.batchCount * this.stride);
    this.send({ type: 'frames', data, stride: this.stride, energies: this.energyCount, spectrum: this.spectrumCount }, [
      data.buffer,
    ]);
    this.batchCount = 0;
  }
}

registerProcessor(PROCESSOR_NAME, LipSyncProcessor);
// The PCM stream player comes with the same module: one URL to serve, one addModule per context.
registerPcmPlayer();
