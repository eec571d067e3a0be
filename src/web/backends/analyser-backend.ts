import { applySensitivity, bandEnergies } from '../../core/bands.js';
import type { ResolvedOptions } from '../../core/options.js';
import { paperBandBins } from '../../core/paper-model.js';
import { paperRules } from '../../core/rules.js';
import { LipSyncWebError } from '../errors.js';
import type { WebLipSyncFrame } from '../lipsync-node.js';
import { ZeroRunDetector } from '../silence.js';
import type { FrameBackend, FrameSink } from './frame-backend.js';

/**
 * The paper's own path: the browser's AnalyserNode computes the spectrum (Blackman window, smoothing on magnitude,
 * dB) and the main thread applies eqs. 3–9 on each read, once per animation frame or on `update()`. It can run
 * only the paper model.
 */
export class AnalyserBackend implements FrameBackend {
  readonly name = 'analyser';
  readonly transport = null;
  readonly workletNode = null;
  private analyser: AnalyserNode | null = null;
  private spectrumData = new Float32Array(0);
  private timeData = new Float32Array(0);
  private processed = new Float64Array(0);
  private bins = new Int32Array(0);
  private energies = new Float64Array(0);
  private origin = -1;
  private lastRead = -1;
  private paused = false;
  private readonly silence: ZeroRunDetector;

  /**
   * @param context - The node's context.
   * @param input - The node's input; connected to the AnalyserNode here.
   * @param options - Resolved options of the paper model.
   * @param silenceSeconds - Exact-zero input longer than this, in seconds, is reported; 0 disables.
   * @param readMode - `animation-frame`: the node polls once per animation frame; `manual`: on `update()` only.
   * @param latest - The node's latest frame, written in place on every read.
   * @param sink - Told of frames and silence.
   */
  constructor(
    private readonly context: BaseAudioContext,
    private readonly input: AudioNode,
    private options: ResolvedOptions,
    silenceSeconds: number,
    private readonly readMode: 'animation-frame' | 'manual',
    private readonly latest: WebLipSyncFrame,
    private readonly sink: FrameSink,
  ) {
    this.silence = new ZeroRunDetector(Math.round(silenceSeconds * context.sampleRate));
    this.start();
  }

  get analyserNode(): AnalyserNode | null {
    return this.analyser;
  }

  needsAnimationFrames(): boolean {
    return this.analyser !== null && this.readMode === 'animation-frame';
  }

  setOptions(_changes: unknown, resolved: ResolvedOptions): void {
    this.options = resolved;
    this.configure();
  }

  reset(): void {
    this.start();
  }

  pause(): void {
    this.paused = true;
  }

  resume(): void {
    this.paused = false;
    this.origin = -1;
  }

  watchSilence(): void {
    this.silence.restart();
  }

  poll(): void {
    const analyser = this.analyser;
    if (!analyser || this.paused) return;
    const now = this.context.currentTime;
    // The spec computes at most once per render quantum; a second read at the same time would smooth twice in our model.
    if (now === this.lastRead) return;
    const elapsed = this.lastRead < 0 ? 0 : Math.round((now - this.lastRead) * this.context.sampleRate);
    this.lastRead = now;
    if (this.origin < 0) this.origin = now;
    const options = this.options;
    analyser.getFloatFrequencyData(this.spectrumData);
    applySensitivity(this.spectrumData, options.sensitivity, this.processed);
    bandEnergies(this.processed, this.bins, this.energies);
    const latest = this.latest;
    paperRules(this.energies, latest);
    latest.time = now - this.origin;
    latest.contextTime = now;
    if (options.includeEnergies) latest.energies = this.energies;
    else delete latest.energies;
    if (options.includeSpectrum) latest.spectrum = this.processed;
    else delete latest.spectrum;
    analyser.getFloatTimeDomainData(this.timeData);
    // Reads are an animation frame apart, not contiguous blocks: the time since the last read is what elapsed.
    const silent = this.silence.push(this.timeData, elapsed);
    if (silent !== null) this.sink.silence(silent);
    this.sink.frame();
  }

  refreshLatest(): void {}

  discardPending(): void {}

  dispose(): Promise<void> {
    this.stop();
    return Promise.resolve();
  }

  private start(): void {
    this.stop();
    const analyser = this.context.createAnalyser();
    analyser.channelCount = 1;
    analyser.channelCountMode = 'explicit';
    this.analyser = analyser;
    this.origin = -1;
    this.lastRead = -1;
    this.configure();
    this.input.connect(analyser);
  }

  private configure(): void {
    const analyser = this.analyser;
    if (!analyser) return;
    const options = this.options;
    if (options.model !== 'paper') {
      throw new LipSyncWebError(
        `the analyser backend runs only the paper model (preset "${options.preset}")`,
        'not-supported',
      );
    }
    analyser.fftSize = options.fftSize;
    analyser.smoothingTimeConstant = options.smoothing;
    const bins = options.fftSize >> 1;
    if (this.spectrumData.length !== bins) {
      this.spectrumData = new Float32Array(bins);
      this.processed = new Float64Array(bins);
      this.timeData = new Float32Array(options.fftSize);
    }
    if (this.energies.length !== options.bandEdges.length - 1) {
      this.energies = new Float64Array(options.bandEdges.length - 1);
      this.bins = new Int32Array(options.bandEdges.length);
    }
    paperBandBins(options, this.context.sampleRate, this.bins);
  }

  private stop(): void {
    const analyser = this.analyser;
    if (!analyser) return;
    this.input.disconnect(analyser);
    analyser.disconnect();
    this.analyser = null;
  }
}
