/**
 * lipsync-live core: pure DSP with no DOM, no Node built-ins and no three.js.
 *
 * @packageDocumentation
 */
export { ERROR_PREFIX, LipSyncError } from './errors.js';
export { blackmanWindow, windowRing } from './window.js';
export { RealFft } from './fft.js';
export { SpectrumAnalyser, assertFftSize, MIN_FFT_SIZE, MAX_FFT_SIZE } from './analyser.js';
export { PAPER_BAND_EDGES_HZ, bandBins, applySensitivity, bandEnergies } from './bands.js';
export { paperRules, clamp01, type LipWeights } from './rules.js';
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
export { PaperModel, paperBandBins } from './paper-model.js';
export {
  DefaultModel,
  DEFAULT_MODEL_TUNING,
  DEFAULT_FEATURE_NAMES,
  readDefaultFeatures,
  type DefaultModelFeatures,
} from './default-model.js';
export {
  FormantSpacing,
  VocalTractEstimator,
  VOCAL_TRACT_ESTIMATION,
  REFERENCE_FORMANT_SPACING_HZ,
} from './vocal-tract.js';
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
  type RigName,
  type RigMapping,
  type RigChannelMapping,
  type ChannelOf,
} from './rigs.js';
