import { LipSyncError } from './errors.js';
import { clamp01, type LipWeights } from './rules.js';
import { RIGS_TABLE } from './tables/rigs.js';
import { VOWEL_NAMES, type VowelWeights } from './vowels.js';

/**
 * How one rig channel (a morph target or expression) follows the engine's weights:
 * `clamp01(bias + kiss·kiss + lipsClosed·lipsClosed + mouthOpen·mouthOpen + a·a + i·i + u·u + e·e + o·o)`, where
 * `a i u e o` are the frame's five vowel weights (`frame.vowels`). A frame without vowel weights (the paper model
 * unless its option `vowels` is on) uses `withoutVowels` instead when the channel has one, else the same sum with
 * the vowels at 0.
 *
 * A clamped linear combination keeps every table plain data that a person can read, edit and
 * port: the tables live in `src/core/tables/rigs.json`, which the Python twin reads too. Negative
 * coefficients let one shape suppress another, e.g. an open "aa" that fades while the lips round;
 * the clamp to [0, 1] makes such a channel piecewise linear.
 */
export interface RigChannelMapping {
  /** Coefficient of the kiss weight (lip rounding), dimensionless; default 0. */
  readonly kiss?: number;
  /** Coefficient of the lips-closed weight (lips pressed), dimensionless; default 0. */
  readonly lipsClosed?: number;
  /** Coefficient of the mouth-open weight (jaw opening), dimensionless; default 0. */
  readonly mouthOpen?: number;
  /** Constant term added before the clamp, dimensionless; default 0. */
  readonly bias?: number;
  /** Coefficient of the vowel weight a (the /a/ of "father"), dimensionless; default 0. */
  readonly a?: number;
  /** Coefficient of the vowel weight i (the /i/ of "beat"), dimensionless; default 0. */
  readonly i?: number;
  /** Coefficient of the vowel weight u (the /u/ of "food"), dimensionless; default 0. */
  readonly u?: number;
  /** Coefficient of the vowel weight e (the /e/ of "bed"), dimensionless; default 0. */
  readonly e?: number;
  /** Coefficient of the vowel weight o (the /o/ of "go"), dimensionless; default 0. */
  readonly o?: number;
  /**
   * The mapping for frames without vowel weights (the three weights and bias only); default: this mapping with the
   * vowels at 0.
   */
  readonly withoutVowels?: RigChannelMapping;
}

/** What a rig reads of a frame: the three weights and, when the frame has them, the five vowel weights. */
export interface RigWeights extends LipWeights {
  /** The five vowel weights, each in [0, 1]; absent when the model gives none. */
  vowels?: Readonly<VowelWeights>;
}

/** The keys a {@link RigChannelMapping} may hold, besides `withoutVowels`. */
export const RIG_MAPPING_KEYS = ['kiss', 'lipsClosed', 'mouthOpen', 'bias', ...VOWEL_NAMES] as const;

/** A rig: channel name → how that channel follows the three weights. */
export type RigMapping = Readonly<Record<string, RigChannelMapping>>;

/**
 * The paper's own three blend shapes (Llorach et al. 2016, Fig. 2), one to one. The built-in
 * head carries exactly these targets.
 */
export const PAPER_RIG: typeof RIGS_TABLE.paper = RIGS_TABLE.paper satisfies RigMapping;
/** The type of {@link PAPER_RIG}. */
export type PAPER_RIG = typeof PAPER_RIG;

/**
 * Apple ARKit face blend shapes (the 52-name set of `ARFaceAnchor.BlendShapeLocation`, used by
 * Ready Player Me, VRoid exports with ARKit names, MetaHuman-style rigs and most face-capture
 * tools). Only the mouth and jaw shapes that speech moves are driven; eyes and brows are left to
 * the application. Coefficients stay below 1 where a full ARKit shape is far larger than speech
 * needs (a fully open `jawOpen` is a yawn).
 */
export const ARKIT_RIG: typeof RIGS_TABLE.arkit = RIGS_TABLE.arkit satisfies RigMapping;
/** The type of {@link ARKIT_RIG}. */
export type ARKIT_RIG = typeof ARKIT_RIG;

/**
 * The 15 Oculus (Meta) OVR LipSync visemes, as named on Ready Player Me style avatars. The
 * three weights cannot tell /t/ from /k/, so the consonant visemes get small, broad shares and
 * the vowel visemes carry the motion; `viseme_sil` fills in when all three weights rest.
 */
export const OCULUS_RIG: typeof RIGS_TABLE.oculus = RIGS_TABLE.oculus satisfies RigMapping;
/** The type of {@link OCULUS_RIG}. */
export type OCULUS_RIG = typeof OCULUS_RIG;

/**
 * The five VRM mouth expression presets (`aa ih ou ee oh`, VRM 1.0; VRM 0.x calls them
 * A I U E O and three-vrm maps them to these names).
 */
export const VRM_RIG: typeof RIGS_TABLE.vrm = RIGS_TABLE.vrm satisfies RigMapping;
/** The type of {@link VRM_RIG}. */
export type VRM_RIG = typeof VRM_RIG;

/** Every built-in rig table by name. */
export const RIGS = {
  paper: PAPER_RIG,
  arkit: ARKIT_RIG,
  oculus: OCULUS_RIG,
  vrm: VRM_RIG,
} as const satisfies Record<string, RigMapping>;
/** The type of {@link RIGS}. */
export type RIGS = typeof RIGS;

/** The name of a built-in rig: `paper`, `arkit`, `oculus` or `vrm`. */
export type RigName = keyof RIGS;

/** Every built-in rig name, in documentation order. */
export const RIG_NAMES = Object.keys(RIGS) as RigName[];

/** The channel names of a built-in rig, e.g. `ChannelOf<'vrm'>` is `'aa' | 'ih' | 'ou' | 'ee' | 'oh'`. */
export type ChannelOf<Rig extends RigName> = keyof RIGS[Rig] & string;

/**
 * Resolves a rig name to its table; a mapping object passes through after validation.
 *
 * @throws LipSyncError (`invalid-rig`) for an unknown name, or a mapping with an unknown key or a coefficient that is
 *   not a finite number.
 */
export function resolveRig(rig: RigName | RigMapping): RigMapping {
  if (typeof rig === 'string') {
    if (!Object.prototype.hasOwnProperty.call(RIGS, rig)) {
      throw new LipSyncError(`unknown rig "${rig}"; expected one of ${RIG_NAMES.join(', ')}`, 'invalid-rig');
    }
    return RIGS[rig];
  }
  if (typeof rig !== 'object' || rig === null) {
    throw new LipSyncError(
      `a rig must be a rig name or a mapping object, got ${rig === null ? 'null' : typeof rig}`,
      'invalid-rig',
    );
  }
  for (const [channel, mapping] of Object.entries(rig)) checkMapping(channel, mapping, true);
  return rig;
}

const KNOWN_KEYS = new Set<string>(RIG_MAPPING_KEYS);

function checkMapping(channel: string, mapping: unknown, outer: boolean): void {
  if (typeof mapping !== 'object' || mapping === null) {
    throw new LipSyncError(`rig channel "${channel}" must be an object such as { mouthOpen: 1 }`, 'invalid-rig');
  }
  for (const key of Object.keys(mapping)) {
    const value = (mapping as Record<string, unknown>)[key];
    if (key === 'withoutVowels' && outer) {
      checkMapping(channel, value, false);
      for (const name of VOWEL_NAMES) {
        if (Object.prototype.hasOwnProperty.call(value, name)) {
          throw new LipSyncError(
            `rig channel "${channel}": withoutVowels is for frames without vowel weights and cannot use "${name}"`,
            'invalid-rig',
          );
        }
      }
      continue;
    }
    if (!KNOWN_KEYS.has(key)) {
      throw new LipSyncError(
        `rig channel "${channel}" has unknown key "${key}"; expected kiss, lipsClosed, mouthOpen, bias, the vowels a i u e o${outer ? ' or withoutVowels' : ''}`,
        'invalid-rig',
      );
    }
    if (typeof value !== 'number' || !Number.isFinite(value)) {
      throw new LipSyncError(
        `rig channel "${channel}" key "${key}" must be a finite number, got ${String(value)}`,
        'invalid-rig',
      );
    }
  }
}

/** The channel names a rig drives, in table order. */
export function rigChannels(rig: RigName | RigMapping): string[] {
  return Object.keys(resolveRig(rig));
}

/**
 * Evaluates one channel mapping on a frame's weights, clamped to [0, 1]. A NaN weight counts as 0. A frame without
 * `vowels` uses the mapping's `withoutVowels` when it has one.
 */
export function evaluateChannel(mapping: RigChannelMapping, weights: RigWeights): number {
  const vowels = weights.vowels;
  if (!vowels && mapping.withoutVowels) return evaluateChannel(mapping.withoutVowels, weights);
  const kiss = clamp01(weights.kiss);
  const lipsClosed = clamp01(weights.lipsClosed);
  const mouthOpen = clamp01(weights.mouthOpen);
  let sum =
    (mapping.bias ?? 0) +
    (mapping.kiss ?? 0) * kiss +
    (mapping.lipsClosed ?? 0) * lipsClosed +
    (mapping.mouthOpen ?? 0) * mouthOpen;
  if (vowels) {
    // Added in a i u e o order, as the Python twin does; by name, since a computed key boxes each number.
    if (mapping.a !== undefined) sum += mapping.a * clamp01(vowels.a);
    if (mapping.i !== undefined) sum += mapping.i * clamp01(vowels.i);
    if (mapping.u !== undefined) sum += mapping.u * clamp01(vowels.u);
    if (mapping.e !== undefined) sum += mapping.e * clamp01(vowels.e);
    if (mapping.o !== undefined) sum += mapping.o * clamp01(vowels.o);
  }
  return clamp01(sum);
}

/**
 * Maps a frame's weights (the three, and the five vowel weights when it has them) onto every channel of a rig.
 *
 * @param weights - The engine's weights, each in [0, 1] (values outside are clamped, NaN counts as 0): a frame, or
 *   any object with kiss, lipsClosed, mouthOpen and optionally `vowels`.
 * @param rig - A built-in rig name or a custom {@link RigMapping}. A custom mapping is not re-validated on
 *   every call (that would allocate per frame): check it once with {@link resolveRig}. A non-numeric
 *   coefficient still cannot leak a NaN, since the clamp maps NaN to 0.
 * @param out - Receives one value in [0, 1] per channel; reuse it between frames to avoid allocation. Default: a new object.
 * @returns `out`.
 * @example
 * ```ts
 * const values = applyRig({ kiss: 0, lipsClosed: 0, mouthOpen: 1 }, 'arkit', {});
 * values.jawOpen; // 0.7
 * ```
 */
export function applyRig(
  weights: RigWeights,
  rig: RigName | RigMapping,
  out: Record<string, number> = {},
): Record<string, number> {
  const table = typeof rig === 'string' ? resolveRig(rig) : rig;
  for (const channel in table) {
    out[channel] = evaluateChannel(table[channel] as RigChannelMapping, weights);
  }
  return out;
}
