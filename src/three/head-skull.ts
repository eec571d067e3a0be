import { gauss, smoothstep, type Vec3 } from './head-grid.js';
import { FACE, JAW, NOSE, RELIEF_BUMPS, SKULL } from './head-shapes.js';

/**
 * The built-in head's skull surface (a deformed sphere with the facial relief) and its jaw: the
 * hinge rotation and how much each skin point follows the jaw.
 */

/** The nose ridge's relief at (x, y); see {@link NOSE}. */
function noseRidge(x: number, y: number): number {
  const along = Math.min(1, Math.max(0, (NOSE.rootY - y) / NOSE.length));
  const noseWidth = NOSE.halfWidth + NOSE.widening * along;
  let ridge: number;
  if (y > NOSE.rootY) ridge = NOSE.rootHeight * Math.exp(-(((y - NOSE.rootY) / NOSE.rootFade) ** 2));
  else if (y > NOSE.tipY) ridge = NOSE.rootHeight + NOSE.rise * along ** NOSE.risePower;
  else ridge = NOSE.tipHeight * Math.exp(-(((y - NOSE.tipY) / NOSE.tipFade) ** 2));
  return ridge * Math.exp(-((x / noseWidth) ** 2));
}

/** Height of the facial features above the base skull at face coordinates (x, y), in head units. */
export function featureRelief(x: number, y: number): number {
  const ax = Math.abs(x);
  let relief = noseRidge(x, y);
  for (const bump of RELIEF_BUMPS) {
    const dx = (bump.sides === 2 ? ax : x) - bump.x;
    const dy = y - bump.y;
    relief +=
      bump.shape === 'gauss'
        ? bump.height * gauss(dx, bump.sx, dy, bump.sy)
        : bump.height * Math.exp(-((dy / bump.sy) ** 2)) * Math.exp(-((dx / bump.sx) ** 4));
  }
  return relief;
}

/** The skin surface point in the unit-sphere direction (dx, dy, dz). */
export function skullPoint(dx: number, dy: number, dz: number): Vec3 {
  const lower = smoothstep(SKULL.taperFrom, SKULL.taperTo, dy);
  let x = SKULL.radiusX * dx * (1 - SKULL.taperX * lower);
  const y = SKULL.radiusY * dy;
  let z = SKULL.radiusZ * dz * (1 - SKULL.taperZ * lower);
  if (dz > 0) z -= SKULL.faceFlattening * dz ** 3;
  const front = smoothstep(SKULL.reliefFrom, SKULL.reliefTo, dz);
  const relief = front * featureRelief(x, y);
  const length = Math.hypot(x, y, z);
  x += (x / length) * relief;
  z += (z / length) * relief;
  return [x, y + (y / length) * relief, z];
}

// The search of frontSurfaceZ: iterations, the step's divisor in x (about the skull's x radius), and the largest
// direction radius it may reach (just inside the unit circle, so the direction keeps a z component).
const SEARCH_ITERATIONS = 40;
const SEARCH_STEP_X = 0.8;
const SEARCH_MAX_RADIUS = 0.999;

/** The z of the front skin surface at face coordinates (x, y), by fixed-point search over directions. */
export function frontSurfaceZ(x: number, y: number): number {
  let dx = x / SKULL.radiusX;
  let dy = y;
  for (let iteration = 0; iteration < SEARCH_ITERATIONS; iteration++) {
    const dz = Math.sqrt(Math.max(1e-6, 1 - dx * dx - dy * dy));
    const point = skullPoint(dx, dy, dz);
    dx += (x - point[0]) / SEARCH_STEP_X;
    dy += y - point[1];
    const norm = Math.hypot(dx, dy);
    if (norm > SEARCH_MAX_RADIUS) {
      dx *= SEARCH_MAX_RADIUS / norm;
      dy *= SEARCH_MAX_RADIUS / norm;
    }
  }
  return skullPoint(dx, dy, Math.sqrt(Math.max(1e-6, 1 - dx * dx - dy * dy)))[2];
}

/** Rotates `point` about the jaw hinge (an x axis) by `angle` radians, in place. */
export function rotateJaw(point: Vec3, angle: number): void {
  if (angle === 0) return;
  const y = point[1] - JAW.hingeY;
  const z = point[2] - JAW.hingeZ;
  const cos = Math.cos(angle);
  const sin = Math.sin(angle);
  point[1] = JAW.hingeY + y * cos - z * sin;
  point[2] = JAW.hingeZ + y * sin + z * cos;
}

/** How much a skin point at rest follows the jaw: 1 on the chin, 0 on the skull, a seam at the mouth line. */
export function skinJawWeight(x: number, y: number, z: number): number {
  const halfWidth = FACE.mouthHalfWidth;
  const beyond = Math.max(0, Math.abs(x) - halfWidth * JAW.seamStart);
  const seam = FACE.mouthY + JAW.seamRise * beyond;
  const width =
    JAW.seamSoftness +
    JAW.cornerSoftness * smoothstep(halfWidth * JAW.cornerFrom, halfWidth, Math.abs(x)) +
    JAW.seamWidening * beyond;
  return (
    smoothstep(seam + width, seam - width, y) *
    smoothstep(JAW.depthFrom, JAW.depthTo, z) *
    lowerLipJawShare(x / halfWidth, y)
  );
}

/**
 * The lower lip's corners follow the jaw less than its middle, so an open mouth narrows to its
 * corners as a real one does instead of opening as a box.
 */
export function lowerLipJawShare(s: number, y: number): number {
  return 1 - JAW.cornerLag * Math.min(1, s * s) ** 2 * Math.exp(-(((y - FACE.mouthY) / JAW.cornerLagHeight) ** 2));
}
