import {
  BackSide,
  BufferAttribute,
  BufferGeometry,
  Color,
  DirectionalLight,
  Group,
  HemisphereLight,
  Mesh,
  MeshStandardMaterial,
  type Material,
} from 'three';
import { IdleMotion, LID_ANGLES, setLidsClosed } from './head-idle.js';

/**
 * The built-in head: a stylised human head built from the project's own code (no downloaded
 * asset). Every surface is a parametric grid; each morph target is the difference between the
 * grid at rest and the grid generated with one set of mouth parameters, so skin, lips, teeth,
 * tongue and mouth interior move together without sculpted data.
 */

/** Mouth parameters that shape the head; all 0 at rest. */
interface MouthParameters {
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

const REST: MouthParameters = {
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

/**
 * The head's morph targets: the paper's three shapes (as in its Fig. 2) and ARKit-named
 * aliases, each as the mouth parameters it sets at full weight.
 */
export const HEAD_MORPH_TARGETS = {
  /** The paper's kiss: lips rounded and pushed forward with a small opening, as for /u/. */
  kiss: { pucker: 1, funnel: 0.25, jaw: 0.02 },
  /** The paper's lips pressed: both lips thinned and pressed together, as for /m/ or a fricative. */
  lipsClosed: { pressLeft: 1, pressRight: 1, rollUpper: 0.45, rollLower: 0.45, stretchLeft: 0.25, stretchRight: 0.25 },
  /** The paper's mouth open: the jaw dropped with the lips parted, as for /a/. */
  mouthOpen: { jaw: 0.24, upperUpLeft: 0.45, upperUpRight: 0.45, lowerDownLeft: 0.35, lowerDownRight: 0.35 },
  /** ARKit jawOpen: the jaw alone, wider than speech needs at 1 (the ARKit table sends 0.7 for an /a/). */
  jawOpen: { jaw: 0.34 },
  /** ARKit mouthClose: the lips held together while the jaw opens. */
  mouthClose: { close: 1 },
  /** ARKit mouthFunnel: lips forward in an open ring. */
  mouthFunnel: { funnel: 1 },
  /** ARKit mouthPucker: lips pursed and narrow. */
  mouthPucker: { pucker: 1 },
  /** ARKit mouthPressLeft. */
  mouthPressLeft: { pressLeft: 1 },
  /** ARKit mouthPressRight. */
  mouthPressRight: { pressRight: 1 },
  /** ARKit mouthRollLower. */
  mouthRollLower: { rollLower: 1 },
  /** ARKit mouthRollUpper. */
  mouthRollUpper: { rollUpper: 1 },
  /** ARKit mouthLowerDownLeft. */
  mouthLowerDownLeft: { lowerDownLeft: 1 },
  /** ARKit mouthLowerDownRight. */
  mouthLowerDownRight: { lowerDownRight: 1 },
  /** ARKit mouthUpperUpLeft. */
  mouthUpperUpLeft: { upperUpLeft: 1 },
  /** ARKit mouthUpperUpRight. */
  mouthUpperUpRight: { upperUpRight: 1 },
  /** ARKit mouthStretchLeft. */
  mouthStretchLeft: { stretchLeft: 1 },
  /** ARKit mouthStretchRight. */
  mouthStretchRight: { stretchRight: 1 },
} as const satisfies Record<string, Partial<MouthParameters>>;
/** The type of {@link HEAD_MORPH_TARGETS}. */
export type HEAD_MORPH_TARGETS = typeof HEAD_MORPH_TARGETS;
/** The name of one of the head's morph targets. */
export type HeadMorphTargetName = keyof HEAD_MORPH_TARGETS;
/** Every morph target of the head, in the order of its morph attributes. */
export const HEAD_MORPH_TARGET_NAMES = Object.keys(HEAD_MORPH_TARGETS) as HeadMorphTargetName[];

// Face layout in head units (the head is about 2 units tall, facing +z, y up).
const MOUTH_Y = -0.5;
const MOUTH_HALF_WIDTH = 0.235;
const EYE_X = 0.27;
const EYE_Y = 0.15;
const EYE_RADIUS = 0.105;
const HINGE_Y = -0.02;
const HINGE_Z = -0.12;

function smoothstep(edge0: number, edge1: number, x: number): number {
  const t = Math.min(1, Math.max(0, (x - edge0) / (edge1 - edge0)));
  return t * t * (3 - 2 * t);
}

function gauss(dx: number, sx: number, dy: number, sy: number): number {
  return Math.exp(-((dx / sx) ** 2) - (dy / sy) ** 2);
}

type Vec3 = [number, number, number];

/** Height of the facial features above the base skull at face coordinates (x, y), in head units. */
function featureRelief(x: number, y: number): number {
  const ax = Math.abs(x);
  const along = Math.min(1, Math.max(0, (0.22 - y) / 0.4));
  const noseWidth = 0.05 + 0.05 * along;
  let ridge: number;
  if (y > 0.22) ridge = 0.03 * Math.exp(-(((y - 0.22) / 0.08) ** 2));
  else if (y > -0.18) ridge = 0.03 + 0.15 * along ** 1.6;
  else ridge = 0.18 * Math.exp(-(((y + 0.18) / 0.055) ** 2));
  return (
    ridge * Math.exp(-((x / noseWidth) ** 2)) +
    0.035 * gauss(x, 0.055, y + 0.16, 0.055) +
    0.055 * gauss(ax - 0.075, 0.035, y + 0.2, 0.04) +
    0.035 * Math.exp(-(((y - 0.34) / 0.06) ** 2)) * Math.exp(-((x / 0.42) ** 4)) -
    0.055 * gauss(ax - EYE_X, 0.1, y - EYE_Y, 0.08) +
    0.035 * gauss(ax - 0.36, 0.12, y + 0.05, 0.12) +
    0.06 * gauss(x, 0.24, y - MOUTH_Y, 0.16) +
    0.05 * gauss(x, 0.17, y + 0.82, 0.09) -
    0.015 * gauss(x, 0.12, y + 0.655, 0.03) -
    0.006 * gauss(x, 0.02, y + 0.34, 0.05)
  );
}

/** The skin surface point in the unit-sphere direction (dx, dy, dz). */
function skullPoint(dx: number, dy: number, dz: number): Vec3 {
  const lower = smoothstep(0.15, -0.95, dy);
  let x = 0.76 * dx * (1 - 0.14 * lower);
  const y = 1.0 * dy;
  let z = 0.86 * dz * (1 - 0.04 * lower);
  if (dz > 0) z -= 0.08 * dz ** 3;
  const front = smoothstep(0.3, 0.75, dz);
  const relief = front * featureRelief(x, y);
  const length = Math.hypot(x, y, z);
  x += (x / length) * relief;
  z += (z / length) * relief;
  return [x, y + (y / length) * relief, z];
}

/** The z of the front skin surface at face coordinates (x, y), by fixed-point search over directions. */
function frontSurfaceZ(x: number, y: number): number {
  let dx = x / 0.76;
  let dy = y;
  for (let iteration = 0; iteration < 40; iteration++) {
    const dz = Math.sqrt(Math.max(1e-6, 1 - dx * dx - dy * dy));
    const point = skullPoint(dx, dy, dz);
    dx += (x - point[0]) / 0.8;
    dy += y - point[1];
    const norm = Math.hypot(dx, dy);
    if (norm > 0.999) {
      dx *= 0.999 / norm;
      dy *= 0.999 / norm;
    }
  }
  return skullPoint(dx, dy, Math.sqrt(Math.max(1e-6, 1 - dx * dx - dy * dy)))[2];
}

/** Rotates `point` about the jaw hinge (an x axis) by `angle` radians, in place. */
function rotateJaw(point: Vec3, angle: number): void {
  if (angle === 0) return;
  const y = point[1] - HINGE_Y;
  const z = point[2] - HINGE_Z;
  const cos = Math.cos(angle);
  const sin = Math.sin(angle);
  point[1] = HINGE_Y + y * cos - z * sin;
  point[2] = HINGE_Z + y * sin + z * cos;
}

/** How much a skin point at rest follows the jaw: 1 on the chin, 0 on the skull, a seam at the mouth line. */
function skinJawWeight(x: number, y: number, z: number): number {
  const beyond = Math.max(0, Math.abs(x) - MOUTH_HALF_WIDTH * 0.97);
  const seam = MOUTH_Y + 0.35 * beyond;
  const width = 0.004 + 0.03 * smoothstep(MOUTH_HALF_WIDTH * 0.9, MOUTH_HALF_WIDTH, Math.abs(x)) + 0.35 * beyond;
  return (
    smoothstep(seam + width, seam - width, y) * smoothstep(-0.35, 0.15, z) * lowerLipJawShare(x / MOUTH_HALF_WIDTH, y)
  );
}

/**
 * The lower lip's corners follow the jaw less than its middle, so an open mouth narrows to its
 * corners as a real one does instead of opening as a box.
 */
function lowerLipJawShare(s: number, y: number): number {
  return 1 - 0.65 * Math.min(1, s * s) ** 2 * Math.exp(-(((y - MOUTH_Y) / 0.12) ** 2));
}

/** The lip outline cross-section at position `s` ∈ [-1, 1] (left to right) for parameters `P`. */
interface LipSection {
  x: number;
  cy: number;
  cz: number;
  rv: number;
  rz: number;
}

const lipRestZ: number[] = [];
const LIP_SAMPLES = 64;
function restLipZ(s: number): number {
  if (lipRestZ.length === 0) {
    for (let i = 0; i <= LIP_SAMPLES; i++) {
      const sample = -1 + (2 * i) / LIP_SAMPLES;
      lipRestZ.push(frontSurfaceZ(MOUTH_HALF_WIDTH * sample, MOUTH_Y) - 0.012);
    }
  }
  const position = ((s + 1) / 2) * LIP_SAMPLES;
  const i = Math.min(LIP_SAMPLES - 1, Math.floor(position));
  const t = position - i;
  return (lipRestZ[i] as number) * (1 - t) + (lipRestZ[i + 1] as number) * t;
}

function lipSection(upper: boolean, s: number, P: MouthParameters): LipSection {
  const left = smoothstep(-0.4, 0.4, s);
  const right = 1 - left;
  const press = P.pressLeft * left + P.pressRight * right;
  const stretch = P.stretchLeft * left + P.stretchRight * right;
  const roll = upper ? P.rollUpper : P.rollLower;
  // Pursing gathers the lips at the corners, so their sections stay thick there and close into a ring.
  const gathered = 0.55 * P.pucker + 0.35 * P.funnel;
  const body = Math.sqrt(Math.max(0, 1 - s * s)) * (1 - gathered) + gathered * (1 - 0.4 * s * s);
  const centre = 1 - s * s;
  const flat = 1 - s ** 4;
  const x =
    MOUTH_HALF_WIDTH * s * (1 - 0.4 * P.pucker - 0.25 * P.funnel + 0.05 * press) + 0.06 * stretch * s * Math.abs(s);
  const cz =
    restLipZ(s) +
    0.1 * P.pucker * (1 - 0.6 * s * s) +
    0.07 * P.funnel * (1 - 0.5 * s * s) -
    0.004 * press -
    0.008 * roll -
    0.02 * stretch * s * s;
  const rvBase = upper ? 0.038 * body + 0.005 : 0.045 * body + 0.005;
  const rzBase = upper ? 0.034 * body + 0.005 : 0.04 * body + 0.005;
  const rv = rvBase * (1 + 0.3 * P.pucker + 0.15 * P.funnel) * (1 - 0.4 * press) * (1 - 0.25 * roll);
  const rz = rzBase * (1 + 0.4 * P.pucker + 0.3 * P.funnel) * (1 - 0.1 * press);
  let cy: number;
  if (upper) {
    const gap = 0.03 * P.funnel * centre + 0.05 * (P.upperUpLeft * left + P.upperUpRight * right) * flat;
    cy = MOUTH_Y + 0.9 * rv + gap - 0.02 * P.close * flat;
  } else {
    const gap = 0.03 * P.funnel * centre + 0.05 * (P.lowerDownLeft * left + P.lowerDownRight * right) * flat;
    cy = MOUTH_Y - 0.9 * rv - gap + 0.09 * P.close * flat;
  }
  return { x, cy, cz, rv, rz };
}

/** A mesh's vertices for one set of mouth parameters, over a fixed index. */
interface Part {
  readonly name: string;
  readonly material: Material;
  readonly index: number[];
  positions(P: MouthParameters): Float32Array;
}

/** A (u, v) grid of `uSegments` × `vSegments` quads; `keep` may drop a triangle by its rest corners. */
function grid(
  uSegments: number,
  vSegments: number,
  point: (u: number, v: number) => Vec3,
  keep: (a: Vec3, b: Vec3, c: Vec3) => boolean = () => true,
): { points: Vec3[]; uv: [number, number][]; index: number[] } {
  const points: Vec3[] = [];
  const uv: [number, number][] = [];
  for (let j = 0; j <= vSegments; j++) {
    for (let i = 0; i <= uSegments; i++) {
      points.push(point(i / uSegments, j / vSegments));
      uv.push([i / uSegments, j / vSegments]);
    }
  }
  const index: number[] = [];
  const row = uSegments + 1;
  const push = (a: number, b: number, c: number) => {
    if (keep(points[a] as Vec3, points[b] as Vec3, points[c] as Vec3)) index.push(a, b, c);
  };
  for (let j = 0; j < vSegments; j++) {
    for (let i = 0; i < uSegments; i++) {
      const a = j * row + i;
      push(a, a + row, a + 1);
      push(a + 1, a + row, a + row + 1);
    }
  }
  return { points, uv, index };
}

/** A part whose vertices are rigid at rest and rotate with the jaw by a per-vertex weight. */
function jawPart(
  name: string,
  material: Material,
  points: Vec3[],
  index: number[],
  jawWeight: (p: Vec3) => number,
): Part {
  const weights = points.map(jawWeight);
  return {
    name,
    material,
    index,
    positions(P) {
      const out = new Float32Array(points.length * 3);
      points.forEach((rest, i) => {
        const p: Vec3 = [rest[0], rest[1], rest[2]];
        rotateJaw(p, P.jaw * (weights[i] as number));
        out.set(p, i * 3);
      });
      return out;
    },
  };
}

function ellipsoidPoints(centre: Vec3, radii: Vec3, segments: number): { points: Vec3[]; index: number[] } {
  const { points, index } = grid(segments, Math.round(segments / 2), (u, v) => {
    const theta = Math.PI * (2 * u + 1); // seam at the back, out of sight
    const phi = v * Math.PI;
    return [
      centre[0] + radii[0] * Math.sin(theta) * Math.sin(phi),
      centre[1] + radii[1] * Math.cos(phi),
      centre[2] + radii[2] * Math.cos(theta) * Math.sin(phi),
    ];
  });
  return { points, index };
}

function merge(pieces: { points: Vec3[]; index: number[] }[]): { points: Vec3[]; index: number[] } {
  const points: Vec3[] = [];
  const index: number[] = [];
  for (const piece of pieces) {
    const offset = points.length;
    points.push(...piece.points);
    for (const i of piece.index) index.push(i + offset);
  }
  return { points, index };
}

/** Colours of the built-in head, each a CSS colour string or a number such as `0xd9a184`. */
export interface HeadColours {
  /** Skin; default `#d9a184`. */
  skin?: string | number;
  /** Lips; default `#b4545c`. */
  lips?: string | number;
  /** Hair and brows; default `#3b2a20`. */
  hair?: string | number;
  /** Iris; default `#4f6f8f`. */
  iris?: string | number;
}

/** Options of {@link createHead}. */
export interface HeadOptions {
  /** Surface detail, dimensionless: 1 gives about 40 000 vertices; default 1. Values below 0.5 make the lips coarse. */
  detail?: number;
  /** Colours; defaults in {@link HeadColours}. */
  colours?: HeadColours;
  /** Seed of the idle animation's blink and gaze timing (any integer); default 1. */
  seed?: number;
}

function standard(color: string | number, roughness: number, extra: Partial<MeshStandardMaterial> = {}) {
  return Object.assign(new MeshStandardMaterial({ color: new Color(color), roughness, metalness: 0 }), extra);
}

function skinPart(material: Material, detail: number): Part {
  const mouthHoleHalfWidth = MOUTH_HALF_WIDTH * 0.97;
  const mouthHoleHalfHeight = 0.018;
  const inMouthHole = (p: Vec3) =>
    // A blunt-ended (superelliptic) slit, so no thin skin spikes remain at the corners to stretch when the jaw opens.
    p[2] > 0.2 && (p[0] / mouthHoleHalfWidth) ** 4 + ((p[1] - MOUTH_Y) / mouthHoleHalfHeight) ** 2 < 1;
  const { points, index } = grid(
    Math.round(200 * detail),
    Math.round(150 * detail),
    (u, v) => {
      const theta = Math.PI * (2 * u + 1); // seam at the back, out of sight
      const phi = v * Math.PI;
      return skullPoint(Math.sin(theta) * Math.sin(phi), Math.cos(phi), Math.cos(theta) * Math.sin(phi));
    },
    (a, b, c) => {
      const centroid: Vec3 = [(a[0] + b[0] + c[0]) / 3, (a[1] + b[1] + c[1]) / 3, (a[2] + b[2] + c[2]) / 3];
      return !inMouthHole(centroid);
    },
  );
  const jaw = points.map((p) => skinJawWeight(p[0], p[1], p[2]));
  // Skin beyond the lips follows the lips' outer edge, fading out over a few centimetres; skin
  // under the lips (hidden) is stretched between their inner and outer edges so it never covers them.
  const follow = points.map((p) => {
    const rx = Math.max(0, Math.abs(p[0]) - MOUTH_HALF_WIDTH * 0.9);
    const ry = Math.max(0, Math.abs(p[1] - MOUTH_Y) - 0.06);
    return Math.exp(-(rx * rx + ry * ry) / 0.13 ** 2) * smoothstep(0.25, 0.55, p[2]);
  });
  const sOf = (p: Vec3) => Math.max(-1, Math.min(1, p[0] / MOUTH_HALF_WIDTH));
  const restUpper = points.map((p) => lipSection(true, sOf(p), REST));
  const restLower = points.map((p) => lipSection(false, sOf(p), REST));
  /** Vertical shift of skin at height `h` above the mouth line (upper lip; mirrored for the lower). */
  const verticalShift = (h: number, inner0: number, edge0: number, inner: number, edge: number, weight: number) => {
    if (h >= edge0) return (edge - edge0) * weight;
    const t = Math.max(0, (h - inner0) / (edge0 - inner0));
    return ((inner - inner0) * (1 - t) + (edge - edge0) * t) * weight;
  };
  return {
    name: 'skin',
    material,
    index,
    positions(P) {
      const out = new Float32Array(points.length * 3);
      points.forEach((rest, i) => {
        const p: Vec3 = [rest[0], rest[1], rest[2]];
        const weight = follow[i] as number;
        if (weight > 1e-3) {
          const s = sOf(rest);
          const h = rest[1] - MOUTH_Y;
          if (h >= 0) {
            const lip = lipSection(true, s, P);
            const lip0 = restUpper[i] as LipSection;
            p[0] += (lip.x - lip0.x) * weight;
            p[1] += verticalShift(
              h,
              lip0.cy - lip0.rv - MOUTH_Y,
              lip0.cy + lip0.rv - MOUTH_Y,
              lip.cy - lip.rv - MOUTH_Y,
              lip.cy + lip.rv - MOUTH_Y,
              weight,
            );
            p[2] += (lip.cz - lip0.cz) * weight;
          } else {
            const lip = lipSection(false, s, P);
            const lip0 = restLower[i] as LipSection;
            p[0] += (lip.x - lip0.x) * weight;
            p[1] -= verticalShift(
              -h,
              MOUTH_Y - lip0.cy - lip0.rv,
              MOUTH_Y - lip0.cy + lip0.rv,
              MOUTH_Y - lip.cy - lip.rv,
              MOUTH_Y - lip.cy + lip.rv,
              weight,
            );
            p[2] += (lip.cz - lip0.cz) * weight;
          }
        }
        rotateJaw(p, P.jaw * (jaw[i] as number));
        out.set(p, i * 3);
      });
      return out;
    },
  };
}

function lipsPart(material: Material, detail: number): Part {
  const uSegments = Math.round(72 * detail);
  const tSegments = Math.round(28 * detail);
  const pieces = [true, false].map((upper) => {
    const { index, uv } = grid(uSegments, tSegments, () => [0, 0, 0]);
    return { upper, uv, index };
  });
  const vertexCount = (uSegments + 1) * (tSegments + 1);
  const index = [...(pieces[0]?.index ?? []), ...(pieces[1]?.index ?? []).map((i) => i + vertexCount)];
  return {
    name: 'lips',
    material,
    index,
    positions(P) {
      const out = new Float32Array(vertexCount * 2 * 3);
      let offset = 0;
      for (const piece of pieces) {
        for (const [u, v] of piece.uv) {
          const s = -1 + 2 * u;
          const t = -v * Math.PI * 2;
          const section = lipSection(piece.upper, s, P);
          const top = piece.upper ? Math.max(0, Math.sin(t)) : 0;
          // The cupid's bow: a dip at the middle of the upper lip's border between two peaks.
          const bow =
            top * (0.007 * Math.exp(-(((Math.abs(s) - 0.16) / 0.1) ** 2)) - 0.006 * Math.exp(-((s / 0.07) ** 2)));
          const p: Vec3 = [
            section.x,
            section.cy + section.rv * Math.sin(t) + bow,
            section.cz + section.rz * Math.cos(t),
          ];
          if (!piece.upper) rotateJaw(p, P.jaw * lowerLipJawShare(s, MOUTH_Y));
          out.set(p, offset);
          offset += 3;
        }
      }
      return out;
    },
  };
}

function teethPart(material: Material): Part {
  const pieces: { points: Vec3[]; index: number[] }[] = [];
  const frontZ = restLipZ(0) - 0.045;
  for (const upper of [true, false]) {
    const count = 10;
    const radius = upper ? 0.17 : 0.155;
    const centreZ = frontZ - radius - (upper ? 0 : 0.008);
    for (let tooth = 0; tooth < count; tooth++) {
      const angle = ((tooth + 0.5) / count - 0.5) * 1.9;
      const front = Math.abs(angle) < 0.4;
      const halfWidth = front ? 0.021 : 0.018;
      const height = (upper ? 0.072 : 0.05) - Math.abs(angle) * 0.01;
      const top = upper ? MOUTH_Y + 0.074 : MOUTH_Y - 0.004;
      const bottom = upper ? MOUTH_Y + 0.074 - height : MOUTH_Y - 0.004 - height;
      const cx = Math.sin(angle) * radius;
      const cz = centreZ + Math.cos(angle) * radius;
      // A rounded box (superellipsoid) per tooth, turned to face out of the arch.
      const piece = grid(12, 8, (u, v) => {
        const theta = u * Math.PI * 2;
        const phi = v * Math.PI;
        const sign = (value: number, power: number) => Math.sign(value) * Math.abs(value) ** power;
        const lx = halfWidth * sign(Math.sin(theta), 0.4) * sign(Math.sin(phi), 0.4);
        const lz = 0.014 * sign(Math.cos(theta), 0.4) * sign(Math.sin(phi), 0.4);
        const ly = (top + bottom) / 2 + ((top - bottom) / 2) * sign(Math.cos(phi), 0.4);
        return [cx + lx * Math.cos(angle) + lz * Math.sin(angle), ly, cz - lx * Math.sin(angle) + lz * Math.cos(angle)];
      });
      pieces.push({ points: piece.points, index: piece.index });
    }
  }
  const { points, index } = merge(pieces);
  return jawPart('teeth', material, points, index, (p) => (p[1] < MOUTH_Y ? 1 : 0));
}

function lipsZ(): number {
  return restLipZ(0);
}

function tonguePart(material: Material): Part {
  const { points, index } = ellipsoidPoints([0, MOUTH_Y - 0.07, lipsZ() - 0.25], [0.11, 0.04, 0.15], 32);
  return jawPart('tongue', material, points, index, () => 1);
}

/**
 * The dark inside of the mouth: a large shell drawn from inside only (back faces), kept still so it
 * cannot tear when the jaw moves. Where it reaches past the skin only its culled near side does,
 * so it shows through the open lips and nowhere else.
 */
function mouthInteriorPoints(): { points: Vec3[]; index: number[] } {
  return ellipsoidPoints([0, MOUTH_Y - 0.06, lipsZ() - 0.34], [0.31, 0.2, 0.27], 48);
}

function staticMesh(name: string, material: Material, points: Vec3[], index: number[]): Mesh {
  const geometry = new BufferGeometry();
  const positions = new Float32Array(points.length * 3);
  points.forEach((p, i) => positions.set(p, i * 3));
  geometry.setAttribute('position', new BufferAttribute(positions, 3));
  geometry.setAttribute('normal', new BufferAttribute(vertexNormals(positions, index), 3));
  geometry.setIndex(index);
  const mesh = new Mesh(geometry, material);
  mesh.name = name;
  return mesh;
}

/** Area-weighted vertex normals of an indexed triangle mesh (what three's computeVertexNormals gives, on plain arrays). */
function vertexNormals(positions: Float32Array, index: readonly number[]): Float32Array {
  const normals = new Float32Array(positions.length);
  for (let i = 0; i < index.length; i += 3) {
    const a = (index[i] as number) * 3;
    const b = (index[i + 1] as number) * 3;
    const c = (index[i + 2] as number) * 3;
    const abx = (positions[b] as number) - (positions[a] as number);
    const aby = (positions[b + 1] as number) - (positions[a + 1] as number);
    const abz = (positions[b + 2] as number) - (positions[a + 2] as number);
    const acx = (positions[c] as number) - (positions[a] as number);
    const acy = (positions[c + 1] as number) - (positions[a + 1] as number);
    const acz = (positions[c + 2] as number) - (positions[a + 2] as number);
    const nx = aby * acz - abz * acy;
    const ny = abz * acx - abx * acz;
    const nz = abx * acy - aby * acx;
    for (const corner of [a, b, c]) {
      normals[corner] = (normals[corner] as number) + nx;
      normals[corner + 1] = (normals[corner + 1] as number) + ny;
      normals[corner + 2] = (normals[corner + 2] as number) + nz;
    }
  }
  for (let i = 0; i < normals.length; i += 3) {
    const length = Math.hypot(normals[i] as number, normals[i + 1] as number, normals[i + 2] as number) || 1;
    normals[i] = (normals[i] as number) / length;
    normals[i + 1] = (normals[i + 1] as number) / length;
    normals[i + 2] = (normals[i + 2] as number) / length;
  }
  return normals;
}

/** Copies the listed vertices of an xyz array into a new compact array. */
function gather(values: Float32Array, vertices: readonly number[]): Float32Array {
  const out = new Float32Array(vertices.length * 3);
  vertices.forEach((vertex, i) => out.set(values.subarray(vertex * 3, vertex * 3 + 3), i * 3));
  return out;
}

/**
 * Builds the meshes of one part: a mesh with the mouth morph targets over the triangles that
 * move in some target, and (when any triangle never moves) a plain mesh for the rest. Most of
 * the skull never moves; keeping it out of the morphed mesh spares the vertex shader most of
 * its per-target work. Normals come from the whole part, so the two meshes meet without a seam.
 */
function morphMeshes(part: Part): { morphed: Mesh; still: Mesh | null } {
  const rest = part.positions(REST);
  const restNormals = vertexNormals(rest, part.index);
  const positionDeltas: Float32Array[] = [];
  const normalDeltas: Float32Array[] = [];
  const moving = new Uint8Array(rest.length / 3);
  for (const name of HEAD_MORPH_TARGET_NAMES) {
    const shaped = part.positions({ ...REST, ...HEAD_MORPH_TARGETS[name] });
    const normals = vertexNormals(shaped, part.index);
    for (let i = 0; i < rest.length; i++) {
      shaped[i] = (shaped[i] as number) - (rest[i] as number);
      normals[i] = (normals[i] as number) - (restNormals[i] as number);
      if (Math.abs(shaped[i] as number) > 1e-6 || Math.abs(normals[i] as number) > 1e-4) moving[(i / 3) | 0] = 1;
    }
    positionDeltas.push(shaped);
    normalDeltas.push(normals);
  }
  const build = (triangles: number[], withMorphs: boolean, name: string): Mesh => {
    const remap = new Map<number, number>();
    const vertices: number[] = [];
    const index = triangles.map((vertex) => {
      let local = remap.get(vertex);
      if (local === undefined) {
        local = vertices.length;
        remap.set(vertex, local);
        vertices.push(vertex);
      }
      return local;
    });
    const geometry = new BufferGeometry();
    geometry.setAttribute('position', new BufferAttribute(gather(rest, vertices), 3));
    geometry.setAttribute('normal', new BufferAttribute(gather(restNormals, vertices), 3));
    geometry.setIndex(index);
    if (withMorphs) {
      const attributes = (deltas: Float32Array[]) =>
        deltas.map((delta, target) => {
          const compact = new BufferAttribute(gather(delta, vertices), 3);
          compact.name = HEAD_MORPH_TARGET_NAMES[target] as string;
          return compact;
        });
      geometry.morphAttributes['position'] = attributes(positionDeltas);
      geometry.morphAttributes['normal'] = attributes(normalDeltas);
      geometry.morphTargetsRelative = true;
    }
    const mesh = new Mesh(geometry, part.material);
    mesh.name = name;
    if (withMorphs) mesh.updateMorphTargets();
    return mesh;
  };
  const movingTriangles: number[] = [];
  const stillTriangles: number[] = [];
  for (let i = 0; i < part.index.length; i += 3) {
    const corners = [part.index[i], part.index[i + 1], part.index[i + 2]] as [number, number, number];
    (corners.some((vertex) => moving[vertex]) ? movingTriangles : stillTriangles).push(...corners);
  }
  return {
    morphed: build(movingTriangles, true, part.name),
    still: stillTriangles.length ? build(stillTriangles, false, `${part.name}Still`) : null,
  };
}

/**
 * The built-in head. Add {@link LipSyncHead.root} to a scene, drive its mouth with a
 * `MorphTargetApplier` (the rig is detected as `paper`; `rig: 'arkit'` drives its ARKit aliases)
 * and call {@link LipSyncHead.update} once per rendered frame for the idle life.
 *
 * The idle life only moves the eyelids, the eyes and the whole head: it never writes a mouth
 * morph target, so it cannot fight the lip-sync.
 */
export class LipSyncHead {
  /** The head and neck; its origin is the centre of the skull, 1 unit ≈ 11 cm, facing +z. */
  readonly root: Group;
  /** The meshes that carry the mouth morph targets (skin, lips, teeth, tongue). */
  readonly morphMeshes: Mesh[];
  /** Whether {@link LipSyncHead.update} animates blinks, gaze and head motion; default true. */
  idle = true;

  private readonly pivot: Group;
  private readonly lids: Group[] = [];
  private readonly eyes: Group[] = [];
  private readonly motion: IdleMotion;
  private readonly materials: Material[] = [];

  /** @param options - Detail, colours and idle seed; see {@link HeadOptions}. */
  constructor(options: HeadOptions = {}) {
    const detail = options.detail ?? 1;
    if (!(detail >= 0.25 && detail <= 4)) {
      throw new Error(`lipsync-live: head detail must be between 0.25 and 4, got ${String(options.detail)}`);
    }
    const colours = options.colours ?? {};
    const skin = standard(colours.skin ?? '#d9a184', 0.62);
    const lips = standard(colours.lips ?? '#b4545c', 0.42);
    const hair = standard(colours.hair ?? '#3b2a20', 0.8);
    const teeth = standard('#f2eee4', 0.3);
    const tongue = standard('#a8464f', 0.5);
    const interior = standard('#140405', 1, { side: BackSide });
    const sclera = standard('#f4f1ec', 0.25);
    const iris = standard(colours.iris ?? '#4f6f8f', 0.35);
    const pupil = standard('#0b0b0d', 0.2);
    this.materials.push(skin, lips, hair, teeth, tongue, interior, sclera, iris, pupil);

    this.root = new Group();
    this.root.name = 'lipsync-live head';
    this.pivot = new Group();
    this.pivot.name = 'headPivot';
    this.pivot.position.set(0, -0.75, -0.12);
    this.root.add(this.pivot);
    const rig = { pivot: this.pivot, eyes: this.eyes, lids: this.lids };
    this.motion = new IdleMotion(rig, options.seed ?? 1, (amount) => this.setEyesClosed(amount));
    const head = new Group();
    head.position.set(0, 0.75, 0.12);
    this.pivot.add(head);

    this.morphMeshes = [skinPart(skin, detail), lipsPart(lips, detail), teethPart(teeth), tonguePart(tongue)].map(
      (part) => {
        const { morphed, still } = morphMeshes(part);
        head.add(morphed);
        if (still) head.add(still);
        return morphed;
      },
    );
    const inside = mouthInteriorPoints();
    head.add(staticMesh('mouthInterior', interior, inside.points, inside.index));

    head.add(this.buildHair(hair, detail));
    for (const side of [-1, 1]) {
      head.add(this.buildBrow(hair, side));
      head.add(this.buildEar(skin, side));
      head.add(this.buildEye(side, sclera, iris, pupil, skin, hair));
    }
    const neck = grid(48, 8, (u, v) => {
      const theta = Math.PI * (2 * u + 1); // seam at the back, out of sight
      const radius = 0.38 + 0.08 * v;
      return [radius * Math.sin(theta), -0.7 - 0.9 * v, -0.24 + radius * 0.95 * Math.cos(theta)];
    });
    this.root.add(staticMesh('neck', skin, neck.points, neck.index));
  }

  private buildHair(material: Material, detail: number): Mesh {
    // A cap over the skull whose lower edge (the hairline) is a smooth curve: high on the
    // forehead, above the ears at the sides, low at the nape. It thins to nothing at the edge.
    const { points, index } = grid(Math.round(160 * detail), Math.round(60 * detail), (u, v) => {
      const theta = Math.PI * (2 * u + 1); // seam at the back, out of sight
      const back = (1 - Math.cos(theta)) / 2;
      const hairline = 0.92 + 1.08 * back ** 1.4 + 0.05 * Math.cos(theta * 6) * (1 - back);
      const phi = v * hairline;
      const dy = Math.cos(phi);
      const p = skullPoint(Math.sin(theta) * Math.sin(phi), dy, Math.cos(theta) * Math.sin(phi));
      const length = Math.hypot(p[0], p[1], p[2]);
      const thickness = (0.03 + 0.07 * smoothstep(0.2, 1, dy)) * smoothstep(1, 0.75, v) + 0.004;
      return [p[0] * (1 + thickness / length), p[1] * (1 + thickness / length), p[2] * (1 + thickness / length)];
    });
    return staticMesh('hair', material, points, index);
  }

  private buildBrow(material: Material, side: number): Mesh {
    const { points, index } = grid(40, 12, (u, v) => {
      const x = side * (0.12 + 0.25 * u);
      const arch = 0.03 * Math.sin(Math.PI * Math.min(1, u * 1.3));
      const y = 0.31 + arch - 0.03 * u * u;
      const thickness = 0.022 * (1 - 0.55 * u) + 0.006;
      const angle = v * Math.PI * 2;
      const z = frontSurfaceZ(x, y) + 0.004;
      return [x, y + thickness * Math.sin(angle), z + 0.012 * Math.cos(angle)];
    });
    // Mirroring the curve for the left brow flips its winding; swap two corners of each triangle back.
    const wound = side > 0 ? index.map((_, i, all) => all[i - (i % 3) + (2 - (i % 3))] as number) : index;
    return staticMesh(side > 0 ? 'browLeft' : 'browRight', material, points, wound);
  }

  private buildEar(material: Material, side: number): Mesh {
    const { points, index } = ellipsoidPoints([side * 0.72, 0.06, -0.08], [0.07, 0.17, 0.11], 24);
    return staticMesh(side > 0 ? 'earLeft' : 'earRight', material, points, index);
  }

  private buildEye(
    side: number,
    sclera: Material,
    iris: Material,
    pupil: Material,
    skin: Material,
    lashes: Material,
  ): Group {
    const eye = new Group();
    eye.name = side > 0 ? 'eyeLeft' : 'eyeRight';
    const surface = frontSurfaceZ(side * EYE_X, EYE_Y);
    // The eyeball pokes through the skin of the socket; the depth test draws their meeting as a smooth outline.
    eye.position.set(side * EYE_X, EYE_Y, surface - EYE_RADIUS + 0.034);
    const ball = new Group();
    const cap = (radius: number, angle: number, material: Material, name: string) => {
      const { points, index } = grid(32, 10, (u, v) => {
        const theta = u * Math.PI * 2;
        const phi = v * angle;
        return [
          radius * Math.sin(theta) * Math.sin(phi),
          radius * Math.cos(theta) * Math.sin(phi),
          radius * Math.cos(phi),
        ];
      });
      return staticMesh(
        name,
        material,
        points,
        index.map((_, i, all) => all[i - (i % 3) + (2 - (i % 3))] as number),
      );
    };
    ball.add(cap(EYE_RADIUS, Math.PI, sclera, 'sclera'));
    ball.add(cap(EYE_RADIUS + 0.001, 0.43, iris, 'iris'));
    ball.add(cap(EYE_RADIUS + 0.002, 0.19, pupil, 'pupil'));
    eye.add(ball);
    this.eyes.push(ball);
    // The upper lid: a skin shell over the eyeball with a dark lash rim, rotated down to blink.
    const lid = new Group();
    const lidShell = grid(32, 12, (u, v) => {
      const theta = -Math.PI / 2 + u * Math.PI * 2;
      const phi = v * 1.45;
      const radius = EYE_RADIUS + 0.006;
      return [
        radius * Math.sin(phi) * Math.cos(theta),
        radius * Math.cos(phi),
        radius * Math.sin(phi) * Math.sin(theta),
      ];
    });
    const outward = lidShell.index.map((_, i, all) => all[i - (i % 3) + (2 - (i % 3))] as number);
    lid.add(staticMesh('eyelid', skin, lidShell.points, outward));
    const rim = grid(48, 6, (u, v) => {
      const theta = u * Math.PI * 2;
      const tube = v * Math.PI * 2;
      const radius = EYE_RADIUS + 0.006 + 0.008 * Math.cos(tube);
      const phi = 1.45 + 0.008 * Math.sin(tube) * 2;
      return [
        radius * Math.sin(phi) * Math.cos(theta),
        radius * Math.cos(phi),
        radius * Math.sin(phi) * Math.sin(theta),
      ];
    });
    lid.add(staticMesh('lashes', lashes, rim.points, rim.index));
    lid.rotation.x = LID_ANGLES.open;
    eye.add(lid);
    this.lids.push(lid);
    return eye;
  }

  /**
   * Sets how far both eyes are closed, 0 (open) to 1 (shut). The idle blink overrides it
   * while {@link LipSyncHead.idle} is true.
   */
  setEyesClosed(amount: number): void {
    setLidsClosed(this.lids, amount);
  }

  /**
   * Advances the idle life: blinks every 2–6 s, small gaze shifts, a slow sway of the head.
   *
   * @param deltaSeconds - Time since the previous call, in seconds (clamped to 0.1 s so a hidden tab does not jump).
   */
  update(deltaSeconds: number): void {
    if (this.idle) this.motion.update(deltaSeconds);
  }

  /** Frees every geometry and material of the head. */
  dispose(): void {
    this.root.traverse((node) => {
      if ((node as Mesh).isMesh) (node as Mesh).geometry.dispose();
    });
    for (const material of this.materials) material.dispose();
  }
}

/** Creates the built-in head; see {@link LipSyncHead}. */
export function createHead(options: HeadOptions = {}): LipSyncHead {
  return new LipSyncHead(options);
}

/**
 * A soft three-point light rig that suits the built-in head: sky/ground fill, a warm key from
 * the upper left and a cool rim from behind. Add the returned group to the scene.
 */
export function createHeadLights(): Group {
  const lights = new Group();
  lights.name = 'lipsync-live head lights';
  lights.add(new HemisphereLight(0xf2f5ff, 0x4a3a30, 1.1));
  const key = new DirectionalLight(0xfff1e0, 2.2);
  key.position.set(-2, 2.5, 4);
  const fill = new DirectionalLight(0xe0ecff, 0.7);
  fill.position.set(3, 0.5, 3);
  const rim = new DirectionalLight(0xdde8ff, 1.2);
  rim.position.set(0, 2, -4);
  lights.add(key, fill, rim);
  return lights;
}
