import type { Object3D } from 'three';
import {
  LipSyncError,
  RIG_NAMES,
  evaluateChannel,
  resolveRig,
  type RigChannelMapping,
  type RigWeights,
  type RigMapping,
  type RigName,
} from '../core/index.js';
import { clamp01 } from '../core/rules.js';

/** Something that puts the engine's weights onto a character. */
export interface LipSyncApplier {
  /** The rig table in use (a built-in table or the caller's mapping). */
  readonly mapping: RigMapping;
  /** The rig's channel names that the character really has; the others are skipped. */
  readonly boundChannels: readonly string[];
  /** The rig's channel names that the character lacks. */
  readonly missingChannels: readonly string[];
  /**
   * Writes one frame of weights onto the character: the three weights and, when the frame has them, the five vowel
   * weights (`frame.vowels`, which the rigs' vowel channels follow). Allocation-free.
   */
  apply(weights: RigWeights): void;
  /** Sets every driven channel back to 0 (the neutral mouth). */
  reset(): void;
}

/** Options shared by the appliers. */
export interface ApplierOptions {
  /**
   * The rig: a built-in name (`paper`, `arkit`, `oculus`, `vrm`), a custom {@link RigMapping}, or
   * `auto` to detect it from the model's morph-target names. Default `auto` (for a VRM: `vrm`).
   */
  rig?: RigName | RigMapping | 'auto';
  /**
   * Per-channel gain, dimensionless, applied before the clamp to [0, 1]; a channel not listed
   * has gain 1. Use it to tame a model whose `jawOpen` is too wide, e.g. `{ jawOpen: 0.6 }`.
   */
  gains?: Readonly<Record<string, number>>;
}

/** The part of a three.js mesh the morph applier reads. */
interface MorphMesh {
  morphTargetDictionary?: Record<string, number>;
  morphTargetInfluences?: number[];
}

/**
 * Folds a morph-target name to a comparable key: the part after the last namespace separator
 * (`.`, `:` or `|`, as Maya, Blender and FBX exports prefix `blendShape1.jawOpen`), lower case,
 * letters and digits only (so `JawOpen`, `jaw_open` and `jawOpen` meet).
 */
export function foldTargetName(name: string): string {
  const tail = name.slice(Math.max(name.lastIndexOf('.'), name.lastIndexOf(':'), name.lastIndexOf('|')) + 1);
  return tail.toLowerCase().replace(/[^a-z0-9]/g, '');
}

/** Every morph target of a model: mesh → its dictionary, in traversal order. */
function morphMeshes(root: Object3D): MorphMesh[] {
  const meshes: MorphMesh[] = [];
  root.traverse((node) => {
    const mesh = node as Object3D & MorphMesh;
    if (mesh.morphTargetDictionary && mesh.morphTargetInfluences) meshes.push(mesh);
  });
  return meshes;
}

/** Every morph-target name found on any mesh under `root`, once each, in traversal order. */
export function morphTargetNames(root: Object3D): string[] {
  const names = new Set<string>();
  for (const mesh of morphMeshes(root)) for (const name in mesh.morphTargetDictionary) names.add(name);
  return [...names];
}

/** The outcome of {@link detectRig}. */
export interface RigDetection {
  /** The best matching built-in rig. */
  rig: RigName;
  /** How many of that rig's channels the model has. */
  matched: number;
  /** How many channels that rig drives. */
  total: number;
}

/**
 * Guesses a model's rig from its morph-target names (compared after {@link foldTargetName}):
 * the built-in rig with the largest share of its channels present wins, ties going to the
 * earlier name of {@link RIG_NAMES} (so a head with both the paper's three shapes and ARKit
 * aliases counts as `paper`). A rig needs at least half of its channels to count.
 *
 * @param source - A model, or a list of morph-target names.
 * @returns The detected rig, or `null` when no built-in rig matches.
 */
export function detectRig(source: Object3D | readonly string[]): RigDetection | null {
  const names = new Set((Array.isArray(source) ? source : morphTargetNames(source as Object3D)).map(foldTargetName));
  let best: RigDetection | null = null;
  for (const rig of RIG_NAMES) {
    const channels = Object.keys(resolveRig(rig));
    const matched = channels.filter((channel) => names.has(foldTargetName(channel))).length;
    if (matched * 2 < channels.length || matched === 0) continue;
    if (!best || matched / channels.length > best.matched / best.total) best = { rig, matched, total: channels.length };
  }
  return best;
}

function checkGains(gains: Readonly<Record<string, number>> | undefined): void {
  for (const [channel, gain] of Object.entries(gains ?? {})) {
    if (typeof gain !== 'number' || !Number.isFinite(gain) || gain < 0) {
      throw new LipSyncError(
        `gain for "${channel}" must be a finite number ≥ 0, got ${String(gain)}`,
        'invalid-option',
      );
    }
  }
}

/**
 * Drives morph targets by name on every mesh of a model. Heads are often split into face,
 * teeth and tongue meshes that share target names; each one found is driven. Names are resolved
 * once, here: call {@link MorphTargetApplier.rebind} if the model's meshes change.
 *
 * @example
 * ```ts
 * const applier = new MorphTargetApplier(gltf.scene); // rig detected from the target names
 * engine.push(samples, (frame) => applier.apply(frame));
 * ```
 */
export class MorphTargetApplier implements LipSyncApplier {
  readonly mapping: RigMapping;
  /** The rig name in use, or `custom` for a caller's mapping. */
  readonly rigName: RigName | 'custom';
  boundChannels: string[] = [];
  missingChannels: string[] = [];

  private readonly root: Object3D;
  private readonly gains: Readonly<Record<string, number>>;
  private readonly channelMappings: RigChannelMapping[];
  private readonly channelGains: Float64Array;
  private readonly channelValues: Float64Array;
  /** One entry per (mesh, target) pair: the mesh's influence array, the index in it, the channel. */
  private bindingInfluences: number[][] = [];
  private bindingIndices: number[] = [];
  private bindingChannels: number[] = [];

  /**
   * @param root - The model (a scene, a group or a single mesh).
   * @param options - Rig and gains; see {@link ApplierOptions}.
   * @throws LipSyncError (`no-rig`) when `rig` is `auto` and no built-in rig matches the model's target names.
   */
  constructor(root: Object3D, options: ApplierOptions = {}) {
    this.root = root;
    checkGains(options.gains);
    this.gains = options.gains ?? {};
    const rig = options.rig ?? 'auto';
    if (rig === 'auto') {
      const detected = detectRig(root);
      if (!detected) {
        const names = morphTargetNames(root);
        throw new LipSyncError(
          `no known rig in this model's morph targets (${names.length ? names.slice(0, 8).join(', ') : 'none'}${
            names.length > 8 ? ', …' : ''
          }); pass rig: 'arkit' | 'oculus' | 'paper' | 'vrm' or a mapping object`,
          'no-rig',
        );
      }
      this.rigName = detected.rig;
      this.mapping = resolveRig(detected.rig);
    } else {
      this.rigName = typeof rig === 'string' ? rig : 'custom';
      this.mapping = resolveRig(rig);
    }
    const channels = Object.keys(this.mapping);
    this.channelMappings = channels.map((channel) => this.mapping[channel] as RigChannelMapping);
    this.channelGains = Float64Array.from(channels, (channel) => this.gains[channel] ?? 1);
    this.channelValues = new Float64Array(channels.length);
    this.rebind();
  }

  /** Resolves the rig's channel names against the model's meshes again (after meshes were added or replaced). */
  rebind(): void {
    const channels = Object.keys(this.mapping);
    const folded = channels.map(foldTargetName);
    this.bindingInfluences = [];
    this.bindingIndices = [];
    this.bindingChannels = [];
    const bound = new Set<number>();
    for (const mesh of morphMeshes(this.root)) {
      const dictionary = mesh.morphTargetDictionary as Record<string, number>;
      const byFolded = new Map<string, number>();
      for (const name in dictionary) {
        const key = foldTargetName(name);
        if (!byFolded.has(key)) byFolded.set(key, dictionary[name] as number);
      }
      channels.forEach((channel, channelIndex) => {
        const index = dictionary[channel] ?? byFolded.get(folded[channelIndex] as string);
        if (index === undefined) return;
        this.bindingInfluences.push(mesh.morphTargetInfluences as number[]);
        this.bindingIndices.push(index);
        this.bindingChannels.push(channelIndex);
        bound.add(channelIndex);
      });
    }
    this.boundChannels = channels.filter((_, index) => bound.has(index));
    this.missingChannels = channels.filter((_, index) => !bound.has(index));
  }

  apply(weights: RigWeights): void {
    const values = this.channelValues;
    for (let channel = 0; channel < values.length; channel++) {
      values[channel] = clamp01(
        evaluateChannel(this.channelMappings[channel] as RigChannelMapping, weights) *
          (this.channelGains[channel] as number),
      );
    }
    for (let binding = 0; binding < this.bindingIndices.length; binding++) {
      (this.bindingInfluences[binding] as number[])[this.bindingIndices[binding] as number] = values[
        this.bindingChannels[binding] as number
      ] as number;
    }
  }

  reset(): void {
    for (let binding = 0; binding < this.bindingIndices.length; binding++) {
      (this.bindingInfluences[binding] as number[])[this.bindingIndices[binding] as number] = 0;
    }
  }
}

/**
 * The part of three-vrm's `VRMExpressionManager` the VRM applier uses (three-vrm 1.x–3.x), so
 * this module needs no runtime import of `@pixiv/three-vrm`.
 */
export interface VrmExpressionManagerLike {
  getExpression(name: string): unknown;
  setValue(name: string, weight: number): void;
}

/** A loaded VRM (`gltf.userData.vrm` from three-vrm's `VRMLoaderPlugin`), or anything with an expression manager. */
export interface VrmLike {
  expressionManager?: VrmExpressionManagerLike | null;
}

/**
 * Drives a VRM's mouth expressions (`aa ih ou ee oh` by default) through three-vrm's
 * expression manager, which then blends the model's own binds (morph targets, material
 * colours) when the application calls `vrm.update(delta)`. Expressions the model lacks are skipped.
 *
 * three-vrm lets other expressions override the mouth (`overrideMouth` on blink or emotion
 * expressions); that is the model author's choice and is kept.
 */
export class VrmExpressionApplier implements LipSyncApplier {
  readonly mapping: RigMapping;
  boundChannels: string[] = [];
  missingChannels: string[] = [];

  private readonly manager: VrmExpressionManagerLike;
  private readonly channelMappings: RigChannelMapping[];
  private readonly channelGains: number[];

  /**
   * @param vrm - The VRM, or its `expressionManager`.
   * @param options - `rig` defaults to `vrm`; `auto` means `vrm` here. Gains as in {@link ApplierOptions}.
   * @throws LipSyncError (`no-rig`) when the VRM has no expression manager.
   */
  constructor(vrm: VrmLike | VrmExpressionManagerLike, options: ApplierOptions = {}) {
    const manager = 'setValue' in vrm ? vrm : vrm.expressionManager;
    if (!manager) throw new LipSyncError('this VRM has no expression manager to drive', 'no-rig');
    checkGains(options.gains);
    this.manager = manager;
    const rig = options.rig === undefined || options.rig === 'auto' ? 'vrm' : options.rig;
    this.mapping = resolveRig(rig);
    const present = Object.keys(this.mapping).filter((name) => manager.getExpression(name) != null);
    this.boundChannels = present;
    this.missingChannels = Object.keys(this.mapping).filter((name) => !present.includes(name));
    this.channelMappings = present.map((name) => this.mapping[name] as RigChannelMapping);
    this.channelGains = present.map((name) => options.gains?.[name] ?? 1);
  }

  apply(weights: RigWeights): void {
    for (let channel = 0; channel < this.boundChannels.length; channel++) {
      this.manager.setValue(
        this.boundChannels[channel] as string,
        clamp01(
          evaluateChannel(this.channelMappings[channel] as RigChannelMapping, weights) *
            (this.channelGains[channel] as number),
        ),
      );
    }
  }

  reset(): void {
    for (const name of this.boundChannels) this.manager.setValue(name, 0);
  }
}

/**
 * Picks the right applier for a model: a VRM (or anything with an `expressionManager`) gets a
 * {@link VrmExpressionApplier}; any other object a {@link MorphTargetApplier} with the rig
 * detected from its target names unless `options.rig` says otherwise.
 *
 * @param model - A three.js object, or a three-vrm `VRM`.
 */
export function createApplier(model: Object3D | VrmLike, options: ApplierOptions = {}): LipSyncApplier {
  if ((model as VrmLike).expressionManager) return new VrmExpressionApplier(model as VrmLike, options);
  return new MorphTargetApplier(model as Object3D, options);
}
