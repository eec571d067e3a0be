/**
 * lipsync-live core: pure DSP with no DOM, no Node built-ins and no three.js. This entry is the engine, the
 * offline analysis, the options and presets, and the rig mappings; the building blocks (FFT, window, analyser, band
 * functions, model classes, vocal-tract estimator) are in `lipsync-live/dsp`.
 *
 * @packageDocumentation
 */
export { ERROR_PREFIX, LipSyncError, CORE_ERROR_CODES, type CoreErrorCode } from './errors.js';
export { MIN_FFT_SIZE, MAX_FFT_SIZE } from './analyser.js';
export { type LipWeights } from './rules.js';
export {
  PRESETS,
  PRESET_NAMES,
  DEFAULT_PRESET,
  MODEL_NAMES,
  type PresetName,
  type PresetParameters,
  type ModelName,
} from './presets.js';
export {
  resolveOptions,
  assertSampleRate,
  MIN_SAMPLE_RATE,
  MAX_SAMPLE_RATE,
  type LipSyncOptions,
  type ResolvedOptions,
} from './options.js';
export { DEFAULT_FEATURE_NAMES, type DefaultModelFeatures } from './default-model.js';
export { VOWEL_NAMES, type VowelName, type VowelWeights } from './vowels.js';
export { LipSyncEngine, copyFrame, type LipSyncFrame, type FrameListener } from './engine.js';
export { OfflineAnalysis, analyzeBuffer, type AnalyzeOptions } from './offline.js';
export { analysisDelaySeconds } from './delay.js';
export {
  PAPER_RIG,
  ARKIT_RIG,
  OCULUS_RIG,
  VRM_RIG,
  RIGS,
  RIG_NAMES,
  resolveRig,
  rigChannels,
  evaluateChannel,
  applyRig,
  RIG_MAPPING_KEYS,
  type RigWeights,
  type RigName,
  type RigMapping,
  type RigChannelMapping,
  type ChannelOf,
} from './rigs.js';
