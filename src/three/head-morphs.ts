import { BufferAttribute, BufferGeometry, Mesh, type Material } from 'three';
import { vertexNormals } from './head-grid.js';
import { REST, type MouthParameters } from './head-shapes.js';

/**
 * Morph-target baking for the built-in head: each target is the difference between a part's
 * vertices generated at rest and generated with one set of mouth parameters.
 */

/** A mesh's vertices for one set of mouth parameters, over a fixed index. */
export interface Part {
  readonly name: string;
  readonly material: Material;
  readonly index: number[];
  positions(P: MouthParameters): Float32Array;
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
 *
 * @param part - The part, its vertices generated for any mouth parameters.
 * @param targets - The morph targets by name, each as the mouth parameters it sets at full weight (the rest stay 0);
 *   the morph attributes follow the order of the names.
 */
export function morphMeshes(
  part: Part,
  targets: Readonly<Record<string, Partial<MouthParameters>>>,
): { morphed: Mesh; still: Mesh | null } {
  const names = Object.keys(targets);
  const rest = part.positions(REST);
  const restNormals = vertexNormals(rest, part.index);
  const positionDeltas: Float32Array[] = [];
  const normalDeltas: Float32Array[] = [];
  const moving = new Uint8Array(rest.length / 3);
  for (const name of names) {
    const shaped = part.positions({ ...REST, ...targets[name] });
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
          compact.name = names[target] as string;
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
