import { describe, expect, it } from 'vitest';
import type { BufferAttribute, Mesh, Object3D } from 'three';
import { LipSyncError, rigChannels, type LipWeights } from '../../src/core/index.js';
import {
  HEAD_MORPH_TARGET_NAMES,
  MorphTargetApplier,
  createHead,
  detectRig,
  type LipSyncHead,
} from '../../src/three/index.js';

const head = createHead({ detail: 0.5 });

function meshNamed(name: string): Mesh {
  const mesh = head.morphMeshes.find((candidate) => candidate.name === name);
  if (!mesh) throw new Error(`no mesh ${name}`);
  return mesh;
}

/** Vertex positions of `mesh` with its current morph influences applied (three.js's relative morphs, on the CPU). */
function morphed(mesh: Mesh): Float32Array {
  const base = (mesh.geometry.getAttribute('position') as BufferAttribute).array as Float32Array;
  const out = Float32Array.from(base);
  const targets = mesh.geometry.morphAttributes['position'] ?? [];
  targets.forEach((target, index) => {
    const weight = mesh.morphTargetInfluences?.[index] ?? 0;
    if (weight === 0) return;
    const delta = (target as BufferAttribute).array as Float32Array;
    for (let i = 0; i < out.length; i++) out[i] = (out[i] as number) + weight * (delta[i] as number);
  });
  return out;
}

/** Lip measurements near the midline: the gap between the lips, lip thickness, mouth width and protrusion. */
function lipShape(applier: MorphTargetApplier, weights: LipWeights) {
  applier.apply(weights);
  const lips = morphed(meshNamed('lips'));
  const half = lips.length / 6; // the upper lip's vertices come first, then the lower lip's
  let upperLow = Infinity;
  let upperHigh = -Infinity;
  let lowerHigh = -Infinity;
  let lowerLow = Infinity;
  let width = 0;
  let front = -Infinity;
  for (let v = 0; v < lips.length / 3; v++) {
    const x = lips[v * 3] as number;
    const y = lips[v * 3 + 1] as number;
    const z = lips[v * 3 + 2] as number;
    width = Math.max(width, Math.abs(x) * 2);
    front = Math.max(front, z);
    if (Math.abs(x) > 0.03) continue;
    if (v < half) {
      upperLow = Math.min(upperLow, y);
      upperHigh = Math.max(upperHigh, y);
    } else {
      lowerHigh = Math.max(lowerHigh, y);
      lowerLow = Math.min(lowerLow, y);
    }
  }
  return { gap: upperLow - lowerHigh, height: upperHigh - lowerLow, width, front };
}

const rest = { kiss: 0, lipsClosed: 0, mouthOpen: 0 };

describe('built-in head', () => {
  it('carries every morph target on each mouth mesh, with finite deltas', () => {
    expect(head.morphMeshes.map((mesh) => mesh.name)).toEqual(['skin', 'lips', 'teeth', 'tongue']);
    for (const mesh of head.morphMeshes) {
      expect(Object.keys(mesh.morphTargetDictionary ?? {})).toEqual(HEAD_MORPH_TARGET_NAMES);
      for (const target of mesh.geometry.morphAttributes['position'] ?? []) {
        expect((target.array as Float32Array).every(Number.isFinite)).toBe(true);
      }
    }
  });

  it('is detected as the paper rig, and its ARKit aliases bind the whole ARKit table', () => {
    expect(detectRig(head.root)?.rig).toBe('paper');
    const arkit = new MorphTargetApplier(head.root, { rig: 'arkit' });
    expect(arkit.missingChannels).toEqual([]);
    expect(arkit.boundChannels).toEqual(rigChannels('arkit'));
  });

  it('rests with the lips together and the three shapes look like Fig. 2', () => {
    const applier = new MorphTargetApplier(head.root);
    const neutral = lipShape(applier, rest);
    expect(neutral.gap).toBeLessThanOrEqual(0);

    const open = lipShape(applier, { kiss: 0, lipsClosed: 0, mouthOpen: 1 });
    expect(open.gap).toBeGreaterThan(0.12);

    const kiss = lipShape(applier, { kiss: 1, lipsClosed: 0, mouthOpen: 0 });
    expect(kiss.width).toBeLessThan(neutral.width * 0.75);
    expect(kiss.front - neutral.front).toBeGreaterThan(0.06);

    const pressed = lipShape(applier, { kiss: 0, lipsClosed: 1, mouthOpen: 0 });
    expect(pressed.height).toBeLessThan(neutral.height * 0.75);
    expect(pressed.gap).toBeLessThanOrEqual(0);
  });

  it('opens the mouth through the ARKit table too', () => {
    const applier = new MorphTargetApplier(head.root, { rig: 'arkit' });
    expect(lipShape(applier, { kiss: 0, lipsClosed: 0, mouthOpen: 1 }).gap).toBeGreaterThan(0.1);
    applier.reset();
  });

  it('moves the lower teeth and tongue with the jaw, the upper teeth not', () => {
    const applier = new MorphTargetApplier(head.root, { rig: 'paper' });
    applier.apply(rest);
    const teethRest = morphed(meshNamed('teeth'));
    applier.apply({ kiss: 0, lipsClosed: 0, mouthOpen: 1 });
    const teethOpen = morphed(meshNamed('teeth'));
    let upperMoved = 0;
    let lowerDrop = 0;
    for (let v = 0; v < teethRest.length / 3; v++) {
      const dy = (teethOpen[v * 3 + 1] as number) - (teethRest[v * 3 + 1] as number);
      if ((teethRest[v * 3 + 1] as number) > -0.5) upperMoved = Math.max(upperMoved, Math.abs(dy));
      else lowerDrop = Math.min(lowerDrop, dy);
    }
    expect(upperMoved).toBe(0);
    expect(lowerDrop).toBeLessThan(-0.05);
    applier.reset();
  });

  it('idles (blinks, head sway) without touching the mouth targets', () => {
    const lively = createHead({ detail: 0.3, seed: 7 });
    const applier = new MorphTargetApplier(lively.root);
    applier.apply({ kiss: 0.3, lipsClosed: 0.2, mouthOpen: 0.6 });
    const influences = lively.morphMeshes.map((mesh) => [...(mesh.morphTargetInfluences ?? [])]);
    const lid = findByName(lively, 'eyelid');
    let maxLid = -Infinity;
    let minLid = Infinity;
    let sway = 0;
    for (let frame = 0; frame < 60 * 12; frame++) {
      lively.update(1 / 60);
      const angle = (lid.parent as Object3D).rotation.x;
      maxLid = Math.max(maxLid, angle);
      minLid = Math.min(minLid, angle);
      sway = Math.max(sway, Math.abs(lively.root.children[0]?.rotation.y ?? 0));
    }
    expect(maxLid - minLid).toBeGreaterThan(1); // at least one full blink in 12 s
    expect(sway).toBeGreaterThan(0.01);
    expect(lively.morphMeshes.map((mesh) => [...(mesh.morphTargetInfluences ?? [])])).toEqual(influences);
    lively.dispose();
  });

  it('stops idling when asked and disposes every geometry', () => {
    const still = createHead({ detail: 0.3 });
    still.idle = false;
    const before = still.root.children[0]?.rotation.y;
    still.update(1);
    expect(still.root.children[0]?.rotation.y).toBe(before);
    let disposed = 0;
    still.root.traverse((node) => {
      const mesh = node as Mesh;
      if (mesh.isMesh) mesh.geometry.addEventListener('dispose', () => disposed++);
    });
    let meshes = 0;
    still.root.traverse((node) => void ((node as Mesh).isMesh && meshes++));
    still.dispose();
    expect(disposed).toBe(meshes);
  });

  it('rejects an absurd detail with a prefixed message', () => {
    expect(() => createHead({ detail: 0 })).toThrow(/^lipsync-live: head detail must be between 0.25 and 4, got 0/);
  });

  it('throws a LipSyncError with code invalid-option for a detail outside 0.25–4', () => {
    for (const detail of [0, 0.2, 4.5, Number.NaN, -1, Number.POSITIVE_INFINITY]) {
      let thrown: unknown;
      try {
        createHead({ detail });
      } catch (error) {
        thrown = error;
      }
      expect(thrown, `detail ${detail}`).toBeInstanceOf(LipSyncError);
      expect((thrown as LipSyncError).code).toBe('invalid-option');
      expect((thrown as LipSyncError).message).toBe(
        `lipsync-live: head detail must be between 0.25 and 4, got ${String(detail)}`,
      );
    }
  });
});

function findByName(target: LipSyncHead, name: string): Object3D {
  const found = target.root.getObjectByName(name);
  if (!found) throw new Error(`no ${name}`);
  return found;
}
