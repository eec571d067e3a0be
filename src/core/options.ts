import { LipSyncError } from './errors.js';
import { assertFftSize } from './analyser.js';
import { DEFAULT_PRESET, PRESETS, PRESET_NAMES, type ModelName, type PresetName } from './presets.js';

/**
 * Options of the engine. Every field is optional: a missing one takes the preset's value.
 * Options are plain data, copied on use; the engine keeps no global state.
 */
export interface LipSyncOptions {
  /** Named parameter set; default `'paper'`. See {@link PRESETS}. */
  preset?: PresetName;
  /** Sensitivity δ (dimensionless, added to the scaled dB spectrum); default: the preset's (paper 0.5). */
  sensitivity?: number;
  /** Smoothing τ in [0, 1), applied once per analysis frame; default: the preset's (paper 0.6). */
  smoothing?: number;
  /**
   * Vocal-tract length factor γ in [0.5, 2] that scales the band edges, or `'auto'` (default model only) to
   * estimate it from the voice's formant spacing as it speaks; default: the preset's (default `'auto'`, paper 1).
   */
  vocalTract?: number | 'auto';
  /** Analysis window in samples, a power of two in 32 … 32768; default: the preset's (paper 1024). */
  fftSize?: number;
  /** Analysis frames per second of audio time, in Hz (> 0); default: the preset's (paper 60). Ignored when `hopSize` is set. */
  frameRate?: number;
  /** Hop between analysis frames in samples (integer ≥ 1); default: none (use `frameRate`). */
  hopSize?: number;
  /** Band edges in Hz at γ = 1, at least two, increasing; default: the preset's (paper [0, 500, 700, 3000, 6000]). */
  bandEdges?: readonly number[];
  /** Attach the band energies E[m] to every frame; default false. */
  includeEnergies?: boolean;
  /** Attach the processed spectrum Ŷ[k] (eq. 3) to every frame, for plots; default false. */
  includeSpectrum?: boolean;
  /**
   * Estimate the five vowel weights a i u e o (`frame.vowels`, see `VowelWeights`) and drive the vowel channels of
   * the rigs with them; default: true under the default model, false under the paper model (an opt-in there: the
   * paper's three weights stay bit-exact either way).
   */
  vowels?: boolean;
}

/** Options with every field resolved against the preset and validated. */
export interface ResolvedOptions {
  /** The preset the options started from. */
  readonly preset: PresetName;
  /** The analysis model of the preset. */
  readonly model: ModelName;
  /** Sensitivity δ. */
  readonly sensitivity: number;
  /** Smoothing τ per frame. */
  readonly smoothing: number;
  /** Vocal-tract factor γ, or `'auto'` (default model only). */
  readonly vocalTract: number | 'auto';
  /**
   * Window length in samples of the paper model. The default model sizes its window in milliseconds and refuses an
   * `fftSize`: here it keeps the preset's unused value; what it analyses is `LipSyncEngine.windowSamples`.
   */
  readonly fftSize: number;
  /** Frames per second of audio time, or `null` when a hop in samples is set. */
  readonly frameRate: number | null;
  /** Hop in samples, or `null` when frames follow `frameRate`. */
  readonly hopSize: number | null;
  /** Band edges in Hz at γ = 1 of the paper model (the default model places its own bands and refuses them). */
  readonly bandEdges: readonly number[];
  /** Whether frames carry band energies. */
  readonly includeEnergies: boolean;
  /** Whether frames carry the processed spectrum. */
  readonly includeSpectrum: boolean;
  /** Whether frames carry the five vowel weights. */
  readonly vowels: boolean;
}

const KNOWN_KEYS = new Set<string>([
  'preset',
  'sensitivity',
  'smoothing',
  'vocalTract',
  'fftSize',
  'frameRate',
  'hopSize',
  'bandEdges',
  'includeEnergies',
  'includeSpectrum',
  'vowels',
]);

function finiteInRange(name: string, value: number, min: number, max: number, unit = ''): number {
  if (typeof value !== 'number' || !Number.isFinite(value) || value < min || value > max) {
    throw new LipSyncError(`${name} must be a number in [${min}, ${max}]${unit} (got ${String(value)})`);
  }
  return value;
}

function resolveVocalTract(value: number | 'auto', model: ModelName, preset: PresetName): number | 'auto' {
  if (value !== 'auto') return finiteInRange('vocalTract', value, 0.5, 2);
  if (model !== 'default') {
    throw new LipSyncError(`vocalTract 'auto' needs the default model (preset "${preset}" takes a number in [0.5, 2])`);
  }
  return value;
}

/**
 * Resolves options against their preset and validates them.
 *
 * @param options - Partial options; default `{}`.
 * @returns Complete, validated options.
 * @throws {@link LipSyncError} naming the first invalid field, its valid range and the value received.
 */
export function resolveOptions(options: LipSyncOptions = {}): ResolvedOptions {
  if (options === null || typeof options !== 'object') {
    throw new LipSyncError(`options must be an object (got ${String(options)})`);
  }
  for (const key of Object.keys(options)) {
    if (!KNOWN_KEYS.has(key)) {
      throw new LipSyncError(`unknown option "${key}" (known: ${[...KNOWN_KEYS].join(', ')})`);
    }
  }
  const presetName = options.preset ?? DEFAULT_PRESET;
  if (!Object.prototype.hasOwnProperty.call(PRESETS, presetName)) {
    throw new LipSyncError(`unknown preset "${String(presetName)}" (known: ${PRESET_NAMES.join(', ')})`);
  }
  const preset = PRESETS[presetName];
  const fftSize = options.fftSize ?? preset.fftSize;
  assertFftSize(fftSize);
  if (options.hopSize !== undefined && options.frameRate !== undefined) {
    throw new LipSyncError('set either hopSize (samples) or frameRate (Hz), not both');
  }
  let hopSize: number | null = null;
  let frameRate: number | null = null;
  if (options.hopSize !== undefined) {
    if (!Number.isInteger(options.hopSize) || options.hopSize < 1) {
      throw new LipSyncError(`hopSize must be a whole number of samples ≥ 1 (got ${String(options.hopSize)})`);
    }
    hopSize = options.hopSize;
  } else {
    frameRate = finiteInRange('frameRate', options.frameRate ?? preset.frameRate, 0.001, 100000, ' Hz');
  }
  const bandEdges = options.bandEdges ?? preset.bandEdges;
  if (!Array.isArray(bandEdges) || bandEdges.length < 2) {
    throw new LipSyncError('bandEdges must be an array of at least two frequencies in Hz');
  }
  for (let i = 0; i < bandEdges.length; i++) {
    const edge = bandEdges[i] as number;
    if (!Number.isFinite(edge) || edge < 0 || (i > 0 && edge <= (bandEdges[i - 1] as number))) {
      throw new LipSyncError(`bandEdges must be increasing frequencies ≥ 0 Hz (got [${bandEdges.join(', ')}])`);
    }
  }
  // The default model sizes its window in milliseconds (16 ms at any rate) and places its bands itself: a window
  // length or band edges given for it would be silently ignored, so they are refused.
  if (preset.model === 'default') {
    for (const key of ['fftSize', 'bandEdges'] as const) {
      if (options[key] !== undefined) {
        throw new LipSyncError(
          `${key} does not apply to the default model (preset "${presetName}" uses a 16 ms window and its own bands); use preset "paper" to set it`,
        );
      }
    }
  }
  return {
    preset: presetName,
    model: preset.model,
    sensitivity: finiteInRange('sensitivity', options.sensitivity ?? preset.sensitivity, -10, 10),
    smoothing: finiteInRange('smoothing', options.smoothing ?? preset.smoothing, 0, 0.999),
    vocalTract: resolveVocalTract(options.vocalTract ?? preset.vocalTract, preset.model, presetName),
    fftSize,
    frameRate,
    hopSize,
    bandEdges: [...bandEdges],
    includeEnergies: options.includeEnergies === true,
    includeSpectrum: options.includeSpectrum === true,
    vowels: resolveVowels(options.vowels, preset.model),
  };
}

function resolveVowels(value: unknown, model: ModelName): boolean {
  if (value === undefined) return model === 'default';
  if (typeof value !== 'boolean') throw new LipSyncError(`vowels must be true or false (got ${String(value)})`);
  return value;
}

/** Lowest sample rate the engine accepts, in Hz (the Web Audio API's minimum). */
export const MIN_SAMPLE_RATE = 3000;
/** Highest sample rate the engine accepts, in Hz (the Web Audio API's maximum). */
export const MAX_SAMPLE_RATE = 768000;

/**
 * Throws a {@link LipSyncError} unless the sample rate is a finite number in
 * [{@link MIN_SAMPLE_RATE}, {@link MAX_SAMPLE_RATE}] Hz.
 *
 * @param sampleRate - The candidate rate in Hz.
 */
export function assertSampleRate(sampleRate: number): void {
  finiteInRange('sampleRate', sampleRate, MIN_SAMPLE_RATE, MAX_SAMPLE_RATE, ' Hz');
}

/**
 * The options that follow from changing `changes` on top of `current`, as {@link LipSyncEngine.setOptions} applies
 * them: options not named keep their current values, unless `preset` names another preset, in which case unnamed
 * ones take the new preset's values; a new `hopSize` replaces `frameRate` and vice versa.
 *
 * @param current - The options in force.
 * @param changes - The options to change.
 * @returns Complete, validated options.
 * @throws {@link LipSyncError} naming the first invalid field (nothing is changed).
 */
export function mergeOptions(current: ResolvedOptions, changes: LipSyncOptions): ResolvedOptions {
  const base: LipSyncOptions =
    changes.preset !== undefined && changes.preset !== current.preset
      ? {}
      : {
          preset: current.preset,
          sensitivity: current.sensitivity,
          smoothing: current.smoothing,
          vocalTract: current.vocalTract,
          ...(current.model === 'paper' ? { fftSize: current.fftSize, bandEdges: current.bandEdges } : {}),
          includeEnergies: current.includeEnergies,
          includeSpectrum: current.includeSpectrum,
          vowels: current.vowels,
          ...(current.hopSize !== null ? { hopSize: current.hopSize } : { frameRate: current.frameRate as number }),
        };
  const merged: LipSyncOptions = { ...base, ...changes };
  if (changes.hopSize !== undefined) delete merged.frameRate;
  if (changes.frameRate !== undefined) delete merged.hopSize;
  return resolveOptions(merged);
}
