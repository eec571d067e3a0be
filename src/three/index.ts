/**
 * lipsync-live/three: puts the engine's weights onto three.js characters (morph targets by
 * name, VRM expressions) and ships a built-in head made by the project's own code.
 *
 * @packageDocumentation
 */
export {
  MorphTargetApplier,
  VrmExpressionApplier,
  createApplier,
  detectRig,
  morphTargetNames,
  foldTargetName,
  type LipSyncApplier,
  type ApplierOptions,
  type RigDetection,
  type VrmExpressionManagerLike,
  type VrmLike,
} from './appliers.js';
export {
  LipSyncHead,
  createHead,
  createHeadLights,
  HEAD_MORPH_TARGETS,
  HEAD_MORPH_TARGET_NAMES,
  HEAD_VOWEL_RIG,
  type HeadMorphTargetName,
  type HeadOptions,
  type HeadColours,
} from './head.js';
