import { describe, expect, it } from 'vitest';
import { BoxGeometry, BufferAttribute, Group, Mesh, MeshBasicMaterial } from 'three';
import * as threeVrm from '@pixiv/three-vrm';
import { ARKIT_RIG, OCULUS_RIG, applyRig, rigChannels } from '../../src/core/index.js';
import {
  MorphTargetApplier,
  VrmExpressionApplier,
  createApplier,
  detectRig,
  foldTargetName,
  morphTargetNames,
} from '../../src/three/index.js';

/** A real three.js mesh whose geometry carries one (empty) morph target per name. */
function meshWithTargets(names: readonly string[], meshName = 'face'): Mesh {
  const geometry = new BoxGeometry(1, 1, 1);
  const count = geometry.getAttribute('position').count;
  geometry.morphAttributes['position'] = names.map((name) => {
    const attribute = new BufferAttribute(new Float32Array(count * 3), 3);
    attribute.name = name;
    return attribute;
  });
  const mesh = new Mesh(geometry, new MeshBasicMaterial());
  mesh.name = meshName;
  mesh.updateMorphTargets();
  return mesh;
}

function influence(mesh: Mesh, name: string): number {
  const index = mesh.morphTargetDictionary?.[name];
  if (index === undefined) throw new Error(`no target ${name}`);
  return mesh.morphTargetInfluences?.[index] ?? Number.NaN;
}

/**
 * three-vrm's declarations use extension-less relative imports that TypeScript's NodeNext
 * resolution cannot follow, so the real classes are typed here by the members the test uses.
 */
interface ThreeVrmClasses {
  VRMExpressionManager: new () => {
    registerExpression(expression: object): void;
    getExpression(name: string): object | null;
    getValue(name: string): number | null;
    setValue(name: string, weight: number): void;
    update(): void;
  };
  VRMExpression: new (name: string) => { addBind(bind: object): void };
  VRMExpressionMorphTargetBind: new (options: { primitives: Mesh[]; index: number; weight: number }) => object;
}
const { VRMExpression, VRMExpressionManager, VRMExpressionMorphTargetBind } = threeVrm as unknown as ThreeVrmClasses;

const open = { kiss: 0, lipsClosed: 0, mouthOpen: 1 };
const kiss = { kiss: 1, lipsClosed: 0, mouthOpen: 0 };
const pressed = { kiss: 0, lipsClosed: 1, mouthOpen: 0 };

describe('foldTargetName', () => {
  it('meets common spellings of one name', () => {
    expect(foldTargetName('jawOpen')).toBe('jawopen');
    expect(foldTargetName('blendShape1.JawOpen')).toBe('jawopen');
    expect(foldTargetName('Head:jaw_open')).toBe('jawopen');
    expect(foldTargetName('viseme_aa')).toBe('visemeaa');
  });
});

describe('detectRig', () => {
  it('recognises each rig from its names', () => {
    expect(detectRig(meshWithTargets(rigChannels('arkit')))?.rig).toBe('arkit');
    expect(detectRig(meshWithTargets(rigChannels('oculus')))?.rig).toBe('oculus');
    expect(detectRig(['kiss', 'lipsClosed', 'mouthOpen'])).toEqual({ rig: 'paper', matched: 3, total: 3 });
    expect(detectRig(['aa', 'ih', 'ou', 'ee', 'oh', 'blink'])?.rig).toBe('vrm');
  });

  it('finds a full ARKit 52 set split over several meshes', () => {
    const face = meshWithTargets([
      'eyeBlinkLeft',
      'eyeBlinkRight',
      'browInnerUp',
      'mouthSmileLeft',
      ...rigChannels('arkit'),
    ]);
    const teeth = meshWithTargets(['jawOpen', 'mouthClose'], 'teeth');
    const model = new Group().add(face, teeth);
    expect(detectRig(model)).toEqual({ rig: 'arkit', matched: 16, total: 16 });
  });

  it('prefers the paper rig on a head that also carries ARKit aliases', () => {
    expect(detectRig(['kiss', 'lipsClosed', 'mouthOpen', ...rigChannels('arkit')])?.rig).toBe('paper');
  });

  it('returns null for unrelated names and for too few matches', () => {
    expect(detectRig(['smile', 'angry'])).toBeNull();
    expect(detectRig(['jawOpen', 'smile'])).toBeNull();
    expect(detectRig(new Group())).toBeNull();
  });
});

describe('MorphTargetApplier', () => {
  it('drives ARKit targets on every mesh that has them, with the table values', () => {
    const face = meshWithTargets(['eyeBlinkLeft', ...rigChannels('arkit')]);
    const teeth = meshWithTargets(['jawOpen'], 'teeth');
    const model = new Group().add(face, teeth);
    const applier = new MorphTargetApplier(model);
    expect(applier.rigName).toBe('arkit');
    expect(applier.missingChannels).toEqual([]);
    applier.apply(open);
    const expected = applyRig(open, ARKIT_RIG);
    expect(influence(face, 'jawOpen')).toBeCloseTo(0.7, 12);
    expect(influence(teeth, 'jawOpen')).toBeCloseTo(0.7, 12);
    for (const name of rigChannels('arkit')) expect(influence(face, name)).toBeCloseTo(expected[name] ?? -1, 12);
    expect(influence(face, 'eyeBlinkLeft')).toBe(0);
    applier.apply(kiss);
    expect(influence(face, 'mouthPucker')).toBeCloseTo(0.8, 12);
    expect(influence(face, 'jawOpen')).toBe(0);
    applier.reset();
    expect(influence(face, 'mouthPucker')).toBe(0);
  });

  it('drives Oculus visemes and rests on viseme_sil', () => {
    const avatar = meshWithTargets(rigChannels('oculus'), 'Wolf3D_Head');
    const applier = createApplier(avatar) as MorphTargetApplier;
    expect(applier.rigName).toBe('oculus');
    applier.apply({ kiss: 0, lipsClosed: 0, mouthOpen: 0 });
    expect(influence(avatar, 'viseme_sil')).toBe(1);
    applier.apply(open);
    expect(influence(avatar, 'viseme_aa')).toBe(1);
    expect(influence(avatar, 'viseme_sil')).toBe(0);
    applier.apply(pressed);
    expect(influence(avatar, 'viseme_SS')).toBeCloseTo(OCULUS_RIG.viseme_SS.lipsClosed, 12);
  });

  it('matches names through prefixes and case', () => {
    const mesh = meshWithTargets(['blendShape1.Kiss', 'blendShape1.LipsClosed', 'blendShape1.MouthOpen']);
    const applier = new MorphTargetApplier(mesh);
    expect(applier.rigName).toBe('paper');
    applier.apply({ kiss: 0.25, lipsClosed: 0.5, mouthOpen: 0.75 });
    expect(influence(mesh, 'blendShape1.MouthOpen')).toBe(0.75);
    expect(influence(mesh, 'blendShape1.Kiss')).toBe(0.25);
  });

  it('applies gains and clamps to [0, 1]', () => {
    const mesh = meshWithTargets(['kiss', 'lipsClosed', 'mouthOpen']);
    const applier = new MorphTargetApplier(mesh, { rig: 'paper', gains: { mouthOpen: 0.5, kiss: 3 } });
    applier.apply({ kiss: 0.5, lipsClosed: 2, mouthOpen: 1 });
    expect(influence(mesh, 'mouthOpen')).toBe(0.5);
    expect(influence(mesh, 'kiss')).toBe(1);
    expect(influence(mesh, 'lipsClosed')).toBe(1);
    applier.apply({ kiss: Number.NaN, lipsClosed: -1, mouthOpen: Number.POSITIVE_INFINITY });
    expect(influence(mesh, 'kiss')).toBe(0);
    expect(influence(mesh, 'lipsClosed')).toBe(0);
    expect(influence(mesh, 'mouthOpen')).toBe(0.5);
  });

  it('takes a custom mapping and reports what the model lacks', () => {
    const mesh = meshWithTargets(['Jaw_Down', 'Lips_Round']);
    const applier = new MorphTargetApplier(mesh, {
      rig: { Jaw_Down: { mouthOpen: 0.9 }, Lips_Round: { kiss: 1 }, Lips_Tight: { lipsClosed: 1 } },
    });
    expect(applier.rigName).toBe('custom');
    expect(applier.boundChannels).toEqual(['Jaw_Down', 'Lips_Round']);
    expect(applier.missingChannels).toEqual(['Lips_Tight']);
    applier.apply({ kiss: 0.4, lipsClosed: 1, mouthOpen: 1 });
    expect(influence(mesh, 'Jaw_Down')).toBeCloseTo(0.9, 12);
    expect(influence(mesh, 'Lips_Round')).toBeCloseTo(0.4, 12);
  });

  it('rebinds after meshes are added', () => {
    const model = new Group().add(meshWithTargets(['kiss', 'lipsClosed', 'mouthOpen']));
    const applier = new MorphTargetApplier(model, { rig: 'paper' });
    const tongue = meshWithTargets(['mouthOpen'], 'tongue');
    model.add(tongue);
    applier.apply(open);
    expect(influence(tongue, 'mouthOpen')).toBe(0);
    applier.rebind();
    applier.apply(open);
    expect(influence(tongue, 'mouthOpen')).toBe(1);
  });

  it('explains why auto-detection failed and rejects bad gains', () => {
    expect(() => new MorphTargetApplier(meshWithTargets(['smile']))).toThrow(
      /^lipsync-live: no known rig in this model's morph targets \(smile\)/,
    );
    expect(() => new MorphTargetApplier(new Group())).toThrow(/\(none\)/);
    expect(() => new MorphTargetApplier(new Group(), { rig: 'paper', gains: { kiss: -1 } })).toThrow(
      /^lipsync-live: gain for "kiss" must be a finite number ≥ 0, got -1/,
    );
    expect(() => new MorphTargetApplier(new Group(), { rig: 'nope' as never })).toThrow(/unknown rig "nope"/);
  });
});

describe('VrmExpressionApplier', () => {
  /** A real three-vrm expression manager with `aa` and `ou` bound to morph targets of one mesh. */
  function vrmWithMouth() {
    const mesh = meshWithTargets(['Fcl_MTH_A', 'Fcl_MTH_U', 'Fcl_EYE_Close']);
    const manager = new VRMExpressionManager();
    for (const [name, target] of [
      ['aa', 'Fcl_MTH_A'],
      ['ou', 'Fcl_MTH_U'],
      ['blink', 'Fcl_EYE_Close'],
    ] as const) {
      const expression = new VRMExpression(name);
      expression.addBind(
        new VRMExpressionMorphTargetBind({
          primitives: [mesh],
          index: mesh.morphTargetDictionary?.[target] ?? -1,
          weight: 1,
        }),
      );
      manager.registerExpression(expression);
    }
    return { mesh, vrm: { expressionManager: manager } };
  }

  it('sets the VRM mouth expressions, which three-vrm turns into morph influences', () => {
    const { mesh, vrm } = vrmWithMouth();
    const applier = createApplier(vrm);
    expect(applier).toBeInstanceOf(VrmExpressionApplier);
    expect(applier.boundChannels).toEqual(['aa', 'ou']);
    expect(applier.missingChannels).toEqual(['ih', 'ee', 'oh']);
    applier.apply(open);
    vrm.expressionManager.update();
    expect(vrm.expressionManager.getValue('aa')).toBe(1);
    expect(influence(mesh, 'Fcl_MTH_A')).toBe(1);
    expect(influence(mesh, 'Fcl_MTH_U')).toBe(0);
    applier.apply(kiss);
    vrm.expressionManager.update();
    expect(influence(mesh, 'Fcl_MTH_U')).toBeCloseTo(0.9, 6);
    expect(influence(mesh, 'Fcl_MTH_A')).toBe(0);
    expect(influence(mesh, 'Fcl_EYE_Close')).toBe(0);
    applier.reset();
    vrm.expressionManager.update();
    expect(influence(mesh, 'Fcl_MTH_U')).toBe(0);
  });

  it('accepts the manager itself and gains', () => {
    const { vrm } = vrmWithMouth();
    const applier = new VrmExpressionApplier(vrm.expressionManager, { gains: { aa: 0.5 } });
    applier.apply(open);
    expect(vrm.expressionManager.getValue('aa')).toBe(0.5);
  });

  it('rejects a VRM without an expression manager', () => {
    expect(() => new VrmExpressionApplier({ expressionManager: null })).toThrow(
      /^lipsync-live: this VRM has no expression manager/,
    );
  });
});

describe('morphTargetNames', () => {
  it('lists each name once across meshes', () => {
    const model = new Group().add(meshWithTargets(['a', 'b']), meshWithTargets(['b', 'c']));
    expect(morphTargetNames(model)).toEqual(['a', 'b', 'c']);
  });
});
