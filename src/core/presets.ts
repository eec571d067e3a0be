import { PRESETS_TABLE } from './tables/presets.js';

/** The analysis models the engine can run. */
export const MODEL_NAMES = ['paper', 'default'] as const;
/**
 * One of {@link MODEL_NAMES}: `paper` is Llorach et al. (2016) as its authors coded it; `default` is the
 * project's self-normalising model (see `DefaultModel`).
 */
export type ModelName = (typeof MODEL_NAMES)[number];

/** Every parameter of an analysis, as a preset fixes it. */
export interface PresetParameters {
  /** Which analysis model runs. */
  readonly model: ModelName;
  /** Sensitivity δ of eq. (3), dimensionless. */
  readonly sensitivity: number;
  /** Smoothing τ of eq. (1) in [0, 1), applied once per analysis frame. */
  readonly smoothing: number;
  /**
   * Vocal-tract length factor γ that scales the band edges (1 female, 0.8 male in the paper), or `'auto'`:
   * estimated from the voice (default model only, see `VocalTractEstimator`).
   */
  readonly vocalTract: number | 'auto';
  /** Analysis window length in samples (the AnalyserNode's fftSize). */
  readonly fftSize: number;
  /** Analysis frames per second of audio time, in Hz. */
  readonly frameRate: number;
  /** Band edges in Hz at γ = 1. */
  readonly bandEdges: readonly number[];
}

/**
 * The named presets (data: `src/core/tables/presets.json`, shared with the Python twin).
 *
 * - `default`: the project's model, which needs no tuning: noise-floor tracking, automatic level, a
 *   speech gate, 16 ms windows and attack/release smoothing in audio time, 100 frames/s, γ estimated from
 *   the voice. δ is a level trim (0.5 neutral), τ sets the release time as the paper's τ would at 60 frames/s,
 *   a number for γ overrides the estimate;
 *   fftSize and bandEdges do not apply to it.
 * - `paper`: Llorach et al. (2016) exactly as the authors' code runs in a browser page:
 *   δ 0.5, τ 0.6, γ 1, fftSize 1024, bands [0, 500, 700, 3000, 6000] Hz, one analyser read
 *   (and so one smoothing step) per animation frame at 60 frames/s.
 * - `paper-male`: the same with γ = 0.8, the factor the paper used for male voices.
 */
export const PRESETS = PRESETS_TABLE satisfies Record<string, PresetParameters>;

/** The name of a preset in {@link PRESETS}. */
export type PresetName = keyof typeof PRESETS;

/** Every preset name, in documentation order. */
export const PRESET_NAMES = Object.keys(PRESETS) as PresetName[];

/** The preset used when none is named. */
export const DEFAULT_PRESET: PresetName = 'default';
