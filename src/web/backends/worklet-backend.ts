import type { LipSyncOptions, ResolvedOptions } from '../../core/options.js';
import { isOfflineContext } from '../autoplay.js';
import { LipSyncWebError } from '../errors.js';
import type { WebLipSyncFrame } from '../lipsync-node.js';
import {
  FRAME_HEADER,
  PROCESSOR_NAME,
  SHARED_BYTES,
  SHARED_CAPACITY,
  SHARED_HEADER_INTS,
  readVowels,
  type FromProcessor,
  type ProcessorConfig,
  type ToProcessor,
} from '../protocol.js';
import type { FrameBackend, FrameSink, FrameTransport } from './frame-backend.js';

/** What the worklet backend needs beyond the engine options. */
export interface WorkletBackendSettings {
  /** Engine options for the processor, validated on the main thread. */
  readonly options: LipSyncOptions;
  /** Resolved form of `options`, to know whether frames carry energies or a spectrum. */
  readonly resolved: ResolvedOptions;
  /** Exact-zero input longer than this, in seconds, is reported; 0 disables. */
  readonly silenceSeconds: number;
  /** `auto`: a SharedArrayBuffer where the page is cross-origin isolated and the context realtime, else messages. */
  readonly transport: 'auto' | FrameTransport;
}

/**
 * The analysis on the render thread: the core engine inside the lip-sync AudioWorkletProcessor
 * (`lipsync.worklet.ts`). Frames come back as one message per render quantum that produced any, or, on a
 * cross-origin isolated page, through a ring in a SharedArrayBuffer read on the main thread's schedule.
 * The module must already be loaded into the context (see `loadLipSyncWorklet`).
 */
export class WorkletBackend implements FrameBackend {
  readonly name = 'worklet';
  private readonly node: AudioWorkletNode;
  private sharedInts: Int32Array | null = null;
  private sharedFrames: Float64Array | null = null;
  private sharedRead = 0;
  private paused = false;
  private stopped = false;
  private disposing = false;
  private readonly stoppedAck: Promise<void>;
  private acknowledgeStop: () => void = () => undefined;

  /**
   * @param context - The context the module was loaded into.
   * @param input - The node's input; connected to the processor here.
   * @param settings - Options, silence timeout and transport.
   * @param latest - The node's latest frame, written in place for every frame.
   * @param sink - Told of frames, silence and failures.
   * @throws {@link LipSyncWebError} `not-supported` for transport `shared` where it cannot work.
   */
  constructor(
    private readonly context: BaseAudioContext,
    private readonly input: AudioNode,
    settings: WorkletBackendSettings,
    private readonly latest: WebLipSyncFrame,
    private readonly sink: FrameSink,
  ) {
    // An offline context renders faster than real time and would overrun the shared ring between main-thread reads.
    const wantShared =
      settings.transport === 'shared' ||
      (settings.transport === 'auto' &&
        !isOfflineContext(context) &&
        (globalThis as { crossOriginIsolated?: boolean }).crossOriginIsolated === true);
    const canShare =
      typeof SharedArrayBuffer === 'function' &&
      !settings.resolved.includeEnergies &&
      !settings.resolved.includeSpectrum;
    if (settings.transport === 'shared' && !canShare) {
      throw new LipSyncWebError(
        'transport "shared" needs a cross-origin isolated page (COOP/COEP headers) and no energies or spectrum',
        'not-supported',
      );
    }
    const shared = wantShared && canShare ? new SharedArrayBuffer(SHARED_BYTES) : null;
    const config: ProcessorConfig = { options: settings.options, silenceSeconds: settings.silenceSeconds, shared };
    const node = new AudioWorkletNode(context, PROCESSOR_NAME, {
      numberOfInputs: 1,
      numberOfOutputs: 0,
      channelCount: 1,
      channelCountMode: 'explicit',
      channelInterpretation: 'speakers',
      processorOptions: config,
    });
    if (shared) {
      this.sharedInts = new Int32Array(shared, 0, SHARED_HEADER_INTS);
      this.sharedFrames = new Float64Array(shared, SHARED_HEADER_INTS * 4, SHARED_CAPACITY * FRAME_HEADER);
    }
    node.port.onmessage = (event: MessageEvent<FromProcessor>) => this.receive(event.data);
    node.onprocessorerror = () => {
      sink.error(
        new LipSyncWebError(
          'the lip-sync processor crashed on the audio thread; frames stopped',
          'worklet-unavailable',
        ),
      );
    };
    this.stoppedAck = new Promise<void>((resolve) => {
      this.acknowledgeStop = resolve;
    });
    input.connect(node);
    this.node = node;
  }

  get transport(): FrameTransport {
    return this.sharedInts ? 'shared' : 'message';
  }

  get workletNode(): AudioWorkletNode | null {
    return this.stopped ? null : this.node;
  }

  get analyserNode(): null {
    return null;
  }

  needsAnimationFrames(listening: boolean): boolean {
    return this.sharedInts !== null && listening;
  }

  setOptions(changes: LipSyncOptions): void {
    this.post({ type: 'options', options: changes });
  }

  reset(): void {
    this.post({ type: 'reset' });
  }

  pause(): void {
    this.paused = true;
    this.post({ type: 'pause' });
  }

  resume(): void {
    this.paused = false;
    this.post({ type: 'resume' });
  }

  watchSilence(): void {
    this.post({ type: 'watch-silence' });
  }

  poll(): void {
    const ints = this.sharedInts;
    const frames = this.sharedFrames;
    if (!ints || !frames) return;
    const written = Atomics.load(ints, 0);
    if (this.paused) {
      this.sharedRead = written;
      return;
    }
    // Frames older than the ring's capacity were overwritten; skip them rather than read torn data.
    let next = Math.max(this.sharedRead, written - SHARED_CAPACITY + 1);
    for (; next < written && !this.paused; next++) {
      this.writeLatest(frames, (next % SHARED_CAPACITY) * FRAME_HEADER);
      this.sink.frame();
    }
    this.sharedRead = written;
  }

  refreshLatest(): void {
    const ints = this.sharedInts;
    const frames = this.sharedFrames;
    if (!ints || !frames || this.paused) return;
    const written = Atomics.load(ints, 0);
    if (written === 0) return;
    this.writeLatest(frames, ((written - 1) % SHARED_CAPACITY) * FRAME_HEADER);
  }

  discardPending(): void {
    if (this.sharedInts) this.sharedRead = Atomics.load(this.sharedInts, 0);
  }

  dispose(): Promise<void> {
    if (!this.disposing) {
      this.disposing = true;
      if (this.context.state === 'closed') this.finishStop();
      else this.post({ type: 'dispose' });
      this.node.onprocessorerror = null;
      this.input.disconnect(this.node);
      this.node.disconnect();
      this.sharedInts = null;
      this.sharedFrames = null;
    }
    return this.stoppedAck;
  }

  private post(message: ToProcessor): void {
    if (!this.stopped) this.node.port.postMessage(message);
  }

  private finishStop(): void {
    this.node.port.onmessage = null;
    this.node.port.close();
    this.stopped = true;
    this.acknowledgeStop();
  }

  private receive(message: FromProcessor): void {
    switch (message.type) {
      case 'frames':
        this.acceptFrames(message.data, message.stride, message.energies, message.spectrum);
        break;
      case 'input':
        this.sink.silence(message.silent);
        break;
      case 'error':
        this.sink.error(new LipSyncWebError(message.message.replace(/^lipsync-live: /, ''), 'not-supported'));
        break;
      case 'disposed':
        this.finishStop();
        break;
    }
  }

  private acceptFrames(data: Float64Array, stride: number, energies: number, spectrum: number): void {
    if (this.paused || this.disposing) return;
    const latest = this.latest;
    // The sink may pause this backend on a frame (the last source ended): the rest of the batch is then dropped.
    for (let at = 0; at + stride <= data.length && !this.paused; at += stride) {
      this.writeLatest(data, at);
      if (energies > 0) latest.energies = data.subarray(at + FRAME_HEADER, at + FRAME_HEADER + energies);
      else delete latest.energies;
      if (spectrum > 0) latest.spectrum = data.subarray(at + FRAME_HEADER + energies, at + stride);
      else delete latest.spectrum;
      this.sink.frame();
    }
  }

  private writeLatest(data: Float64Array, at: number): void {
    const latest = this.latest;
    latest.time = data[at] as number;
    latest.contextTime = data[at + 1] as number;
    latest.kiss = data[at + 2] as number;
    latest.lipsClosed = data[at + 3] as number;
    latest.mouthOpen = data[at + 4] as number;
    readVowels(data, at, latest);
  }
}
