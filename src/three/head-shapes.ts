/**
 * The built-in head's shape data, one table per part: every tuned number of the geometry, with its
 * unit. The builders (head-skull.ts, head-mouth.ts, head-features.ts) read these tables and hold
 * no tuned numbers of their own, so a part can be changed here without reading the others' code.
 *
 * Units: head units (1 unit ≈ 11 cm; the head is about 2 units tall, its origin the centre of the
 * skull, facing +z, y up, +x the character's left); angles in radians. "Shares" are dimensionless.
 * Grid resolutions are quads at `detail: 1` where the part scales with detail.
 *
 * The morph targets' mouth-parameter sets are the public `HEAD_MORPH_TARGETS` in head.ts; the idle
 * motion's tuning is `IDLE_MOTION` in head-idle.ts. test/three/head-digest.test.ts pins the head's
 * output bit for bit, so a change here that is meant fails it until its digests are updated.
 *
 * Longer than the project's ~400 lines on purpose: it is data and the comments that give each
 * number its meaning and unit, and keeping every table in one file is the point of it.
 */

/** A point or size x y z, in head units. */
type Triple = readonly [number, number, number];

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

/** Where the mouth and eyes sit on the face. */
export const FACE = {
  /** Height of the mouth line (where the lips meet at rest). */
  mouthY: -0.5,
  /** Half the mouth's width, corner to middle. */
  mouthHalfWidth: 0.235,
  /** Distance of each eye's centre from the midline. */
  eyeX: 0.27,
  /** Height of the eyes' centres. */
  eyeY: 0.15,
} as const;

/** The base skull: a sphere scaled to these radii, narrowed towards the jaw, flattened at the face. */
export const SKULL = {
  /** Half-width, half-height and half-depth of the base ellipsoid. */
  radiusX: 0.76,
  radiusY: 1,
  radiusZ: 0.86,
  /** The jaw taper runs from this height of the unit direction (above: none)… */
  taperFrom: 0.15,
  /** …to this one (below: full). */
  taperTo: -0.95,
  /** Share of the width lost at full taper. */
  taperX: 0.14,
  /** Share of the depth lost at full taper. */
  taperZ: 0.04,
  /** Depth taken off the front, times the cube of the direction's z. */
  faceFlattening: 0.08,
  /** The facial relief fades in between these z components of the unit direction (the sides carry none). */
  reliefFrom: 0.3,
  reliefTo: 0.75,
} as const;

/**
 * The nose ridge's profile along its length: a low bridge at the root, rising (a power curve) to
 * the tip, then a Gaussian fall-off under the tip; across, a Gaussian that widens towards the tip.
 */
export const NOSE = {
  /** Height of the nose's root (between the eyes), where the rise starts. */
  rootY: 0.22,
  /** Length of the rise, root to tip, along y. */
  length: 0.4,
  /** Height of the tip's end of the rise (below: the fall-off). */
  tipY: -0.18,
  /** Relief at the root, and how fast it fades above it. */
  rootHeight: 0.03,
  rootFade: 0.08,
  /** Relief gained from root to tip, as `rise · along^risePower` (along 0 at the root, 1 at the tip). */
  rise: 0.15,
  risePower: 1.6,
  /** Relief at the tip (rootHeight + rise, so the profile is continuous), and how fast it falls off below. */
  tipHeight: 0.18,
  tipFade: 0.055,
  /** Gaussian half-width across the ridge at the root, and what it gains by the tip. */
  halfWidth: 0.05,
  widening: 0.05,
} as const;

/**
 * One bump of the facial relief. A `gauss` (a Gaussian bump) adds `height · exp(−(dx/sx)² − (dy/sy)²)`; a `band`
 * (a horizontal ridge with a flat top) adds `height · exp(−(dy/sy)²) · exp(−(dx/sx)⁴)`, where
 * dx, dy are the offsets from the centre (x, y); a pair (`sides: 2`) sits at ±x.
 */
export interface ReliefBump {
  /** What it shapes. */
  readonly name: string;
  /** The profile across x. */
  readonly shape: 'gauss' | 'band';
  /** Peak height above the skull, negative for a hollow. */
  readonly height: number;
  /** Centre. */
  readonly x: number;
  readonly y: number;
  /** Widths along x and y. */
  readonly sx: number;
  readonly sy: number;
  /** 2: a pair, at ±x; 1: one bump, at x. */
  readonly sides: 1 | 2;
}

/** The facial relief after the nose ridge, added in this order on the front of the skull. */
export const RELIEF_BUMPS: readonly ReliefBump[] = [
  { name: 'nose tip', shape: 'gauss', height: 0.035, x: 0, y: -0.16, sx: 0.055, sy: 0.055, sides: 1 },
  { name: 'nostril wings', shape: 'gauss', height: 0.055, x: 0.075, y: -0.2, sx: 0.035, sy: 0.04, sides: 2 },
  { name: 'brow ridge', shape: 'band', height: 0.035, x: 0, y: 0.34, sx: 0.42, sy: 0.06, sides: 1 },
  { name: 'eye sockets', shape: 'gauss', height: -0.055, x: FACE.eyeX, y: FACE.eyeY, sx: 0.1, sy: 0.08, sides: 2 },
  { name: 'cheekbones', shape: 'gauss', height: 0.035, x: 0.36, y: -0.05, sx: 0.12, sy: 0.12, sides: 2 },
  { name: 'muzzle', shape: 'gauss', height: 0.06, x: 0, y: FACE.mouthY, sx: 0.24, sy: 0.16, sides: 1 },
  { name: 'chin', shape: 'gauss', height: 0.05, x: 0, y: -0.82, sx: 0.17, sy: 0.09, sides: 1 },
  { name: 'lip–chin groove', shape: 'gauss', height: -0.015, x: 0, y: -0.655, sx: 0.12, sy: 0.03, sides: 1 },
  { name: 'philtrum', shape: 'gauss', height: -0.006, x: 0, y: -0.34, sx: 0.02, sy: 0.05, sides: 1 },
];

/** The jaw: its hinge, the seam where skin stops following it, and how the lower lip's corners lag. */
export const JAW = {
  /** The hinge, an x axis through (y, z), below the ears. */
  hingeY: -0.02,
  hingeZ: -0.12,
  /** The seam runs along the mouth line and, beyond this share of the mouth's half-width, rises outward… */
  seamStart: 0.97,
  /** …by this much per unit of x. */
  seamRise: 0.35,
  /** Half-width of the seam's blend at the middle of the mouth. */
  seamSoftness: 0.004,
  /** What the blend gains towards the corners (from `cornerFrom` of the half-width to the corner)… */
  cornerSoftness: 0.03,
  cornerFrom: 0.9,
  /** …and per unit of x beyond the corner. */
  seamWidening: 0.35,
  /** Skin follows the jaw only in front: from none at this z to full at `depthTo`. */
  depthFrom: -0.35,
  depthTo: 0.15,
  /** Share of the jaw's rotation the lower lip's corners lose (so an open mouth narrows to its corners)… */
  cornerLag: 0.65,
  /** …fading with height from the mouth line over this width. */
  cornerLagHeight: 0.12,
} as const;

/** The skin around the mouth: the slit cut out of the skull grid and how far the skin follows the lips. */
export const SKIN = {
  /** Skull grid resolution: around (u) and top to bottom (v). */
  segmentsU: 200,
  segmentsV: 150,
  /** The slit: a superellipse, `(x/halfWidth)^power + (dy/halfHeight)² < 1`, only on the front (z above minZ). */
  slitHalfWidth: 0.97, // share of the mouth's half-width
  slitHalfHeight: 0.018,
  slitPower: 4,
  slitMinZ: 0.2,
  /** Skin follows the lips fully within this share of the mouth's half-width… */
  followX: 0.9,
  /** …and this height from the mouth line, then fades out (a Gaussian of this radius)… */
  followY: 0.06,
  followFade: 0.13,
  /** …and only in front, from none at this z to full at `followDepthTo`. */
  followDepthFrom: 0.25,
  followDepthTo: 0.55,
} as const;

/** One lip's size at the middle of the mouth (its cross-section's half-axes thin to `LIPS.cornerHalfAxis` at the corners). */
export interface LipSize {
  /** Vertical half-axis added at the middle. */
  readonly halfHeight: number;
  /** Depth half-axis added at the middle. */
  readonly halfDepth: number;
  /** How far the lip moves towards the other one at full `close`. */
  readonly close: number;
}

/**
 * The lips' cross-section (an ellipse in the y–z plane at each position `s` ∈ [−1, 1] along the
 * mouth) and how each mouth parameter changes it, at full weight. "At the corners" means at s = ±1.
 */
export const LIPS = {
  upper: { halfHeight: 0.038, halfDepth: 0.034, close: 0.02 } satisfies LipSize,
  lower: { halfHeight: 0.045, halfDepth: 0.04, close: 0.09 } satisfies LipSize,
  /** Half-axes of the section at the corners (added to both). */
  cornerHalfAxis: 0.005,
  /** Depth of the lips' centre line behind the skin surface at rest. */
  restInset: 0.012,
  /** Samples of that rest depth along the mouth. */
  restSamples: 64,
  /** Over s ∈ [−sideBlend, sideBlend] the left and right parameters (press, stretch, raise, lower) blend. */
  sideBlend: 0.4,
  /** The section's centre sits this many vertical half-axes from the mouth line. */
  centreOffset: 0.9,
  /** Pursing gathers the lips at the corners (their sections stay thick there, closing into a ring): share… */
  gatherPucker: 0.55,
  gatherFunnel: 0.35,
  /** …with the gathered thickness falling by this share towards the corners. */
  gatherCornerThinning: 0.4,
  /** Share of the mouth's width lost. */
  narrowPucker: 0.4,
  narrowFunnel: 0.25,
  /** Share of the mouth's width gained. */
  widenPress: 0.05,
  /** How far out the corners move at full stretch. */
  stretchOut: 0.06,
  /** How far forward the lips move at the middle, and the share of that lost at the corners. */
  forwardPucker: 0.1,
  forwardPuckerCorners: 0.6,
  forwardFunnel: 0.07,
  forwardFunnelCorners: 0.5,
  /** How far back. */
  backPress: 0.004,
  backRoll: 0.008,
  /** …for stretch, at the corners (none at the middle). */
  backStretch: 0.02,
  /** Share of the vertical half-axis gained / lost. */
  thickenPucker: 0.3,
  thickenFunnel: 0.15,
  thinPress: 0.4,
  thinRoll: 0.25,
  /** Share of the depth half-axis gained / lost. */
  deepenPucker: 0.4,
  deepenFunnel: 0.3,
  shallowPress: 0.1,
  /** How far apart the lips move at the middle: funnel (an open ring), raise or lower (flat to near the corners). */
  gapFunnel: 0.03,
  gapRaise: 0.05,
  /** Cupid's bow on the upper lip's border: two peaks at ±peakAt… */
  bowPeak: 0.007,
  bowPeakAt: 0.16,
  bowPeakWidth: 0.1,
  /** …and a dip at the middle. */
  bowDip: 0.006,
  bowDipWidth: 0.07,
  /** Tube resolution: along the mouth and around the section, per lip. */
  segmentsAlong: 72,
  segmentsAround: 28,
} as const;

/** One arch of teeth. */
export interface TeethArch {
  /** Radius of the arch (a circle seen from above). */
  readonly radius: number;
  /** How much further back than the upper arch it sits. */
  readonly setBack: number;
  /** Height of the teeth's top edge above the mouth line. */
  readonly top: number;
  /** Height of the front teeth (the others are shorter by `TEETH.shorterPerRadian`). */
  readonly height: number;
}

/** The teeth: rounded boxes (superellipsoids) spread over an upper and a lower arch behind the lips. */
export const TEETH = {
  upper: { radius: 0.17, setBack: 0, top: 0.074, height: 0.072 } satisfies TeethArch,
  lower: { radius: 0.155, setBack: 0.008, top: -0.004, height: 0.05 } satisfies TeethArch,
  /** Teeth per arch. */
  count: 10,
  /** The angle the arch spans. */
  spread: 1.9,
  /** The arch's front, behind the lips' centre line. */
  behindLips: 0.045,
  /** Teeth within this angle of the middle are front teeth (wider). */
  frontWithin: 0.4,
  /** Half-widths of front and other teeth. */
  frontHalfWidth: 0.021,
  sideHalfWidth: 0.018,
  /** Half-depth of every tooth. */
  halfDepth: 0.014,
  /** Height lost per radian away from the middle. */
  shorterPerRadian: 0.01,
  /** Superellipse exponent of the box's rounding (1 is an ellipsoid, smaller is boxier). */
  roundness: 0.4,
  /** Resolution per tooth. */
  segmentsU: 12,
  segmentsV: 8,
} as const;

/** An ellipsoid inside the mouth, placed from the mouth line and the lips' centre line. */
export interface MouthEllipsoid {
  /** Its centre, below the mouth line and behind the lips' centre line at the middle. */
  readonly below: number;
  readonly behind: number;
  /** Its radii. */
  readonly radii: Triple;
  /** Resolution (around; half of it top to bottom). */
  readonly segments: number;
}

/** The tongue, on the floor of the mouth (it follows the jaw). */
export const TONGUE: MouthEllipsoid = { below: 0.07, behind: 0.25, radii: [0.11, 0.04, 0.15], segments: 32 };

/** The dark mouth interior, a shell seen from inside (it stays still). */
export const MOUTH_INTERIOR: MouthEllipsoid = { below: 0.06, behind: 0.34, radii: [0.31, 0.2, 0.27], segments: 48 };

/** The eyes: eyeballs with iris and pupil caps, and upper lids with a lash rim. */
export const EYES = {
  /** Eyeball radius. */
  radius: 0.105,
  /** How far the eyeball's front stands out of the skin surface of the socket. */
  protrusion: 0.034,
  /** Iris and pupil: caps lifted off the eyeball, spanning these angles from the front. */
  irisLift: 0.001,
  irisAngle: 0.43,
  pupilLift: 0.002,
  pupilAngle: 0.19,
  /** Resolution of each cap (around, front to back). */
  capSegmentsU: 32,
  capSegmentsV: 10,
  /** The lid: a shell this far off the eyeball, spanning this angle from the top. */
  lidGap: 0.006,
  lidAngle: 1.45,
  lidSegmentsU: 32,
  lidSegmentsV: 12,
  /** Lid rotation about x when open and when shut (positive turns it down). */
  lidOpenAngle: -0.3,
  lidClosedAngle: 1.15,
  /** The lash rim along the lid's edge: a tube of these half-widths, radial (head units) and along the eye (radians). */
  lashRadialHalfWidth: 0.008,
  lashAngularHalfWidth: 0.016,
  lashSegmentsU: 48,
  lashSegmentsV: 6,
} as const;

/** The brows: tapering tubes on the skin above the eyes. */
export const BROWS = {
  /** Inner end's distance from the midline, and the brow's length outward. */
  innerX: 0.12,
  length: 0.25,
  /** Height of the inner end. */
  y: 0.31,
  /** Height of the arch (a half sine, complete at 1/archSpan of the length). */
  arch: 0.03,
  archSpan: 1.3,
  /** Drop towards the outer end (times the square of the position along). */
  droop: 0.03,
  /** Vertical half-thickness at the inner end, the share of it lost at the outer end, and a minimum added. */
  halfThickness: 0.022,
  taper: 0.55,
  minHalfThickness: 0.006,
  /** Lift off the skin, and depth half-thickness. */
  lift: 0.004,
  halfDepth: 0.012,
  segmentsU: 40,
  segmentsV: 12,
} as const;

/** The ears: ellipsoids at the sides. */
export const EARS = {
  /** Centre (x on both sides, ±). */
  centre: [0.72, 0.06, -0.08] as Triple,
  radii: [0.07, 0.17, 0.11] as Triple,
  segments: 24,
} as const;

/**
 * The hair: a cap over the skull whose lower edge (the hairline) is a smooth curve, high on the
 * forehead, above the ears at the sides, low at the nape; it thins to nothing at the edge.
 */
export const HAIR = {
  /** The hairline's angle from the crown at the front… */
  hairlineFront: 0.92,
  /** …plus this much at the back (times `back^backPower`, back 0 at the front, 1 at the nape)… */
  hairlineBack: 1.08,
  backPower: 1.4,
  /** …plus a wave of this depth and count around the head, fading to nothing at the back. */
  waveDepth: 0.05,
  waves: 6,
  /** Thickness at the hairline and what it gains by the crown (between these heights of the unit direction). */
  thickness: 0.03,
  crownThickness: 0.07,
  crownFrom: 0.2,
  crownTo: 1,
  /** The thickness fades out between these shares of the way from the crown to the hairline… */
  edgeFadeFrom: 1,
  edgeFadeTo: 0.75,
  /** …over a minimum. */
  minThickness: 0.004,
  segmentsU: 160,
  segmentsV: 60,
} as const;

/** The neck: a tube below the head, widening downward. */
export const NECK = {
  /** Radius at the top, and what it gains by the bottom. */
  radius: 0.38,
  flare: 0.08,
  /** Height of the top, and the length downward. */
  top: -0.7,
  length: 0.9,
  /** Its axis's z, and its depth as a share of its width. */
  z: -0.24,
  depth: 0.95,
  segmentsU: 48,
  segmentsV: 8,
} as const;

/** The point the head sways about (on top of the neck, on the midline). */
export const SWAY_PIVOT = { y: -0.75, z: -0.12 } as const;

/** One material of the head. */
export interface HeadMaterial {
  /** Colour, a CSS colour string. */
  readonly colour: string;
  /** Roughness, 0 (mirror) to 1 (matte); every material has metalness 0. */
  readonly roughness: number;
}

/** The materials; skin, lips, hair and iris colours are the defaults of `HeadColours`. */
export const MATERIALS = {
  skin: { colour: '#d9a184', roughness: 0.62 },
  lips: { colour: '#b4545c', roughness: 0.42 },
  /** Hair, brows and lashes. */
  hair: { colour: '#3b2a20', roughness: 0.8 },
  teeth: { colour: '#f2eee4', roughness: 0.3 },
  tongue: { colour: '#a8464f', roughness: 0.5 },
  /** Drawn from inside only. */
  interior: { colour: '#140405', roughness: 1 },
  sclera: { colour: '#f4f1ec', roughness: 0.25 },
  iris: { colour: '#4f6f8f', roughness: 0.35 },
  pupil: { colour: '#0b0b0d', roughness: 0.2 },
} as const satisfies Record<string, HeadMaterial>;

/** One light of `createHeadLights`: colour (hex), intensity, and position (head units) for a directional light. */
export interface HeadLight {
  readonly colour: number;
  readonly intensity: number;
  readonly position: Triple;
}

/** The lights that suit the head: a sky/ground fill, a warm key from the upper left, a cool fill and a rim. */
export const LIGHTS = {
  hemisphere: { sky: 0xf2f5ff, ground: 0x4a3a30, intensity: 1.1 },
  key: { colour: 0xfff1e0, intensity: 2.2, position: [-2, 2.5, 4] } satisfies HeadLight,
  fill: { colour: 0xe0ecff, intensity: 0.7, position: [3, 0.5, 3] } satisfies HeadLight,
  rim: { colour: 0xdde8ff, intensity: 1.2, position: [0, 2, -4] } satisfies HeadLight,
} as const;
