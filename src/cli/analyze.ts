import { basename } from 'node:path';
import { MAX_SAMPLE_RATE, MIN_SAMPLE_RATE, OfflineAnalysis, type LipSyncOptions } from '../core/index.js';
import { TrackBuilder, type LipTrack, type OutputFrameListener } from '../core/formats/index.js';
import { InputError, decodeFile, type AudioFormat, type ByteProgress } from './decode.js';
import { WavFormatError, WavParser, type WavFormat } from './wav-parser.js';

/** What one analysis needs: engine options and the output frame rate. */
export interface AnalyzeSettings {
  /** Engine options (preset, sensitivity, smoothing, vocal tract); the engine keeps its preset's own analysis frame rate. */
  readonly engine: LipSyncOptions;
  /** Output frames per second, in Hz. */
  readonly frameRate: number;
  /**
   * `true`: the live engine's frames (what the AudioWorklet node shows, late by the analysis delay);
   * `false` or absent: the offline bake, aligned with the audio (see `OfflineAnalysis`).
   */
  readonly causal?: boolean;
  /** Name and version written into outputs, e.g. `lipsync-live 0.1.0`. */
  readonly generator: string;
}

/** A decoded, analysed input. */
export interface AnalyzedFile {
  /** The baked track at the output frame rate. */
  readonly track: LipTrack;
  /** The detected input format. */
  readonly format: AudioFormat;
}

/**
 * The analysis of one input as its samples arrive: the offline bake (or the causal frames) resampled to the output
 * frame rate, the engine created on the first block (when the sample rate is known). Shared by files and standard
 * input, so that both give the same frames for the same samples.
 */
class TrackAnalysis {
  private analysis: OfflineAnalysis | null = null;
  private builder: TrackBuilder | null = null;
  private readonly onAnalysisFrame = (frame: Parameters<TrackBuilder['add']>[0]): void => this.builder?.add(frame);
  private samplesSeen = 0;
  private sampleRate = 0;

  /**
   * @param settings - Analysis settings.
   * @param onOutputFrame - Receives each output frame as soon as it is decided (streamed output); default none.
   */
  constructor(
    private readonly settings: AnalyzeSettings,
    private readonly onOutputFrame?: OutputFrameListener,
  ) {}

  /** Mono samples pushed so far. */
  get samples(): number {
    return this.samplesSeen;
  }

  /**
   * Analyses the next block.
   *
   * @param samples - Mono samples, full scale ±1.
   * @param sampleRate - Their rate in Hz (the same for every block).
   * @param finite - True when the source cannot hold NaN or an infinity (integer PCM): the check is skipped.
   * @throws {@link InputError} for a sample rate out of range or a sample that is not finite.
   */
  push(samples: Float32Array, sampleRate: number, finite: boolean): void {
    if (this.analysis === null) {
      if (!(sampleRate >= MIN_SAMPLE_RATE && sampleRate <= MAX_SAMPLE_RATE)) {
        throw new InputError(`sample rate ${sampleRate} Hz is outside ${MIN_SAMPLE_RATE}…${MAX_SAMPLE_RATE} Hz`);
      }
      this.analysis = new OfflineAnalysis(sampleRate, {
        ...this.settings.engine,
        causal: this.settings.causal === true,
      });
      this.builder = new TrackBuilder(this.settings.frameRate, 0.5 / sampleRate, this.onOutputFrame);
      this.sampleRate = sampleRate;
    }
    if (!finite) {
      for (let i = 0; i < samples.length; i++) {
        if (!Number.isFinite(samples[i] as number)) {
          const index = this.samplesSeen + i;
          throw new InputError(
            `sample ${index} (at ${(index / sampleRate).toFixed(3)} s) is ${String(samples[i])}; audio samples must be finite`,
          );
        }
      }
    }
    this.samplesSeen += samples.length;
    this.analysis.push(samples, this.onAnalysisFrame);
  }

  /**
   * Ends the audio: emits the last frames and returns the track.
   *
   * @param source - The input's name for the metadata (a file name without folders).
   * @throws {@link InputError} when no sample arrived.
   */
  finish(source: string): LipTrack {
    const analysis = this.analysis;
    const builder = this.builder;
    if (this.samplesSeen === 0 || analysis === null || builder === null) {
      throw new InputError('no audio samples in the file');
    }
    analysis.finish(this.onAnalysisFrame);
    const resolved = analysis.engine.options;
    const sampleRate = this.sampleRate;
    return builder.finish({
      source,
      duration: this.samplesSeen / sampleRate,
      sampleRate,
      frameRate: this.settings.frameRate,
      preset: resolved.preset,
      // What the model really uses: the paper's window and bands, or the default model's 16 ms window in samples.
      params: {
        sensitivity: resolved.sensitivity,
        smoothing: resolved.smoothing,
        vocalTract: resolved.vocalTract,
        ...(resolved.model === 'paper'
          ? { fftSize: resolved.fftSize }
          : { windowSamples: analysis.engine.windowSamples }),
        analysisFrameRate: resolved.frameRate ?? sampleRate / (resolved.hopSize as number),
        ...(resolved.model === 'paper' ? { bandEdges: resolved.bandEdges } : {}),
      },
      causal: analysis.causal,
      shift: analysis.delaySeconds,
      generator: this.settings.generator,
    });
  }
}

/**
 * Decodes a file and runs the engine over it as a stream (bounded memory), aligned with the audio unless
 * `settings.causal` (see `OfflineAnalysis`), then resamples the analysis frames to the output frame rate
 * (see {@link TrackBuilder}).
 *
 * @throws {@link InputError} for anything wrong with the file.
 */
export async function analyzeFile(
  path: string,
  settings: AnalyzeSettings,
  onProgress?: ByteProgress,
): Promise<AnalyzedFile> {
  const analysis = new TrackAnalysis(settings);
  const result = await decodeFile(
    path,
    (samples, sampleRate, finite) => analysis.push(samples, sampleRate, finite),
    onProgress,
  );
  return { track: analysis.finish(basename(path)), format: result.format };
}

/** The layout of headerless PCM on standard input (`--raw`). */
export interface RawPcmLayout {
  /** `s16le`: signed 16-bit little-endian integers; `f32le`: IEEE 754 32-bit little-endian floats. */
  readonly encoding: RawEncoding;
  /** Sample rate in Hz, 3000 … 768000. */
  readonly sampleRate: number;
  /** Interleaved channels, ≥ 1 (averaged to mono). */
  readonly channels: number;
}

/** The `--raw` sample encodings. */
export type RawEncoding = 's16le' | 'f32le';

/** Every `--raw` encoding name. */
export const RAW_ENCODINGS: readonly RawEncoding[] = ['s16le', 'f32le'];

/** The `source` written into the metadata of a track read from standard input. */
export const STDIN_SOURCE = 'stdin';

/**
 * Analyses audio that arrives as a byte stream (standard input): a WAV (its data size may be a pipe's placeholder,
 * see {@link WavParser.UNKNOWN_DATA_SIZES}) or, with `raw`, headerless PCM. Frames are computed as the bytes arrive;
 * `onOutputFrame` receives each output frame as soon as it is decided, which is as soon as the audio it needs has
 * arrived (the shift of the aligned bake and a hop or two more, see docs/cli.md). The frames are those of the same
 * audio analysed as a file.
 *
 * @param chunks - The stream's bytes in arrival order (e.g. `process.stdin`).
 * @param settings - Analysis settings.
 * @param raw - The PCM layout for headerless input; `null` for a WAV stream.
 * @param onOutputFrame - Receives each output frame as it is decided; default none.
 * @returns The track once the stream has ended.
 * @throws {@link InputError} for anything wrong with the stream (truncated, not a WAV, no samples, …).
 */
export async function analyzeStream(
  chunks: AsyncIterable<Uint8Array>,
  settings: AnalyzeSettings,
  raw: RawPcmLayout | null,
  onOutputFrame?: OutputFrameListener,
): Promise<LipTrack> {
  const analysis = new TrackAnalysis(settings, onOutputFrame);
  let parser: WavParser;
  let bytes = 0;
  try {
    parser =
      raw === null
        ? new WavParser({ unknownLength: true })
        : WavParser.raw(
            raw.encoding === 's16le' ? 'pcm' : 'float',
            raw.encoding === 's16le' ? 16 : 32,
            raw.channels,
            raw.sampleRate,
          );
    const sink = (samples: Float32Array): void => {
      const format = parser.format as WavFormat;
      analysis.push(samples, format.sampleRate, format.encoding === 'pcm');
    };
    for await (const chunk of chunks) {
      bytes += chunk.length;
      parser.push(chunk, sink);
      if (parser.finished) break;
    }
    if (bytes === 0) throw new InputError('empty stream (0 bytes)');
    parser.end();
  } catch (error) {
    if (!(error instanceof WavFormatError)) throw error;
    const hint = error.message.startsWith('not a WAV file')
      ? '; standard input takes a WAV stream, or raw PCM with --raw s16le|f32le --sample-rate HZ'
      : '';
    throw new InputError(error.message + hint);
  }
  if (analysis.samples === 0) throw new InputError('no audio samples in the stream');
  return analysis.finish(STDIN_SOURCE);
}
