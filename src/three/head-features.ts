import { Group, type Material, type Mesh } from 'three';
import { ellipsoidPoints, grid, smoothstep, staticMesh } from './head-grid.js';
import { LID_ANGLES } from './head-idle.js';
import { EYE_RADIUS, EYE_X, EYE_Y } from './head-shapes.js';
import { frontSurfaceZ, skullPoint } from './head-skull.js';

/**
 * The parts of the built-in head that the mouth does not move: hair, brows, ears, eyes and the
 * neck. Each is a plain mesh (or a group of them for an eye) over a parametric grid.
 */

/** The hair cap. */
export function buildHair(material: Material, detail: number): Mesh {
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

/** One brow, on the character's left for `side` 1, right for -1. */
export function buildBrow(material: Material, side: number): Mesh {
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

/** One ear, on the character's left for `side` 1, right for -1. */
export function buildEar(material: Material, side: number): Mesh {
  const { points, index } = ellipsoidPoints([side * 0.72, 0.06, -0.08], [0.07, 0.17, 0.11], 24);
  return staticMesh(side > 0 ? 'earLeft' : 'earRight', material, points, index);
}

/**
 * One eye, on the character's left for `side` 1, right for -1: the eyeball (sclera, iris and pupil caps, turned for
 * the gaze) and the upper lid (a skin shell with a lash rim, rotated to blink).
 */
export function buildEye(
  side: number,
  sclera: Material,
  iris: Material,
  pupil: Material,
  skin: Material,
  lashes: Material,
): { eye: Group; ball: Group; lid: Group } {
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
  // The upper lid: a skin shell over the eyeball with a dark lash rim, rotated down to blink.
  const lid = new Group();
  const lidShell = grid(32, 12, (u, v) => {
    const theta = -Math.PI / 2 + u * Math.PI * 2;
    const phi = v * 1.45;
    const radius = EYE_RADIUS + 0.006;
    return [radius * Math.sin(phi) * Math.cos(theta), radius * Math.cos(phi), radius * Math.sin(phi) * Math.sin(theta)];
  });
  const outward = lidShell.index.map((_, i, all) => all[i - (i % 3) + (2 - (i % 3))] as number);
  lid.add(staticMesh('eyelid', skin, lidShell.points, outward));
  const rim = grid(48, 6, (u, v) => {
    const theta = u * Math.PI * 2;
    const tube = v * Math.PI * 2;
    const radius = EYE_RADIUS + 0.006 + 0.008 * Math.cos(tube);
    const phi = 1.45 + 0.008 * Math.sin(tube) * 2;
    return [radius * Math.sin(phi) * Math.cos(theta), radius * Math.cos(phi), radius * Math.sin(phi) * Math.sin(theta)];
  });
  lid.add(staticMesh('lashes', lashes, rim.points, rim.index));
  lid.rotation.x = LID_ANGLES.open;
  eye.add(lid);
  return { eye, ball, lid };
}

/** The neck, below the head (it does not sway). */
export function buildNeck(material: Material): Mesh {
  const neck = grid(48, 8, (u, v) => {
    const theta = Math.PI * (2 * u + 1); // seam at the back, out of sight
    const radius = 0.38 + 0.08 * v;
    return [radius * Math.sin(theta), -0.7 - 0.9 * v, -0.24 + radius * 0.95 * Math.cos(theta)];
  });
  return staticMesh('neck', material, neck.points, neck.index);
}
