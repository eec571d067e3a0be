import { BufferAttribute, BufferGeometry, Mesh, type Material } from 'three';

/**
 * Parametric grids and plain meshes for the built-in head: the (u, v) grid every surface is made
 * of, ellipsoids, merging, and meshes with area-weighted normals.
 */

/** A point or vector, x y z, in head units. */
export type Vec3 = [number, number, number];

/** The smooth Hermite step from 0 at `edge0` to 1 at `edge1` (either order), as in GLSL. */
export function smoothstep(edge0: number, edge1: number, x: number): number {
  const t = Math.min(1, Math.max(0, (x - edge0) / (edge1 - edge0)));
  return t * t * (3 - 2 * t);
}

/** exp(−(dx/sx)² − (dy/sy)²): a Gaussian bump of height 1 at offset (dx, dy) with widths (sx, sy). */
export function gauss(dx: number, sx: number, dy: number, sy: number): number {
  return Math.exp(-((dx / sx) ** 2) - (dy / sy) ** 2);
}

/** A (u, v) grid of `uSegments` × `vSegments` quads; `keep` may drop a triangle by its rest corners. */
export function grid(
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

/** The same triangles wound the other way (two corners of each swapped), so they face the other side. */
export function reverseWinding(index: readonly number[]): number[] {
  return index.map((_, i, all) => all[i - (i % 3) + (2 - (i % 3))] as number);
}

/** An ellipsoid as a grid of `segments` × `segments / 2` quads, its seam at the back. */
export function ellipsoidPoints(
  centre: Readonly<Vec3>,
  radii: Readonly<Vec3>,
  segments: number,
): { points: Vec3[]; index: number[] } {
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

/** Concatenates pieces into one point list and index. */
export function merge(pieces: { points: Vec3[]; index: number[] }[]): { points: Vec3[]; index: number[] } {
  const points: Vec3[] = [];
  const index: number[] = [];
  for (const piece of pieces) {
    const offset = points.length;
    points.push(...piece.points);
    for (const i of piece.index) index.push(i + offset);
  }
  return { points, index };
}

/** A mesh with no morph targets from points and an index, with area-weighted normals. */
export function staticMesh(name: string, material: Material, points: Vec3[], index: number[]): Mesh {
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
export function vertexNormals(positions: Float32Array, index: readonly number[]): Float32Array {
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
