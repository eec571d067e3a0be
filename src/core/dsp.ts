/**
 * lipsync-live/dsp: the building blocks of the analysis, for those who compose their own pipeline or check ours
 * against another implementation: the Blackman window, the real FFT, the spec-exact `AnalyserNode` spectrum, the
 * paper's band functions and rules, the two model classes and the vocal-tract estimator.
 *
 * Stability: this entry follows the algorithms, not the application. Until 1.0 its names and signatures may change
 * in a minor version (see the README's stability policy); the main entry (`lipsync-live`) is what applications use.
 *
 * @packageDocumentation
 */
export { blackmanWindow } from './window.js';
export { RealFft } from './fft.js';
export { SpectrumAnalyser, MIN_FFT_SIZE, MAX_FFT_SIZE } from './analyser.js';
export { PAPER_BAND_EDGES_HZ, bandBins, applySensitivity, bandEnergies } from './bands.js';
export { paperRules, clamp01 } from './rules.js';
export { PaperModel, paperBandBins } from './paper-model.js';
export { DefaultModel, DEFAULT_MODEL_TUNING, readDefaultFeatures } from './default-model.js';
export {
  FormantTracker,
  VowelEstimator,
  PaperVowels,
  VOWEL_TUNING,
  PAPER_VOWEL_WINDOW_S,
  silentVowels,
} from './vowels.js';
export {
  FormantSpacing,
  VocalTractEstimator,
  VOCAL_TRACT_ESTIMATION,
  REFERENCE_FORMANT_SPACING_HZ,
} from './vocal-tract.js';
export { PolyphaseResampler, resamplePcm } from './resampler.js';
