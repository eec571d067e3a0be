// The live node: options, state, sources, errors and events around a FrameBackend (backends/). Over 400 lines
// because about half of it is the documented public API and the option types; the analysis itself is in the backends.
import {
  mergeOptions,
  resolveOptions,
  assertSampleRate,
  type LipSyncOptions,
  type ResolvedOptions,
} from '../core/options.js';
import type { LipWeights } from '../core/rules.js';
import type { VowelWeights } from '../core/vowels.js';
import { readDefaultFeatures, type DefaultModelFeatures } from '../core/default-model.js';
import { LipSyncError } from '../core/errors.js';
import { DEFAULT_PRESET, PRESETS } from '../core/presets.js';
import { LipSyncWebError, type WebErrorCode } from './errors.js';
import { TypedEmitter, type Unsubscribe } from './events.js';
import { describeAutoplay, isOfflineContext } from './autoplay.js';
import { loadLipSyncWorklet } from './worklet-loader.js';
import type { FrameBackend, FrameSink, FrameTransport, LipSyncBackend } from './backends/frame-backend.js';
import { WorkletBackend } from './backends/worklet-backend.js';
import { AnalyserBackend } from './backends/analyser-backend.js';

export type { FrameTransport, LipSyncBackend } from './backends/frame-backend.js';

/**
 * The node's state, for the UI:
 * `running` (frames flow), `suspended` (the context is suspended, e.g. by the autoplay policy),
 * `ended` (every source ended, e.g. the track stopped), `closed` (the context was closed),
 * `disposed` ({@link LipSyncNode.dispose} was called).
 */
export type LipSyncState = 'running' | 'suspended' | 'ended' | 'closed' | 'disposed';

/** Default hop of the worklet backend in samples (5.3 ms at 48 kHz) when neither `hopSize` nor `frameRate` is given. */
export const DEFAULT_WORKLET_HOP = 256;

/** Default time, in seconds, of exactly-zero input after which `silent-input` is reported. */
export const DEFAULT_SILENCE_TIMEOUT = 2;

/** One frame as the live node delivers it. */
export interface WebLipSyncFrame extends LipWeights {
  /** End of the analysed audio in seconds since the node began analysing (the offline engine's `time`). */
  time: number;
  /** End of the analysed audio on the context clock (`AudioContext.currentTime`), in seconds. */
  contextTime: number;
  /** Band energies E[m], when `includeEnergies` is set (under `default`: its six features, see `features`). */
  energies?: Float64Array;
  /** The `default` model's features by name, when `includeEnergies` is set and that model runs. */
  features?: DefaultModelFeatures;
  /** Processed spectrum Ŷ[k], when `includeSpectrum` is set. */
  spectrum?: Float64Array;
  /**
   * The five vowel weights a i u e o, each in [0, 1], when the option `vowels` is on (by default under the `default`
   * model; the analyser backend, which runs the paper's rules on an AnalyserNode, has none).
   */
  vowels?: VowelWeights;
}

/** Events of a {@link LipSyncNode}. */
export interface LipSyncEvents {
  /** A new frame (a fresh object, safe to keep). */
  frame: WebLipSyncFrame;
  /** The node's state changed. */
  state: LipSyncState;
  /** Something the user should know: see {@link LipSyncWebError} codes. */
  error: LipSyncWebError;
  /**
   * The last error no longer holds (the input is no longer silent, the context runs again, a source was attached
   * after every source had ended); the value is that error. {@link LipSyncNode.lastError} is then null.
   */
  cleared: LipSyncWebError;
}

/** Options of {@link createLipSync}: the engine options plus the browser-side ones. */
export interface CreateLipSyncOptions extends LipSyncOptions {
  /**
   * Analysis backend; default `'worklet'` (falls back to `'analyser'` where AudioWorklet is unavailable, unless
   * `fallback` is false). The analyser backend runs the paper model only: without a preset it uses `paper`.
   */
  backend?: LipSyncBackend;
  /** Fall back to the analyser backend when the worklet cannot run; default true. */
  fallback?: boolean;
  /** URL of `lipsync.worklet.js`; default: the file next to this module (`new URL('./lipsync.worklet.js', import.meta.url)`). */
  workletUrl?: string | URL;
  /**
   * `'auto'` (default) uses a SharedArrayBuffer when the page is cross-origin isolated and the context is
   * realtime, else messages. `'shared'` forces the buffer: frames are then read on {@link LipSyncNode.update},
   * on each `weights` read and once per animation frame while `frame` listeners exist.
   */
  transport?: 'auto' | FrameTransport;
  /** Seconds of exactly-zero input before a `silent-input` error; default 2; 0 disables. */
  silenceTimeout?: number;
  /**
   * When the analyser backend reads its AnalyserNode: `'animation-frame'` (default where
   * requestAnimationFrame exists and the context is realtime) or `'manual'` (call {@link LipSyncNode.update}).
   */
  readMode?: 'animation-frame' | 'manual';
  /** Listeners attached before anything can happen, so that no early event is missed. */
  listeners?: { [K in keyof LipSyncEvents]?: (value: LipSyncEvents[K]) => void };
}

/** @internal A source connected into a node (see the `connect…` helpers); the node disposes it on dispose. */
export interface AttachedSource {
  /** Human-readable kind, used in messages. */
  readonly kind: string;
  /** Explains a silent input, or returns null when silence is expected (e.g. a paused element). */
  describeSilence(): string | null;
  /** Returns an error when the source has ended (checked on every update), else null. */
  checkEnded(): LipSyncWebError | null;
  /** Disconnects the source from the node and releases what it owns. */
  dispose(): void;
}

const WEB_KEYS = ['backend', 'fallback', 'workletUrl', 'transport', 'silenceTimeout', 'readMode', 'listeners'] as const;

function engineOptions(options: CreateLipSyncOptions): LipSyncOptions {
  const copy: Record<string, unknown> = { ...options };
  for (const key of WEB_KEYS) delete copy[key];
  return copy as LipSyncOptions;
}

function restFrame(): WebLipSyncFrame {
  return { time: 0, contextTime: 0, kiss: 0, lipsClosed: 0, mouthOpen: 0 };
}

/**
 * A live lip-sync analysis node. Connect any AudioNode into {@link LipSyncNode.input}
 * (or use a `connect…` helper), read {@link LipSyncNode.weights} in your render loop, or
 * subscribe to `frame` events. Created by {@link createLipSync}.
 *
 * The node keeps state, sources, errors and events; the analysis itself is a {@link FrameBackend}
 * (`backends/worklet-backend.ts` on the render thread, `backends/analyser-backend.ts` through an AnalyserNode).
 */
export class LipSyncNode {
  /** The context the node lives in (never created by the library). */
  readonly context: BaseAudioContext;
  /** Connect sources here. A unity GainNode, so the backend can change behind it. */
  readonly input: GainNode;
  private readonly emitter = new TypedEmitter<LipSyncEvents>();
  private readonly backendImpl: FrameBackend;
  private resolved: ResolvedOptions;
  private hopFromUser: boolean;
  private readonly latest: WebLipSyncFrame = restFrame();
  private readonly latestFeatures = readDefaultFeatures([0, 0, 0, 0, 0, 1]);
  private currentState: LipSyncState;
  private error: LipSyncWebError | null = null;
  private readonly sources = new Set<AttachedSource>();
  private readonly onContextState = () => this.refreshState();
  private silentReported = false;
  private animationHandle = 0;
  private readonly animate = () => this.onAnimationFrame();
  private disposedAck: Promise<void> | null = null;
  private endedSources = false;
  private readonly pendingErrors: { error: LipSyncWebError; warnIfUnheard: boolean }[] = [];
  private pendingTimer: ReturnType<typeof setTimeout> | null = null;
  private readonly sink: FrameSink = {
    frame: () => {
      if (this.currentState === 'disposed' || this.endedSources) return;
      const latest = this.latest;
      if (latest.energies && this.resolved.model === 'default') {
        latest.features = readDefaultFeatures(latest.energies, this.latestFeatures);
      } else delete latest.features;
      if (this.emitter.listenerCount('frame') > 0) this.emitter.emit('frame', this.copyLatest());
      this.checkSources(); // a track stopped by code fires no 'ended' event: its readyState is checked per frame
    },
    silence: (silent) => this.onSilence(silent),
    error: (error) => this.report(error),
  };

  /** @internal Use {@link createLipSync}. */
  constructor(context: BaseAudioContext, options: CreateLipSyncOptions, fallback: LipSyncWebError | null) {
    let fallbackReason = fallback;
    this.context = context;
    this.hopFromUser = options.hopSize !== undefined || options.frameRate !== undefined;
    const core = engineOptions(options);
    const backend: LipSyncBackend = fallbackReason ? 'analyser' : (options.backend ?? 'worklet');
    if (backend === 'worklet' && !this.hopFromUser) core.hopSize = DEFAULT_WORKLET_HOP;
    if (backend === 'analyser') {
      const preset = core.preset ?? DEFAULT_PRESET;
      if (PRESETS[preset].model !== 'paper') {
        // An AnalyserNode computes only the paper's spectrum (Blackman window, smoothing on magnitude).
        if (!fallbackReason && core.preset !== undefined) {
          throw new LipSyncWebError(
            `the analyser backend runs only the paper model; preset "${preset}" needs the worklet backend`,
            'not-supported',
          );
        }
        core.preset = 'paper';
        if (fallbackReason) {
          // Always said, also when the preset was the default one: the weaker model must never be a silent change.
          fallbackReason = new LipSyncWebError(
            `${fallbackReason.message.replace(/^lipsync-live: /, '')} with the paper preset instead of "${preset}"`,
            'worklet-unavailable',
            fallbackReason.cause,
          );
        }
      }
    }
    this.resolved = resolveOptions(core);
    const silenceSeconds = options.silenceTimeout ?? DEFAULT_SILENCE_TIMEOUT;
    const realtime = !isOfflineContext(context) && typeof requestAnimationFrame === 'function';
    for (const key of Object.keys(options.listeners ?? {}) as (keyof LipSyncEvents)[]) {
      const listener = options.listeners?.[key];
      if (listener) this.emitter.on(key, listener as (value: unknown) => void);
    }
    this.input = context.createGain();
    this.backendImpl =
      backend === 'worklet'
        ? new WorkletBackend(
            context,
            this.input,
            { options: core, resolved: this.resolved, silenceSeconds, transport: options.transport ?? 'auto' },
            this.latest,
            this.sink,
          )
        : new AnalyserBackend(
            context,
            this.input,
            this.resolved,
            silenceSeconds,
            options.readMode ?? (realtime ? 'animation-frame' : 'manual'),
            this.latest,
            this.sink,
          );
    context.addEventListener('statechange', this.onContextState);
    this.currentState = this.deriveState();
    // Errors known at creation are emitted on the next task: `await createLipSync()` resolves first, so listeners
    // attached right after it (the README's pattern) hear them. `lastError` holds them at once.
    if (this.currentState === 'suspended' && !isOfflineContext(context)) this.reportSoon(this.suspendedError(), false);
    if (fallbackReason) this.reportSoon(fallbackReason, true);
    this.scheduleAnimation();
  }

  /** The backend actually running (after any fallback). */
  get backend(): LipSyncBackend {
    return this.backendImpl.name;
  }

  /** How frames reach the main thread: `shared` (SharedArrayBuffer), `message`, or `null` for the analyser backend. */
  get transport(): FrameTransport | null {
    return this.backendImpl.workletNode ? this.backendImpl.transport : null;
  }

  /**
   * The latest weights, synchronously, for the render loop. The object is updated in place:
   * read its fields, do not keep it. All weights are 0 (rest) before the first frame and after a source ends.
   */
  get weights(): Readonly<WebLipSyncFrame> {
    if (!this.endedSources) this.backendImpl.refreshLatest();
    return this.latest;
  }

  /** The engine options in force, resolved against the preset. */
  get options(): ResolvedOptions {
    return this.resolved;
  }

  /** The state for the UI. */
  get state(): LipSyncState {
    return this.currentState;
  }

  /** The most recent error (also emitted as `error`), or null; cleared when the node runs again. */
  get lastError(): LipSyncWebError | null {
    return this.error;
  }

  /** The AudioWorkletNode of the worklet backend (for inspection), else null. */
  get workletNode(): AudioWorkletNode | null {
    return this.backendImpl.workletNode;
  }

  /** The AnalyserNode of the analyser backend, else null. */
  get analyserNode(): AnalyserNode | null {
    return this.backendImpl.analyserNode;
  }

  /**
   * Subscribes to an event.
   *
   * @param type - `frame`, `state`, `error` or `cleared`.
   * @param listener - Receives the event's value.
   * @returns A function that unsubscribes.
   */
  on<K extends keyof LipSyncEvents>(type: K, listener: (value: LipSyncEvents[K]) => void): Unsubscribe {
    if (this.currentState === 'disposed') return () => undefined;
    const unsubscribe = this.emitter.on(type, listener);
    this.scheduleAnimation();
    return unsubscribe;
  }

  /**
   * Changes δ, τ, γ, the preset or any other engine option while running, without
   * restarting the audio graph. Validated here: an invalid change throws and changes nothing.
   *
   * @param changes - Engine options to change (see `LipSyncOptions`).
   * @throws {@link LipSyncError} for an invalid option.
   */
  setOptions(changes: LipSyncOptions): void {
    this.assertLive();
    const next: LipSyncOptions = { ...changes };
    const worklet = this.backendImpl.name === 'worklet';
    if (next.preset !== undefined && !worklet && PRESETS[next.preset]?.model !== 'paper') {
      throw new LipSyncWebError(
        `the analyser backend runs only the paper model; preset "${String(next.preset)}" needs the worklet backend`,
        'not-supported',
      );
    }
    if (next.hopSize !== undefined || next.frameRate !== undefined) this.hopFromUser = true;
    else if (next.preset !== undefined && worklet && !this.hopFromUser) next.hopSize = DEFAULT_WORKLET_HOP;
    const resolved = mergeOptions(this.resolved, next);
    this.backendImpl.setOptions(next, resolved);
    this.resolved = resolved;
  }

  /**
   * Reads the analyser once (analyser backend in `manual` read mode) or drains the shared
   * frame ring (worklet backend over a SharedArrayBuffer), emitting the frames. Harmless otherwise.
   *
   * @returns The latest weights.
   */
  update(): Readonly<WebLipSyncFrame> {
    if (this.currentState === 'disposed') return this.latest;
    this.backendImpl.poll();
    this.checkSources();
    return this.latest;
  }

  /** Forgets the analysis state (smoothing, history); weights go to rest. */
  reset(): void {
    this.assertLive();
    this.backendImpl.reset();
    this.rest();
  }

  /**
   * Disconnects and frees everything: the sources attached through helpers (a microphone
   * stream it opened is stopped), the backend nodes, listeners and the animation loop.
   * Safe to call twice. The returned promise resolves once the worklet processor has
   * confirmed it stopped (at once for the analyser backend or a closed context).
   */
  dispose(): Promise<void> {
    if (this.disposedAck) return this.disposedAck;
    for (const source of [...this.sources]) source.dispose();
    this.sources.clear();
    this.context.removeEventListener('statechange', this.onContextState);
    if (this.animationHandle) cancelAnimationFrame(this.animationHandle);
    this.animationHandle = 0;
    if (this.pendingTimer !== null) clearTimeout(this.pendingTimer);
    this.pendingTimer = null;
    this.pendingErrors.length = 0;
    this.disposedAck = this.backendImpl.dispose();
    this.input.disconnect();
    this.setState('disposed');
    this.emitter.clear();
    return this.disposedAck;
  }

  /**
   * @internal Registers a source created by a helper; it is checked for ending and disposed with the node.
   * @returns A function that forgets the source (called by the source's own dispose).
   */
  attachSource(source: AttachedSource): () => void {
    this.assertLive();
    this.sources.add(source);
    this.watchSilenceAfresh();
    if (this.endedSources) {
      this.endedSources = false;
      this.backendImpl.resume();
      this.refreshState();
    }
    return () => {
      this.sources.delete(source);
    };
  }

  /** Silence is judged from now on: zeros from before a source was attached say nothing about it. */
  private watchSilenceAfresh(): void {
    this.backendImpl.watchSilence();
    if (this.silentReported) this.onSilence(false);
  }

  private assertLive(): void {
    if (this.currentState === 'disposed') throw new LipSyncError('this lip-sync node was disposed', 'disposed');
  }

  private copyLatest(): WebLipSyncFrame {
    const latest = this.latest;
    const frame: WebLipSyncFrame = {
      time: latest.time,
      contextTime: latest.contextTime,
      kiss: latest.kiss,
      lipsClosed: latest.lipsClosed,
      mouthOpen: latest.mouthOpen,
    };
    if (latest.energies) frame.energies = latest.energies.slice();
    if (latest.features) frame.features = { ...latest.features };
    if (latest.spectrum) frame.spectrum = latest.spectrum.slice();
    if (latest.vowels) frame.vowels = { ...latest.vowels };
    return frame;
  }

  /**
   * Exact-zero input is reported only while an attached source should be sounding (a microphone, a playing media
   * element): before any source is attached, or while a buffer or element is paused, silence is expected.
   */
  private onSilence(silent: boolean): void {
    this.silentReported = silent;
    if (!silent) {
      this.clearError('silent-input');
      return;
    }
    for (const source of this.sources) {
      const explanation = source.describeSilence();
      if (explanation !== null) {
        this.report(new LipSyncWebError(explanation, 'silent-input'));
        return;
      }
    }
  }

  /** Clears the last error if it has one of `codes`, and says so with a `cleared` event. */
  private clearError(...codes: WebErrorCode[]): void {
    // One that no longer holds before its emission is dropped unheard.
    const unheard: LipSyncWebError[] = [];
    for (let i = this.pendingErrors.length - 1; i >= 0; i--) {
      const { error } = this.pendingErrors[i] as { error: LipSyncWebError };
      if (codes.includes(error.code)) unheard.push(...this.pendingErrors.splice(i, 1).map((item) => item.error));
    }
    const error = this.error;
    if (!error || !codes.includes(error.code)) return;
    this.error = null;
    if (!unheard.includes(error)) this.emitter.emit('cleared', error);
  }

  private checkSources(): void {
    if (this.endedSources) return;
    for (const source of this.sources) {
      const ended = source.checkEnded();
      if (ended) this.sourceEnded(source, ended);
    }
  }

  /** @internal Called by a source helper when its input ends. */
  sourceEnded(source: AttachedSource, error: LipSyncWebError): void {
    if (!this.sources.has(source) || this.currentState === 'disposed') return;
    source.dispose();
    this.sources.delete(source);
    this.report(error);
    if (this.sources.size > 0) return;
    this.endedSources = true;
    this.backendImpl.pause();
    this.rest();
    this.refreshState();
  }

  private rest(): void {
    const latest = this.latest;
    latest.kiss = 0;
    latest.lipsClosed = 0;
    latest.mouthOpen = 0;
    if (latest.vowels) latest.vowels.a = latest.vowels.i = latest.vowels.u = latest.vowels.e = latest.vowels.o = 0;
    this.backendImpl.discardPending();
  }

  private scheduleAnimation(): void {
    if (this.animationHandle || this.currentState === 'disposed') return;
    if (typeof requestAnimationFrame !== 'function') return;
    if (this.backendImpl.needsAnimationFrames(this.emitter.listenerCount('frame') > 0))
      this.animationHandle = requestAnimationFrame(this.animate);
  }

  private onAnimationFrame(): void {
    this.animationHandle = 0;
    if (this.currentState === 'disposed') return;
    if (this.context.state === 'running') this.update();
    this.scheduleAnimation();
  }

  private deriveState(): LipSyncState {
    if (this.currentState === 'disposed') return 'disposed';
    const state = this.context.state as string;
    if (state === 'closed') return 'closed';
    if (this.endedSources) return 'ended';
    if (state === 'suspended' || state === 'interrupted') return 'suspended';
    return 'running';
  }

  private refreshState(): void {
    if (this.currentState === 'disposed') return;
    const next = this.deriveState();
    if (next === this.currentState) return;
    this.setState(next);
    if (next === 'running') this.clearError('context-suspended', 'track-ended');
    if (next === 'suspended' && !isOfflineContext(this.context)) this.report(this.suspendedError());
    // Firefox marks an OfflineAudioContext `closed` once it has rendered: a normal end, not an error.
    if (next === 'closed' && !isOfflineContext(this.context)) {
      this.report(
        new LipSyncWebError('the AudioContext was closed; create a new node in a new context', 'context-closed'),
      );
    }
  }

  private suspendedError(): LipSyncWebError {
    return new LipSyncWebError(describeAutoplay(this.context).message, 'context-suspended');
  }

  private setState(state: LipSyncState): void {
    if (state === this.currentState) return;
    this.currentState = state;
    this.emitter.emit('state', state);
  }

  private report(error: LipSyncWebError): void {
    this.error = error;
    this.emitter.emit('error', error);
  }

  /**
   * {@link report} on the next task, unless it was cleared by then. With `warnIfUnheard`, an error that no
   * listener hears is also written to the console (a fallback to the weaker model must not pass unnoticed).
   */
  private reportSoon(error: LipSyncWebError, warnIfUnheard: boolean): void {
    this.error = error;
    this.pendingErrors.push({ error, warnIfUnheard });
    this.pendingTimer ??= setTimeout(() => {
      this.pendingTimer = null;
      for (const pending of this.pendingErrors.splice(0)) {
        if (pending.warnIfUnheard && this.emitter.listenerCount('error') === 0) console.warn(pending.error.message);
        this.emitter.emit('error', pending.error);
      }
    }, 0);
  }
}

/**
 * Creates a live lip-sync node in the caller's context. The worklet backend loads its module
 * once per context; where AudioWorklet is unavailable (old browsers, insecure pages) it falls
 * back to the analyser backend and reports `worklet-unavailable` (see {@link LipSyncNode.lastError}).
 *
 * @example
 * ```ts
 * const context = new AudioContext();
 * const lipsync = await createLipSync(context);
 * await connectMicrophone(lipsync);
 * const draw = () => { mouth.morph = lipsync.weights.mouthOpen; requestAnimationFrame(draw); };
 * draw();
 * ```
 *
 * @param context - Any BaseAudioContext: AudioContext or OfflineAudioContext.
 * @param options - Engine and browser options; default `{}` (worklet, hop 256 samples, the default preset).
 * @throws {@link LipSyncError} for an invalid option; {@link LipSyncWebError} `worklet-unavailable` when the worklet cannot run and `fallback` is false.
 */
export async function createLipSync(
  context: BaseAudioContext,
  options: CreateLipSyncOptions = {},
): Promise<LipSyncNode> {
  if (
    context === null ||
    typeof context !== 'object' ||
    typeof (context as BaseAudioContext).createGain !== 'function'
  ) {
    throw new LipSyncError('createLipSync needs a BaseAudioContext (an AudioContext or OfflineAudioContext)');
  }
  if (context.state === 'closed') throw new LipSyncWebError('the AudioContext is closed', 'context-closed');
  const backend = options.backend ?? 'worklet';
  if (backend !== 'worklet' && backend !== 'analyser') {
    throw new LipSyncError(`backend must be "worklet" or "analyser" (got ${String(backend)})`);
  }
  if (options.silenceTimeout !== undefined && !(options.silenceTimeout >= 0 && options.silenceTimeout <= 3600)) {
    throw new LipSyncError(
      `silenceTimeout must be a number of seconds in [0, 3600] (got ${String(options.silenceTimeout)})`,
    );
  }
  assertSampleRate(context.sampleRate);
  resolveOptions(engineOptions(options));
  let fallbackReason: LipSyncWebError | null = null;
  if (backend === 'worklet') {
    try {
      await loadLipSyncWorklet(context, options.workletUrl);
    } catch (error) {
      assertNotClosedMeanwhile(context);
      if (options.fallback === false || !(error instanceof LipSyncWebError)) throw error;
      fallbackReason = new LipSyncWebError(
        `${error.message.replace(/^lipsync-live: /, '')}; using the analyser backend`,
        'worklet-unavailable',
        error,
      );
    }
  }
  assertNotClosedMeanwhile(context);
  return new LipSyncNode(context, options, fallbackReason);
}

/** A context closed while the module loaded (React StrictMode's first mount closes it in the effect's cleanup). */
function assertNotClosedMeanwhile(context: BaseAudioContext): void {
  if (context.state === 'closed' && !isOfflineContext(context)) {
    throw new LipSyncWebError(
      'the AudioContext was closed while the lip-sync node was being created',
      'context-closed',
    );
  }
}
