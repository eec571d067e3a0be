import { gauss, smoothstep, type Vec3 } from './head-grid.js';
import { EYE_X, EYE_Y, HINGE_Y, HINGE_Z, MOUTH_HALF_WIDTH, MOUTH_Y } from './head-shapes.js';

/**
 * The built-in head's skull surface (a deformed sphere with the facial relief) and its jaw: the
 * hinge rotation and how much each skin point follows the jaw.
 */

/** Height of the facial features above the base skull at face coordinates (x, y), in head units. */
export function featureRelief(x: number, y: number): number {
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
export function skullPoint(dx: number, dy: number, dz: number): Vec3 {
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
export function frontSurfaceZ(x: number, y: number): number {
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
export function rotateJaw(point: Vec3, angle: number): void {
  if (angle === 0) return;
  const y = point[1] - HINGE_Y;
  const z = point[2] - HINGE_Z;
  const cos = Math.cos(angle);
  const sin = Math.sin(angle);
  point[1] = HINGE_Y + y * cos - z * sin;
  point[2] = HINGE_Z + y * sin + z * cos;
}

/** How much a skin point at rest follows the jaw: 1 on the chin, 0 on the skull, a seam at the mouth line. */
export function skinJawWeight(x: number, y: number, z: number): number {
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
export function lowerLipJawShare(s: number, y: number): number {
  return 1 - 0.65 * Math.min(1, s * s) ** 2 * Math.exp(-(((y - MOUTH_Y) / 0.12) ** 2));
}
