import type { LipSyncOptions, ResolvedOptions } from '../../core/options.js';
import type { LipSyncWebError } from '../errors.js';

/** Where the analysis runs: `worklet` on the render thread (default), `analyser` through an AnalyserNode (the paper's path). */
export type LipSyncBackend = 'worklet' | 'analyser';

/** How worklet frames reach the main thread. */
export type FrameTransport = 'message' | 'shared';

/** What a backend tells the node it serves. */
export interface FrameSink {
  /** A new frame has been written into the node's latest frame. */
  frame(): void;
  /** The input has just become exact zeros (`true`), or sounds again (`false`). */
  silence(silent: boolean): void;
  /** The backend failed (the processor crashed, the audio thread refused options). */
  error(error: LipSyncWebError): void;
}

/**
 * One way of turning the node's input into frames. The node keeps state, sources, errors and events; a backend owns
 * its audio nodes and writes each frame into the node's latest frame, then calls {@link FrameSink.frame}.
 */
export interface FrameBackend {
  /** Which backend this is. */
  readonly name: LipSyncBackend;
  /** How frames travel: `message`, `shared`, or `null` when they are computed on the main thread. */
  readonly transport: FrameTransport | null;
  /** The AudioWorkletNode, if this backend has one (for inspection). */
  readonly workletNode: AudioWorkletNode | null;
  /** The AnalyserNode, if this backend has one (for inspection). */
  readonly analyserNode: AnalyserNode | null;
  /** Whether frames arrive only when {@link FrameBackend.poll} is called once per animation frame. */
  needsAnimationFrames(listening: boolean): boolean;
  /** Applies validated option changes (`resolved` is what they resolve to). */
  setOptions(changes: LipSyncOptions, resolved: ResolvedOptions): void;
  /** Forgets the analysis state (smoothing, history). */
  reset(): void;
  /** Stops delivering frames (every source ended). */
  pause(): void;
  /** Delivers frames again, from a fresh analysis (a source was attached after {@link FrameBackend.pause}). */
  resume(): void;
  /** Judges silence afresh from now on (a source was attached). */
  watchSilence(): void;
  /** Reads what has arrived: the analyser once, the shared ring's new frames; nothing for messages. */
  poll(): void;
  /** Brings the latest frame up to date without emitting (the shared ring's newest frame). */
  refreshLatest(): void;
  /** Drops frames that have arrived but were not read yet (the weights were just set to rest). */
  discardPending(): void;
  /** Disconnects and frees everything; resolves once the audio thread has stopped (at once if it has none). */
  dispose(): Promise<void>;
}
