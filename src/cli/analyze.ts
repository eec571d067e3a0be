import { basename } from 'node:path';
import { MAX_SAMPLE_RATE, MIN_SAMPLE_RATE, OfflineAnalysis, type LipSyncOptions } from '../core/index.js';
import { TrackBuilder, type LipTrack } from '../core/formats/index.js';
import { InputError, decodeFile, type AudioFormat, type ByteProgress } from './decode.js';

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
  let analysis: OfflineAnalysis | null = null;
  let builder: TrackBuilder | null = null;
  let onFrame: (frame: Parameters<TrackBuilder['add']>[0]) => void = () => undefined;
  let samplesSeen = 0;
  const result = await decodeFile(
    path,
    (samples, sampleRate, finite) => {
      if (analysis === null) {
        if (!(sampleRate >= MIN_SAMPLE_RATE && sampleRate <= MAX_SAMPLE_RATE)) {
          throw new InputError(`sample rate ${sampleRate} Hz is outside ${MIN_SAMPLE_RATE}…${MAX_SAMPLE_RATE} Hz`);
        }
        analysis = new OfflineAnalysis(sampleRate, { ...settings.engine, causal: settings.causal === true });
        const created = new TrackBuilder(settings.frameRate, 0.5 / sampleRate);
        onFrame = (frame) => created.add(frame);
        builder = created;
      }
      if (!finite) {
        for (let i = 0; i < samples.length; i++) {
          if (!Number.isFinite(samples[i] as number)) {
            const index = samplesSeen + i;
            throw new InputError(
              `sample ${index} (at ${(index / sampleRate).toFixed(3)} s) is ${String(samples[i])}; audio samples must be finite`,
            );
          }
        }
      }
      samplesSeen += samples.length;
      analysis.push(samples, onFrame);
    },
    onProgress,
  );
  if (result.samples === 0 || analysis === null || builder === null)
    throw new InputError('no audio samples in the file');
  const done = analysis as OfflineAnalysis;
  done.finish(onFrame);
  const resolved = done.engine.options;
  const track = (builder as TrackBuilder).finish({
    source: basename(path),
    duration: result.samples / result.sampleRate,
    sampleRate: result.sampleRate,
    frameRate: settings.frameRate,
    preset: resolved.preset,
    // What the model really uses: the paper's window and bands, or the default model's 16 ms window in samples.
    params: {
      sensitivity: resolved.sensitivity,
      smoothing: resolved.smoothing,
      vocalTract: resolved.vocalTract,
      ...(resolved.model === 'paper' ? { fftSize: resolved.fftSize } : { windowSamples: done.engine.windowSamples }),
      analysisFrameRate: resolved.frameRate ?? result.sampleRate / (resolved.hopSize as number),
      ...(resolved.model === 'paper' ? { bandEdges: resolved.bandEdges } : {}),
    },
    causal: done.causal,
    shift: done.delaySeconds,
    generator: settings.generator,
  });
  return { track, format: result.format };
}
