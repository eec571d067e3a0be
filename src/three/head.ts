import {
  BackSide,
  Color,
  DirectionalLight,
  Group,
  HemisphereLight,
  MeshStandardMaterial,
  type Material,
  type Mesh,
} from 'three';
import { LipSyncError } from '../core/index.js';
import { buildBrow, buildEar, buildEye, buildHair, buildNeck } from './head-features.js';
import { morphMeshes } from './head-morphs.js';
import type { RigMapping } from '../core/rigs.js';
import { buildMouthInterior, lipsPart, skinPart, teethPart, tonguePart } from './head-mouth.js';
import { LIGHTS, MATERIALS, SWAY_PIVOT, type MouthParameters } from './head-shapes.js';
import { IdleMotion, setLidsClosed } from './head-idle.js';

/**
 * The built-in head: a stylised human head built from the project's own code (no downloaded
 * asset). Every surface is a parametric grid; each morph target is the difference between the
 * grid at rest and the grid generated with one set of mouth parameters, so skin, lips, teeth,
 * tongue and mouth interior move together without sculpted data.
 *
 * This file is the public face (the options, the morph targets' mouth parameters, the head and
 * its lights); the rest lives beside it, each file importing only those below it:
 * - head-shapes.ts: every tuned number, one table per part (face layout, skull, nose and relief
 *   bumps, jaw, skin, lips, teeth, tongue, eyes, brows, ears, hair, neck, materials, lights);
 * - head-grid.ts: parametric grids, ellipsoids, plain meshes and their normals;
 * - head-skull.ts: the skull surface with the facial relief, the jaw hinge and jaw weights;
 * - head-mouth.ts: the parts the mouth moves (skin, lips, teeth, tongue) and the mouth interior;
 * - head-features.ts: the parts it does not (hair, brows, ears, eyes, neck);
 * - head-morphs.ts: morph-target baking;
 * - head-idle.ts: the idle motion (blinks, gaze, sway) and its tuning.
 */

/**
 * The head's morph targets: the paper's three shapes (as in its Fig. 2) and ARKit-named
 * aliases, each as the mouth parameters it sets at full weight.
 */
export const HEAD_MORPH_TARGETS = {
  /** The paper's kiss: lips rounded and pushed forward with a small opening, as for /u/. */
  kiss: { pucker: 1, funnel: 0.25, jaw: 0.02 },
  /** The paper's lips pressed: both lips thinned and pressed together, as for /m/ or a fricative. */
  lipsClosed: { pressLeft: 1, pressRight: 1, rollUpper: 0.45, rollLower: 0.45, stretchLeft: 0.25, stretchRight: 0.25 },
  /** The paper's mouth open: the jaw dropped with the lips parted, as for /a/. */
  mouthOpen: { jaw: 0.24, upperUpLeft: 0.45, upperUpRight: 0.45, lowerDownLeft: 0.35, lowerDownRight: 0.35 },
  /** ARKit jawOpen: the jaw alone, wider than speech needs at 1 (the ARKit table sends 0.7 for an /a/). */
  jawOpen: { jaw: 0.34 },
  /** ARKit mouthClose: the lips held together while the jaw opens. */
  mouthClose: { close: 1 },
  /** ARKit mouthFunnel: lips forward in an open ring. */
  mouthFunnel: { funnel: 1 },
  /** ARKit mouthPucker: lips pursed and narrow. */
  mouthPucker: { pucker: 1 },
  /** ARKit mouthPressLeft. */
  mouthPressLeft: { pressLeft: 1 },
  /** ARKit mouthPressRight. */
  mouthPressRight: { pressRight: 1 },
  /** ARKit mouthRollLower. */
  mouthRollLower: { rollLower: 1 },
  /** ARKit mouthRollUpper. */
  mouthRollUpper: { rollUpper: 1 },
  /** ARKit mouthLowerDownLeft. */
  mouthLowerDownLeft: { lowerDownLeft: 1 },
  /** ARKit mouthLowerDownRight. */
  mouthLowerDownRight: { lowerDownRight: 1 },
  /** ARKit mouthUpperUpLeft. */
  mouthUpperUpLeft: { upperUpLeft: 1 },
  /** ARKit mouthUpperUpRight. */
  mouthUpperUpRight: { upperUpRight: 1 },
  /** ARKit mouthStretchLeft. */
  mouthStretchLeft: { stretchLeft: 1 },
  /** ARKit mouthStretchRight. */
  mouthStretchRight: { stretchRight: 1 },
  /** ARKit mouthSmileLeft: the corner pulled out and the upper lip a little raised (the head has no cheeks to lift). */
  mouthSmileLeft: { stretchLeft: 0.7, upperUpLeft: 0.2 },
  /** ARKit mouthSmileRight. */
  mouthSmileRight: { stretchRight: 0.7, upperUpRight: 0.2 },
  /**
   * VRM aa, the /a/ of "father": the lips parted tall over a dropped jaw (with the paper's mouthOpen, which the
   * vowel rig keeps for the jaw, it opens a little further).
   */
  aa: { jaw: 0.1, upperUpLeft: 0.5, upperUpRight: 0.5, lowerDownLeft: 0.5, lowerDownRight: 0.5 },
  /** VRM ih, the /i/ of "beat": the corners pulled wide, the teeth just apart. */
  ih: {
    stretchLeft: 1,
    stretchRight: 1,
    jaw: 0.03,
    upperUpLeft: 0.2,
    upperUpRight: 0.2,
    lowerDownLeft: 0.25,
    lowerDownRight: 0.25,
  },
  /** VRM ou, the /u/ of "food": the lips pursed far forward into a small ring. */
  ou: { pucker: 1, funnel: 0.35, jaw: 0.03 },
  /** VRM ee, the /e/ of "bed": half spread, the jaw half open. */
  ee: {
    stretchLeft: 0.55,
    stretchRight: 0.55,
    jaw: 0.1,
    upperUpLeft: 0.3,
    upperUpRight: 0.3,
    lowerDownLeft: 0.45,
    lowerDownRight: 0.45,
  },
  /** VRM oh, the /o/ of "go": the lips rounded into an open ring over a half-open jaw. */
  oh: { funnel: 1, pucker: 0.3, jaw: 0.12 },
} as const satisfies Record<string, Partial<MouthParameters>>;
/** The type of {@link HEAD_MORPH_TARGETS}. */
export type HEAD_MORPH_TARGETS = typeof HEAD_MORPH_TARGETS;
/** The name of one of the head's morph targets. */
export type HeadMorphTargetName = keyof HEAD_MORPH_TARGETS;
/** Every morph target of the head, in the order of its morph attributes. */
export const HEAD_MORPH_TARGET_NAMES = Object.keys(HEAD_MORPH_TARGETS) as HeadMorphTargetName[];

/**
 * The rig for the built-in head with vowels (`createApplier(head.root, { rig: HEAD_VOWEL_RIG })`): the paper's three
 * targets and the five vowel targets aa ih ou ee oh. With vowel weights (the `default` model) the jaw still follows
 * mouthOpen and lipsClosed presses the lips, while the lip shape comes from the vowels, so kiss gives way to ou and
 * oh; without them (the paper model) it is the paper rig.
 */
export const HEAD_VOWEL_RIG = {
  kiss: { kiss: 0.3, withoutVowels: { kiss: 1 } },
  lipsClosed: { lipsClosed: 1 },
  mouthOpen: { mouthOpen: 0.85, withoutVowels: { mouthOpen: 1 } },
  aa: { a: 1 },
  ih: { i: 1 },
  ou: { u: 1 },
  ee: { e: 1 },
  oh: { o: 1 },
} as const satisfies RigMapping;

/** Colours of the built-in head, each a CSS colour string or a number such as `0xd9a184`. */
export interface HeadColours {
  /** Skin; default `#d9a184`. */
  skin?: string | number;
  /** Lips; default `#b4545c`. */
  lips?: string | number;
  /** Hair and brows; default `#3b2a20`. */
  hair?: string | number;
  /** Iris; default `#4f6f8f`. */
  iris?: string | number;
}

/** Options of {@link createHead}. */
export interface HeadOptions {
  /**
   * Surface detail, dimensionless, 0.25–4: 1 gives about 55 000 vertices; default 1. Values below 0.5 make the lips
   * coarse.
   */
  detail?: number;
  /** Colours; defaults in {@link HeadColours}. */
  colours?: HeadColours;
  /** Seed of the idle animation's blink and gaze timing (any integer); default 1. */
  seed?: number;
}

function standard(color: string | number, roughness: number, extra: Partial<MeshStandardMaterial> = {}) {
  return Object.assign(new MeshStandardMaterial({ color: new Color(color), roughness, metalness: 0 }), extra);
}

/**
 * The built-in head. Add {@link LipSyncHead.root} to a scene, drive its mouth with a
 * `MorphTargetApplier` (the rig is detected as `paper`; `rig: 'arkit'` drives its ARKit aliases, `rig: 'vrm'` its five
 * vowel targets alone, and {@link HEAD_VOWEL_RIG} the paper's three with the vowels)
 * and call {@link LipSyncHead.update} once per rendered frame for the idle life.
 *
 * The idle life only moves the eyelids, the eyes and the whole head: it never writes a mouth
 * morph target, so it cannot fight the lip-sync.
 */
export class LipSyncHead {
  /** The head and neck; its origin is the centre of the skull, 1 unit ≈ 11 cm, facing +z. */
  readonly root: Group;
  /** The meshes that carry the mouth morph targets (skin, lips, teeth, tongue). */
  readonly morphMeshes: Mesh[];
  /** Whether {@link LipSyncHead.update} animates blinks, gaze and head motion; default true. */
  idle = true;

  private readonly pivot: Group;
  private readonly lids: Group[] = [];
  private readonly eyes: Group[] = [];
  private readonly motion: IdleMotion;
  private readonly materials: Material[] = [];

  /**
   * @param options - Detail, colours and idle seed; see {@link HeadOptions}.
   * @throws LipSyncError (`invalid-option`) when `detail` is not between 0.25 and 4.
   */
  constructor(options: HeadOptions = {}) {
    const detail = options.detail ?? 1;
    if (!(detail >= 0.25 && detail <= 4)) {
      throw new LipSyncError(`head detail must be between 0.25 and 4, got ${String(options.detail)}`, 'invalid-option');
    }
    const colours = options.colours ?? {};
    const M = MATERIALS;
    const skin = standard(colours.skin ?? M.skin.colour, M.skin.roughness);
    const lips = standard(colours.lips ?? M.lips.colour, M.lips.roughness);
    const hair = standard(colours.hair ?? M.hair.colour, M.hair.roughness);
    const teeth = standard(M.teeth.colour, M.teeth.roughness);
    const tongue = standard(M.tongue.colour, M.tongue.roughness);
    const interior = standard(M.interior.colour, M.interior.roughness, { side: BackSide });
    const sclera = standard(M.sclera.colour, M.sclera.roughness);
    const iris = standard(colours.iris ?? M.iris.colour, M.iris.roughness);
    const pupil = standard(M.pupil.colour, M.pupil.roughness);
    this.materials.push(skin, lips, hair, teeth, tongue, interior, sclera, iris, pupil);

    this.root = new Group();
    this.root.name = 'lipsync-live head';
    this.pivot = new Group();
    this.pivot.name = 'headPivot';
    this.pivot.position.set(0, SWAY_PIVOT.y, SWAY_PIVOT.z);
    this.root.add(this.pivot);
    const rig = { pivot: this.pivot, eyes: this.eyes, lids: this.lids };
    this.motion = new IdleMotion(rig, options.seed ?? 1, (amount) => this.setEyesClosed(amount));
    const head = new Group();
    head.position.set(0, -SWAY_PIVOT.y, -SWAY_PIVOT.z);
    this.pivot.add(head);

    this.morphMeshes = [skinPart(skin, detail), lipsPart(lips, detail), teethPart(teeth), tonguePart(tongue)].map(
      (part) => {
        const { morphed, still } = morphMeshes(part, HEAD_MORPH_TARGETS);
        head.add(morphed);
        if (still) head.add(still);
        return morphed;
      },
    );
    head.add(buildMouthInterior(interior));

    head.add(buildHair(hair, detail));
    for (const side of [-1, 1]) {
      head.add(buildBrow(hair, side));
      head.add(buildEar(skin, side));
      const { eye, ball, lid } = buildEye(side, sclera, iris, pupil, skin, hair);
      head.add(eye);
      this.eyes.push(ball);
      this.lids.push(lid);
    }
    this.root.add(buildNeck(skin));
  }

  /**
   * Sets how far both eyes are closed, 0 (open) to 1 (shut). The idle blink overrides it
   * while {@link LipSyncHead.idle} is true.
   */
  setEyesClosed(amount: number): void {
    setLidsClosed(this.lids, amount);
  }

  /**
   * Advances the idle life: blinks every 2–6 s, small gaze shifts, a slow sway of the head.
   *
   * @param deltaSeconds - Time since the previous call, in seconds (clamped to 0.1 s so a hidden tab does not jump).
   */
  update(deltaSeconds: number): void {
    if (this.idle) this.motion.update(deltaSeconds);
  }

  /** Frees every geometry and material of the head. */
  dispose(): void {
    this.root.traverse((node) => {
      if ((node as Mesh).isMesh) (node as Mesh).geometry.dispose();
    });
    for (const material of this.materials) material.dispose();
  }
}

/**
 * Creates the built-in head; see {@link LipSyncHead}.
 *
 * @throws LipSyncError (`invalid-option`) when `options.detail` is not between 0.25 and 4.
 */
export function createHead(options: HeadOptions = {}): LipSyncHead {
  return new LipSyncHead(options);
}

/**
 * A soft three-point light rig that suits the built-in head: sky/ground fill, a warm key from
 * the upper left and a cool rim from behind. Add the returned group to the scene.
 */
export function createHeadLights(): Group {
  const lights = new Group();
  lights.name = 'lipsync-live head lights';
  const { hemisphere, key, fill, rim } = LIGHTS;
  lights.add(new HemisphereLight(hemisphere.sky, hemisphere.ground, hemisphere.intensity));
  for (const light of [key, fill, rim]) {
    const directional = new DirectionalLight(light.colour, light.intensity);
    directional.position.set(...light.position);
    lights.add(directional);
  }
  return lights;
}
