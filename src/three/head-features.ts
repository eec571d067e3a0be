import { Group, type Material, type Mesh } from 'three';
import { ellipsoidPoints, grid, reverseWinding, smoothstep, staticMesh } from './head-grid.js';
import { BROWS, EARS, EYES, FACE, HAIR, NECK } from './head-shapes.js';
import { frontSurfaceZ, skullPoint } from './head-skull.js';

/**
 * The parts of the built-in head that the mouth does not move: hair, brows, ears, eyes and the
 * neck. Each is a plain mesh (or a group of them for an eye) over a parametric grid.
 */

/** The hair cap; see {@link HAIR}. */
export function buildHair(material: Material, detail: number): Mesh {
  const H = HAIR;
  const { points, index } = grid(Math.round(H.segmentsU * detail), Math.round(H.segmentsV * detail), (u, v) => {
    const theta = Math.PI * (2 * u + 1); // seam at the back, out of sight
    const back = (1 - Math.cos(theta)) / 2;
    const hairline =
      H.hairlineFront + H.hairlineBack * back ** H.backPower + H.waveDepth * Math.cos(theta * H.waves) * (1 - back);
    const phi = v * hairline;
    const dy = Math.cos(phi);
    const p = skullPoint(Math.sin(theta) * Math.sin(phi), dy, Math.cos(theta) * Math.sin(phi));
    const length = Math.hypot(p[0], p[1], p[2]);
    const thickness =
      (H.thickness + H.crownThickness * smoothstep(H.crownFrom, H.crownTo, dy)) *
        smoothstep(H.edgeFadeFrom, H.edgeFadeTo, v) +
      H.minThickness;
    return [p[0] * (1 + thickness / length), p[1] * (1 + thickness / length), p[2] * (1 + thickness / length)];
  });
  return staticMesh('hair', material, points, index);
}

/** One brow, on the character's left for `side` 1, right for -1; see {@link BROWS}. */
export function buildBrow(material: Material, side: number): Mesh {
  const B = BROWS;
  const { points, index } = grid(B.segmentsU, B.segmentsV, (u, v) => {
    const x = side * (B.innerX + B.length * u);
    const arch = B.arch * Math.sin(Math.PI * Math.min(1, u * B.archSpan));
    const y = B.y + arch - B.droop * u * u;
    const thickness = B.halfThickness * (1 - B.taper * u) + B.minHalfThickness;
    const angle = v * Math.PI * 2;
    const z = frontSurfaceZ(x, y) + B.lift;
    return [x, y + thickness * Math.sin(angle), z + B.halfDepth * Math.cos(angle)];
  });
  // Mirroring the curve for the left brow flips its winding; swap two corners of each triangle back.
  const wound = side > 0 ? reverseWinding(index) : index;
  return staticMesh(side > 0 ? 'browLeft' : 'browRight', material, points, wound);
}

/** One ear, on the character's left for `side` 1, right for -1; see {@link EARS}. */
export function buildEar(material: Material, side: number): Mesh {
  const [x, y, z] = EARS.centre;
  const { points, index } = ellipsoidPoints([side * x, y, z], EARS.radii, EARS.segments);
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
  const E = EYES;
  const eye = new Group();
  eye.name = side > 0 ? 'eyeLeft' : 'eyeRight';
  const surface = frontSurfaceZ(side * FACE.eyeX, FACE.eyeY);
  // The eyeball pokes through the skin of the socket; the depth test draws their meeting as a smooth outline.
  eye.position.set(side * FACE.eyeX, FACE.eyeY, surface - E.radius + E.protrusion);
  const ball = new Group();
  const cap = (radius: number, angle: number, material: Material, name: string) => {
    const { points, index } = grid(E.capSegmentsU, E.capSegmentsV, (u, v) => {
      const theta = u * Math.PI * 2;
      const phi = v * angle;
      return [
        radius * Math.sin(theta) * Math.sin(phi),
        radius * Math.cos(theta) * Math.sin(phi),
        radius * Math.cos(phi),
      ];
    });
    return staticMesh(name, material, points, reverseWinding(index));
  };
  ball.add(cap(E.radius, Math.PI, sclera, 'sclera'));
  ball.add(cap(E.radius + E.irisLift, E.irisAngle, iris, 'iris'));
  ball.add(cap(E.radius + E.pupilLift, E.pupilAngle, pupil, 'pupil'));
  eye.add(ball);
  // The upper lid: a skin shell over the eyeball with a dark lash rim, rotated down to blink.
  const lid = new Group();
  const lidShell = grid(E.lidSegmentsU, E.lidSegmentsV, (u, v) => {
    const theta = -Math.PI / 2 + u * Math.PI * 2;
    const phi = v * E.lidAngle;
    const radius = E.radius + E.lidGap;
    return [radius * Math.sin(phi) * Math.cos(theta), radius * Math.cos(phi), radius * Math.sin(phi) * Math.sin(theta)];
  });
  lid.add(staticMesh('eyelid', skin, lidShell.points, reverseWinding(lidShell.index)));
  const rim = grid(E.lashSegmentsU, E.lashSegmentsV, (u, v) => {
    const theta = u * Math.PI * 2;
    const tube = v * Math.PI * 2;
    const radius = E.radius + E.lidGap + E.lashRadialHalfWidth * Math.cos(tube);
    const phi = E.lidAngle + E.lashAngularHalfWidth * Math.sin(tube);
    return [radius * Math.sin(phi) * Math.cos(theta), radius * Math.cos(phi), radius * Math.sin(phi) * Math.sin(theta)];
  });
  lid.add(staticMesh('lashes', lashes, rim.points, rim.index));
  lid.rotation.x = E.lidOpenAngle;
  eye.add(lid);
  return { eye, ball, lid };
}

/** The neck, below the head (it does not sway); see {@link NECK}. */
export function buildNeck(material: Material): Mesh {
  const neck = grid(NECK.segmentsU, NECK.segmentsV, (u, v) => {
    const theta = Math.PI * (2 * u + 1); // seam at the back, out of sight
    const radius = NECK.radius + NECK.flare * v;
    return [radius * Math.sin(theta), NECK.top - NECK.length * v, NECK.z + radius * NECK.depth * Math.cos(theta)];
  });
  return staticMesh('neck', material, neck.points, neck.index);
}
