import type { Material, Mesh } from 'three';
import { ellipsoidPoints, grid, merge, smoothstep, staticMesh, type Vec3 } from './head-grid.js';
import type { Part } from './head-morphs.js';
import {
  FACE,
  LIPS,
  MOUTH_INTERIOR,
  REST,
  SKIN,
  TEETH,
  TONGUE,
  type MouthEllipsoid,
  type MouthParameters,
} from './head-shapes.js';
import { frontSurfaceZ, lowerLipJawShare, rotateJaw, skinJawWeight, skullPoint } from './head-skull.js';

/**
 * The parts of the built-in head that the mouth moves: the skin (with the mouth slit, following
 * the lips), the lips (two tubes over a cross-section), the teeth, the tongue, and the still mouth
 * interior.
 */

/** One lip's cross-section (an ellipse in the y–z plane) at one position along the mouth, in head units. */
export interface LipSection {
  /** Its x. */
  x: number;
  /** The centre's y. */
  cy: number;
  /** The centre's z. */
  cz: number;
  /** The vertical half-axis (half the lip's height). */
  rv: number;
  /** The depth half-axis. */
  rz: number;
}

const lipRestZ: number[] = [];
/** The z of the lips' centre line at rest at `s` ∈ [-1, 1] (the character's right to left): just behind the skin surface. */
export function restLipZ(s: number): number {
  const samples = LIPS.restSamples;
  if (lipRestZ.length === 0) {
    for (let i = 0; i <= samples; i++) {
      const sample = -1 + (2 * i) / samples;
      lipRestZ.push(frontSurfaceZ(FACE.mouthHalfWidth * sample, FACE.mouthY) - LIPS.restInset);
    }
  }
  const position = ((s + 1) / 2) * samples;
  const i = Math.min(samples - 1, Math.floor(position));
  const t = position - i;
  return (lipRestZ[i] as number) * (1 - t) + (lipRestZ[i + 1] as number) * t;
}

/** The upper or lower lip's cross-section at `s` ∈ [-1, 1] (the character's right to left) for parameters `P`. */
export function lipSection(upper: boolean, s: number, P: MouthParameters): LipSection {
  const L = LIPS;
  const left = smoothstep(-L.sideBlend, L.sideBlend, s);
  const right = 1 - left;
  const press = P.pressLeft * left + P.pressRight * right;
  const stretch = P.stretchLeft * left + P.stretchRight * right;
  const roll = upper ? P.rollUpper : P.rollLower;
  // Pursing gathers the lips at the corners, so their sections stay thick there and close into a ring.
  const gathered = L.gatherPucker * P.pucker + L.gatherFunnel * P.funnel;
  const body = Math.sqrt(Math.max(0, 1 - s * s)) * (1 - gathered) + gathered * (1 - L.gatherCornerThinning * s * s);
  const centre = 1 - s * s;
  const flat = 1 - s ** 4;
  const x =
    FACE.mouthHalfWidth * s * (1 - L.narrowPucker * P.pucker - L.narrowFunnel * P.funnel + L.widenPress * press) +
    L.stretchOut * stretch * s * Math.abs(s);
  const cz =
    restLipZ(s) +
    L.forwardPucker * P.pucker * (1 - L.forwardPuckerCorners * s * s) +
    L.forwardFunnel * P.funnel * (1 - L.forwardFunnelCorners * s * s) -
    L.backPress * press -
    L.backRoll * roll -
    L.backStretch * stretch * s * s;
  const size = upper ? L.upper : L.lower;
  const rvBase = size.halfHeight * body + L.cornerHalfAxis;
  const rzBase = size.halfDepth * body + L.cornerHalfAxis;
  const rv =
    rvBase *
    (1 + L.thickenPucker * P.pucker + L.thickenFunnel * P.funnel) *
    (1 - L.thinPress * press) *
    (1 - L.thinRoll * roll);
  const rz = rzBase * (1 + L.deepenPucker * P.pucker + L.deepenFunnel * P.funnel) * (1 - L.shallowPress * press);
  let cy: number;
  if (upper) {
    const gap = L.gapFunnel * P.funnel * centre + L.gapRaise * (P.upperUpLeft * left + P.upperUpRight * right) * flat;
    cy = FACE.mouthY + L.centreOffset * rv + gap - size.close * P.close * flat;
  } else {
    const gap =
      L.gapFunnel * P.funnel * centre + L.gapRaise * (P.lowerDownLeft * left + P.lowerDownRight * right) * flat;
    cy = FACE.mouthY - L.centreOffset * rv - gap + size.close * P.close * flat;
  }
  return { x, cy, cz, rv, rz };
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

/** The skin: the skull grid with a mouth slit, near the mouth following the lips' edges, below the seam the jaw. */
export function skinPart(material: Material, detail: number): Part {
  const mouthHoleHalfWidth = FACE.mouthHalfWidth * SKIN.slitHalfWidth;
  const mouthHoleHalfHeight = SKIN.slitHalfHeight;
  const inMouthHole = (p: Vec3) =>
    // A blunt-ended (superelliptic) slit, so no thin skin spikes remain at the corners to stretch when the jaw opens.
    p[2] > SKIN.slitMinZ &&
    (p[0] / mouthHoleHalfWidth) ** SKIN.slitPower + ((p[1] - FACE.mouthY) / mouthHoleHalfHeight) ** 2 < 1;
  const { points, index } = grid(
    Math.round(SKIN.segmentsU * detail),
    Math.round(SKIN.segmentsV * detail),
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
    const rx = Math.max(0, Math.abs(p[0]) - FACE.mouthHalfWidth * SKIN.followX);
    const ry = Math.max(0, Math.abs(p[1] - FACE.mouthY) - SKIN.followY);
    return (
      Math.exp(-(rx * rx + ry * ry) / SKIN.followFade ** 2) * smoothstep(SKIN.followDepthFrom, SKIN.followDepthTo, p[2])
    );
  });
  const sOf = (p: Vec3) => Math.max(-1, Math.min(1, p[0] / FACE.mouthHalfWidth));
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
          const h = rest[1] - FACE.mouthY;
          if (h >= 0) {
            const lip = lipSection(true, s, P);
            const lip0 = restUpper[i] as LipSection;
            p[0] += (lip.x - lip0.x) * weight;
            p[1] += verticalShift(
              h,
              lip0.cy - lip0.rv - FACE.mouthY,
              lip0.cy + lip0.rv - FACE.mouthY,
              lip.cy - lip.rv - FACE.mouthY,
              lip.cy + lip.rv - FACE.mouthY,
              weight,
            );
            p[2] += (lip.cz - lip0.cz) * weight;
          } else {
            const lip = lipSection(false, s, P);
            const lip0 = restLower[i] as LipSection;
            p[0] += (lip.x - lip0.x) * weight;
            p[1] -= verticalShift(
              -h,
              FACE.mouthY - lip0.cy - lip0.rv,
              FACE.mouthY - lip0.cy + lip0.rv,
              FACE.mouthY - lip.cy - lip.rv,
              FACE.mouthY - lip.cy + lip.rv,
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

/** The lips: two tubes (upper, lower) swept over {@link lipSection}, the upper with a cupid's bow. */
export function lipsPart(material: Material, detail: number): Part {
  const uSegments = Math.round(LIPS.segmentsAlong * detail);
  const tSegments = Math.round(LIPS.segmentsAround * detail);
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
            top *
            (LIPS.bowPeak * Math.exp(-(((Math.abs(s) - LIPS.bowPeakAt) / LIPS.bowPeakWidth) ** 2)) -
              LIPS.bowDip * Math.exp(-((s / LIPS.bowDipWidth) ** 2)));
          const p: Vec3 = [
            section.x,
            section.cy + section.rv * Math.sin(t) + bow,
            section.cz + section.rz * Math.cos(t),
          ];
          if (!piece.upper) rotateJaw(p, P.jaw * lowerLipJawShare(s, FACE.mouthY));
          out.set(p, offset);
          offset += 3;
        }
      }
      return out;
    },
  };
}

/** The teeth: rounded boxes on an upper and a lower arch behind the lips; the lower row follows the jaw. */
export function teethPart(material: Material): Part {
  const pieces: { points: Vec3[]; index: number[] }[] = [];
  const frontZ = restLipZ(0) - TEETH.behindLips;
  const power = TEETH.roundness;
  for (const arch of [TEETH.upper, TEETH.lower]) {
    const count = TEETH.count;
    const radius = arch.radius;
    const centreZ = frontZ - radius - arch.setBack;
    for (let tooth = 0; tooth < count; tooth++) {
      const angle = ((tooth + 0.5) / count - 0.5) * TEETH.spread;
      const front = Math.abs(angle) < TEETH.frontWithin;
      const halfWidth = front ? TEETH.frontHalfWidth : TEETH.sideHalfWidth;
      const height = arch.height - Math.abs(angle) * TEETH.shorterPerRadian;
      const top = FACE.mouthY + arch.top;
      const bottom = top - height;
      const cx = Math.sin(angle) * radius;
      const cz = centreZ + Math.cos(angle) * radius;
      // A rounded box (superellipsoid) per tooth, turned to face out of the arch.
      const piece = grid(TEETH.segmentsU, TEETH.segmentsV, (u, v) => {
        const theta = u * Math.PI * 2;
        const phi = v * Math.PI;
        const sign = (value: number) => Math.sign(value) * Math.abs(value) ** power;
        const lx = halfWidth * sign(Math.sin(theta)) * sign(Math.sin(phi));
        const lz = TEETH.halfDepth * sign(Math.cos(theta)) * sign(Math.sin(phi));
        const ly = (top + bottom) / 2 + ((top - bottom) / 2) * sign(Math.cos(phi));
        return [cx + lx * Math.cos(angle) + lz * Math.sin(angle), ly, cz - lx * Math.sin(angle) + lz * Math.cos(angle)];
      });
      pieces.push({ points: piece.points, index: piece.index });
    }
  }
  const { points, index } = merge(pieces);
  return jawPart('teeth', material, points, index, (p) => (p[1] < FACE.mouthY ? 1 : 0));
}

/** The z of the lips' centre line at the middle of the mouth, at rest. */
export function lipsZ(): number {
  return restLipZ(0);
}

/** An ellipsoid of {@link TONGUE} or {@link MOUTH_INTERIOR}'s kind, placed behind the lips. */
function mouthEllipsoid(shape: MouthEllipsoid): { points: Vec3[]; index: number[] } {
  const centre: Vec3 = [0, FACE.mouthY - shape.below, lipsZ() - shape.behind];
  return ellipsoidPoints(centre, shape.radii, shape.segments);
}

/** The tongue: an ellipsoid on the floor of the mouth that follows the jaw. */
export function tonguePart(material: Material): Part {
  const { points, index } = mouthEllipsoid(TONGUE);
  return jawPart('tongue', material, points, index, () => 1);
}

/**
 * The dark inside of the mouth: a large shell drawn from inside only (back faces), kept still so it
 * cannot tear when the jaw moves. Where it reaches past the skin only its culled near side does,
 * so it shows through the open lips and nowhere else.
 */
export function buildMouthInterior(material: Material): Mesh {
  const { points, index } = mouthEllipsoid(MOUTH_INTERIOR);
  return staticMesh('mouthInterior', material, points, index);
}
