/**
 * The vowel-identity score of issue 14: does a system's five vowel channels (a i u e o) name the vowel that is
 * being spoken? Pure functions over labelled items and tracks that carry {@link Track.vowels}.
 *
 * Definition: every vowel segment of at least {@link MIN_VOWEL_SEGMENT_S} whose phone has a clear class
 * ({@link VOWEL_IDENTITY_PHONES}; schwa, r-coloured vowels and the diphthongs other than bait/go are left out);
 * the mean of each channel over the middle half of the segment, on the scorer's 100 Hz grid (sample-and-hold,
 * no lag); the argmax is the prediction, and a segment where every channel's mean is below
 * {@link VOWEL_SILENT_LIMIT} counts as wrong. Reported: accuracy, balanced accuracy (mean recall over the
 * classes that occur) and the confusion matrix.
 */
import {
  GRID_OFFSET_S,
  GRID_STEP_S,
  holdOnGrid,
  withoutLeadIn,
  type LabelledItem,
  type PhoneInterval,
  type Track,
} from './score.js';

/** The five vowel classes, in the order of the channels (VRM `aa ih ou ee oh`). */
export const VOWEL_CLASSES = ['a', 'i', 'u', 'e', 'o'] as const;
/** One of {@link VOWEL_CLASSES}. */
export type VowelClass = (typeof VOWEL_CLASSES)[number];
/** A prediction: a vowel class, or `none` when every channel stayed below {@link VOWEL_SILENT_LIMIT}. */
export type VowelPrediction = VowelClass | 'none';
/** The columns of a confusion matrix: the five classes, then `none`. */
export const VOWEL_PREDICTIONS: readonly VowelPrediction[] = [...VOWEL_CLASSES, 'none'];

/** Shortest vowel segment scored, in s. */
export const MIN_VOWEL_SEGMENT_S = 0.06;
/** A segment whose five channel means are all below this has no prediction (counts as wrong). */
export const VOWEL_SILENT_LIMIT = 0.05;

/** Which label column names the vowel, and the vowel class of each phone that has a clear one. */
export interface VowelPhoneTable {
  /**
   * `phone`: the rendered phone (column 3); `sourcePhone`: column 4 (the recorded sets' lexical phone in Festival
   * radio notation, which tells schwa `ax` from the `ah` of "nut" where ARPAbet writes `AH` for both).
   */
  readonly column: 'phone' | 'sourcePhone';
  /** Phone → class; phones not listed are not scored. */
  readonly classes: Readonly<Record<string, VowelClass>>;
}

/** English in Festival radio notation (Festival voices, and column 4 of the recorded sets). */
const RADIO: Readonly<Record<string, VowelClass>> = {
  aa: 'a', // father
  ae: 'a', // cat
  ah: 'a', // nut
  eh: 'e', // bed
  ey: 'e', // bait
  ih: 'i', // bit
  iy: 'i', // beat
  uh: 'u', // book
  uw: 'u', // food
  ao: 'o', // thought
  ow: 'o', // go
};

/**
 * The vowel class of every phone with a clear one, per phone set (issue 14: English father/cat/nut → a,
 * bed/bait → e, bit/beat → i, book/food → u, thought/go → o; Spanish a e i o u). MBROLA SAMPA serves English and
 * Spanish voices with disjoint vowel symbols, so one table covers both.
 */
export const VOWEL_IDENTITY_PHONES: Readonly<Record<string, VowelPhoneTable>> = {
  'mbrola-sampa': {
    column: 'phone',
    classes: {
      A: 'a',
      '{': 'a',
      V: 'a',
      E: 'e',
      EI: 'e',
      I: 'i',
      i: 'i',
      U: 'u',
      u: 'u',
      O: 'o',
      '@U': 'o',
      // Spanish
      a: 'a',
      e: 'e',
      o: 'o',
    },
  },
  'festival-radio': { column: 'phone', classes: RADIO },
  arpabet: { column: 'sourcePhone', classes: RADIO },
  // British English (Festival rab): `o` is the rounded "lot" vowel, which the classes do not name.
  'festival-mrpa': {
    column: 'phone',
    classes: { aa: 'a', a: 'a', uh: 'a', e: 'e', ei: 'e', i: 'i', ii: 'i', u: 'u', uu: 'u', oo: 'o', ou: 'o' },
  },
  // Castilian Spanish (Festival el): stress digit 1 on stressed vowels; the glides i0 u0 are not vowels here.
  'festival-el': {
    column: 'phone',
    classes: { a: 'a', a1: 'a', e: 'e', e1: 'e', i: 'i', i1: 'i', o: 'o', o1: 'o', u: 'u', u1: 'u' },
  },
};

/** What the vowel scorer needs of an item: its labels and the name of its phone set. */
export interface VowelLabelledItem extends LabelledItem {
  /** Phone-set name (a key of {@link VOWEL_IDENTITY_PHONES}; other sets have no scored segments). */
  readonly phoneSetName: string;
}

/** One scored vowel segment. */
export interface VowelSegment {
  /** Start and end of the labelled segment, in s. */
  readonly start: number;
  readonly end: number;
  /** The phone that named the class. */
  readonly phone: string;
  /** The labelled class. */
  readonly truth: VowelClass;
  /** Mean of each channel over the middle half, in {@link VOWEL_CLASSES} order. */
  readonly means: readonly number[];
  /** The argmax, or `none`. */
  readonly predicted: VowelPrediction;
}

/** The class of a labelled interval under the phone set's table, or null when it has none or is too short. */
export function vowelClassOf(interval: PhoneInterval, table: VowelPhoneTable | undefined): VowelClass | null {
  if (!table || interval.end - interval.start < MIN_VOWEL_SEGMENT_S - 1e-9) return null;
  const phone = table.column === 'sourcePhone' ? (interval.sourcePhone ?? interval.phone) : interval.phone;
  return Object.prototype.hasOwnProperty.call(table.classes, phone) ? (table.classes[phone] as VowelClass) : null;
}

/** The prediction from five channel means: the argmax (first on ties), or `none` when all are below the limit. */
export function predictVowel(means: readonly number[]): VowelPrediction {
  let best = 0;
  for (let c = 1; c < VOWEL_CLASSES.length; c++) if ((means[c] as number) > (means[best] as number)) best = c;
  return (means[best] as number) < VOWEL_SILENT_LIMIT ? 'none' : (VOWEL_CLASSES[best] as VowelClass);
}

/**
 * Scores one track's vowel channels on one item: one {@link VowelSegment} per scored segment.
 *
 * @throws Error when the track has no `vowels`.
 */
export function scoreVowelItem(item: VowelLabelledItem, track: Track): VowelSegment[] {
  track = withoutLeadIn(track, item.leadInSeconds ?? 0);
  const vowels = track.vowels;
  if (!vowels) throw new Error(`lipsync-live: the track of ${item.id} has no vowel channels`);
  const table = VOWEL_IDENTITY_PHONES[item.phoneSetName];
  const segments: VowelSegment[] = [];
  for (const interval of item.labels) {
    const truth = vowelClassOf(interval, table);
    if (truth === null) continue;
    const quarter = (interval.end - interval.start) / 4;
    // Grid points t_k = 0.005 + 0.01·k inside [start + d/4, end − d/4] (a 60 ms segment has 3).
    const first = Math.ceil((interval.start + quarter - GRID_OFFSET_S) / GRID_STEP_S - 1e-9);
    const last = Math.floor((interval.end - quarter - GRID_OFFSET_S) / GRID_STEP_S + 1e-9);
    const count = Math.max(1, last - first + 1);
    const from = last >= first ? first : Math.round((interval.start + 2 * quarter - GRID_OFFSET_S) / GRID_STEP_S);
    const means = VOWEL_CLASSES.map((name) => {
      const values = holdOnGrid(track.times, vowels[name], count, from);
      let sum = 0;
      for (const value of values) sum += value;
      return sum / count;
    });
    segments.push({
      start: interval.start,
      end: interval.end,
      phone: interval.phone,
      truth,
      means,
      predicted: predictVowel(means),
    });
  }
  return segments;
}

/** The pooled vowel-identity score of a set of segments. */
export interface VowelScore {
  /** Scored segments. */
  readonly segments: number;
  /** Share predicted right, or null without segments. */
  readonly accuracy: number | null;
  /** Mean recall over the classes that occur, or null without segments. */
  readonly balancedAccuracy: number | null;
  /** Recall per class, null for a class without segments. */
  readonly recall: Readonly<Record<VowelClass, number | null>>;
  /** Confusion matrix: true class → predicted class (the five and `none`) → segments. */
  readonly confusion: Readonly<Record<VowelClass, Readonly<Record<VowelPrediction, number>>>>;
}

/** Pools segments into a {@link VowelScore}. */
export function poolVowelSegments(segments: readonly VowelSegment[]): VowelScore {
  const confusion = Object.fromEntries(
    VOWEL_CLASSES.map((truth) => [truth, Object.fromEntries(VOWEL_PREDICTIONS.map((p) => [p, 0]))]),
  ) as Record<VowelClass, Record<VowelPrediction, number>>;
  let correct = 0;
  for (const segment of segments) {
    confusion[segment.truth][segment.predicted]++;
    if (segment.predicted === segment.truth) correct++;
  }
  const recall = {} as Record<VowelClass, number | null>;
  let recallSum = 0;
  let classes = 0;
  for (const truth of VOWEL_CLASSES) {
    const row = confusion[truth];
    const total = VOWEL_PREDICTIONS.reduce((sum, p) => sum + row[p], 0);
    recall[truth] = total ? row[truth] / total : null;
    if (total) {
      recallSum += row[truth] / total;
      classes++;
    }
  }
  return {
    segments: segments.length,
    accuracy: segments.length ? correct / segments.length : null,
    balancedAccuracy: classes ? recallSum / classes : null,
    recall,
    confusion,
  };
}
