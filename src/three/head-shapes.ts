/**
 * The built-in head's shape data: the mouth parameters that its morph targets set and the
 * layout of the face, in head units (1 unit ≈ 11 cm; the head is about 2 units tall, facing +z, y up).
 */

/** Mouth parameters that shape the head; all 0 at rest. */
export interface MouthParameters {
  /** Jaw rotation about the hinge, in radians (positive opens). */
  jaw: number;
  /** Lips pursed forward and narrowed, 0–1. */
  pucker: number;
  /** Lips pushed forward into an open ring, 0–1. */
  funnel: number;
  /** Left half of the lips pressed thin, 0–1 (the character's left, +x). */
  pressLeft: number;
  /** Right half of the lips pressed thin, 0–1. */
  pressRight: number;
  /** Upper lip rolled in, 0–1. */
  rollUpper: number;
  /** Lower lip rolled in, 0–1. */
  rollLower: number;
  /** Upper lip raised on the left, 0–1. */
  upperUpLeft: number;
  /** Upper lip raised on the right, 0–1. */
  upperUpRight: number;
  /** Lower lip lowered on the left, 0–1. */
  lowerDownLeft: number;
  /** Lower lip lowered on the right, 0–1. */
  lowerDownRight: number;
  /** Left mouth corner pulled outward, 0–1. */
  stretchLeft: number;
  /** Right mouth corner pulled outward, 0–1. */
  stretchRight: number;
  /** Lips brought together against the jaw opening, 0–1. */
  close: number;
}

/** The mouth at rest: every parameter 0. */
export const REST: MouthParameters = {
  jaw: 0,
  pucker: 0,
  funnel: 0,
  pressLeft: 0,
  pressRight: 0,
  rollUpper: 0,
  rollLower: 0,
  upperUpLeft: 0,
  upperUpRight: 0,
  lowerDownLeft: 0,
  lowerDownRight: 0,
  stretchLeft: 0,
  stretchRight: 0,
  close: 0,
};

// Face layout in head units (the head is about 2 units tall, facing +z, y up).
/** Face layout, head units. */
export const MOUTH_Y = -0.5;
/** Face layout, head units. */
export const MOUTH_HALF_WIDTH = 0.235;
/** Face layout, head units. */
export const EYE_X = 0.27;
/** Face layout, head units. */
export const EYE_Y = 0.15;
/** Face layout, head units. */
export const EYE_RADIUS = 0.105;
/** Face layout, head units. */
export const HINGE_Y = -0.02;
/** Face layout, head units. */
export const HINGE_Z = -0.12;
