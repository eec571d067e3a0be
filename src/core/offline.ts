import { LipSyncError } from './errors.js';
import { LipSyncEngine, copyFrame, copyFrameInto, type FrameListener, type LipSyncFrame } from './engine.js';
import { mixVowels, silentVowels } from './vowels.js';
import type { LipSyncOptions } from './options.js';

/** Options of an offline analysis: the engine's options, plus whether to keep the live (causal) timing. */
export interface AnalyzeOptions extends LipSyncOptions {
  /**
   * `true`: exactly the frames the live engine (the AudioWorklet) emits, late by the analysis delay.
   * `false` (default): the same frame grid with the weights shifted earlier by the model's group delay
   * ({@link analysisDelaySeconds}), so that a frame at time t shows the mouth for the audio at t.
   */
  causal?: boolean;
}

/**
 * The engine run over a file whose whole audio is known: the frames come on the engine's own grid (frame i
 * at the end of its hop, i·hop), but, unless `causal` is set, each frame carries the weights the engine
 * reached {@link OfflineAnalysis.delaySeconds} later (linear interpolation between the two engine frames
 * around t + delay; band energies and spectrum are those of the earlier of the two). The frames are
 * therefore aligned with the audio instead of late by the window and the smoothing. Streaming: memory
 * holds only the frames within the delay. {@link OfflineAnalysis.finish} pads the audio with silence so
 * that the last frames get their future too: the output has exactly the frames the causal run has.
 *
 * @example
 * ```ts
 * const analysis = new OfflineAnalysis(48000, { preset: 'default' });
 * for (const block of blocks) analysis.push(block, (frame) => keep(copyFrame(frame)));
 * analysis.finish((frame) => keep(copyFrame(frame)));
 * ```
 */
export class OfflineAnalysis {
  /** The causal engine underneath. */
  readonly engine: LipSyncEngine;
  /** Whether frames are the live ones (no shift). */
  readonly causal: boolean;
  /** The shift applied, in seconds: {@link LipSyncEngine.delaySeconds} rounded to 1 µs (0 when causal). */
  readonly delaySeconds: number;
  private readonly history: LipSyncFrame[] = [];
  // Copies that have left the history, reused (with their arrays) for the next frames kept.
  private readonly spare: LipSyncFrame[] = [];
  private readonly pending: number[] = [];
  private readonly out: LipSyncFrame = { time: 0, kiss: 0, lipsClosed: 0, mouthOpen: 0 };
  private padding = false;
  private finished = false;

  /**
   * @param sampleRate - Sample rate in Hz, 3000 … 768000.
   * @param options - Engine options and `causal`; default `{}` (default preset, aligned).
   * @throws {@link LipSyncError} for an invalid sample rate or option.
   */
  constructor(sampleRate: number, options: AnalyzeOptions = {}) {
    if (options === null || typeof options !== 'object') {
      throw new LipSyncError(`options must be an object (got ${String(options)})`);
    }
    const { causal, ...engineOptions } = options;
    if (causal !== undefined && typeof causal !== 'boolean') {
      throw new LipSyncError(`causal must be true or false (got ${String(causal)})`);
    }
    this.engine = new LipSyncEngine(sampleRate, engineOptions);
    this.causal = causal === true;
    // Rounded to a microsecond: far below a frame, and the same number in every language (and in the metadata).
    this.delaySeconds = this.causal ? 0 : Math.round(this.engine.delaySeconds * 1e6) / 1e6;
  }

  /**
   * Feeds samples; emits every output frame whose weights are known by now, in order.
   *
   * @param samples - Mono samples, full scale ±1.
   * @param onFrame - Called per frame with a reused frame object.
   * @returns The number of frames emitted.
   */
  push(samples: ArrayLike<number>, onFrame: FrameListener): number {
    if (this.finished) throw new LipSyncError('push after finish');
    if (this.causal) return this.engine.push(samples, onFrame);
    this.engine.push(samples, (frame) => this.keep(frame));
    return this.drain(false, onFrame);
  }

  /**
   * Ends the audio: runs the engine on enough silence after it for the last frames' shift and emits the
   * remaining frames (none when causal). The analysis cannot be pushed to afterwards.
   *
   * @param onFrame - Called per frame with a reused frame object.
   * @returns The number of frames emitted.
   */
  finish(onFrame: FrameListener): number {
    if (this.finished) return 0;
    this.finished = true;
    if (this.causal) return 0;
    const sampleRate = this.engine.sampleRate;
    // Enough silence for a frame at or beyond (last frame + delay): the delay and a whole hop more.
    const pad = Math.ceil(this.delaySeconds * sampleRate) + Math.ceil(this.engine.hopSeconds * sampleRate) + 1;
    this.padding = true;
    this.engine.push(new Float32Array(pad), (frame) => this.keep(frame));
    return this.drain(true, onFrame);
  }

  private keep(frame: Readonly<LipSyncFrame>): void {
    const spare = this.spare.pop();
    this.history.push(spare === undefined ? copyFrame(frame) : copyFrameInto(frame, spare));
    if (!this.padding) this.pending.push(frame.time);
  }

  private drain(final: boolean, onFrame: FrameListener): number {
    const history = this.history;
    const pending = this.pending;
    const out = this.out;
    let emitted = 0;
    while (pending.length > 0 && history.length > 0) {
      const time = pending[0] as number;
      const target = time + this.delaySeconds;
      const last = history[history.length - 1] as LipSyncFrame;
      if (!final && !(last.time > target)) break;
      // history[0] is the latest frame at or before the previous target; this target is not earlier.
      while (history.length > 1 && (history[1] as LipSyncFrame).time <= target) {
        this.spare.push(history.shift() as LipSyncFrame);
      }
      const before = history[0] as LipSyncFrame;
      const after = history[1];
      out.time = time;
      // Linear interpolation between the two frames around the target; the last frame holds.
      const next = after === undefined || target < before.time ? before : after;
      const f = next === before ? 0 : (target - before.time) / (next.time - before.time);
      out.kiss = before.kiss + (next.kiss - before.kiss) * f;
      out.lipsClosed = before.lipsClosed + (next.lipsClosed - before.lipsClosed) * f;
      out.mouthOpen = before.mouthOpen + (next.mouthOpen - before.mouthOpen) * f;
      if (before.vowels) {
        const from = before.vowels;
        const to = next.vowels ?? from;
        out.vowels = mixVowels(from, to, f, out.vowels ?? silentVowels());
      } else if (out.vowels) delete out.vowels;
      if (before.energies) out.energies = before.energies;
      else if (out.energies) delete out.energies;
      if (before.features) out.features = before.features;
      else if (out.features) delete out.features;
      if (before.spectrum) out.spectrum = before.spectrum;
      else if (out.spectrum) delete out.spectrum;
      pending.shift();
      onFrame(out);
      emitted++;
    }
    return emitted;
  }
}

/**
 * Runs the engine over a whole buffer and returns every frame (copied). By default the frames are aligned
 * with the audio (see {@link OfflineAnalysis}); `{ causal: true }` returns exactly the live engine's frames.
 *
 * @param samples - Mono samples, linear, full scale ±1.
 * @param sampleRate - Sample rate in Hz, 3000 … 768000.
 * @param options - Engine options and `causal`; default `{}`.
 * @returns One frame per hop (frame i at the end of hop i); a trailing part shorter than a hop yields no frame.
 * @throws {@link LipSyncError} for invalid arguments.
 */
export function analyzeBuffer(
  samples: ArrayLike<number>,
  sampleRate: number,
  options: AnalyzeOptions = {},
): LipSyncFrame[] {
  if (samples === null || typeof samples !== 'object' || typeof samples.length !== 'number') {
    throw new LipSyncError('samples must be a Float32Array (or an array of numbers)');
  }
  const analysis = new OfflineAnalysis(sampleRate, options);
  const frames: LipSyncFrame[] = [];
  const keep = (frame: Readonly<LipSyncFrame>) => frames.push(copyFrame(frame));
  analysis.push(samples, keep);
  analysis.finish(keep);
  return frames;
}
