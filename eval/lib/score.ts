/**
 * The lip-sync scorer: pure functions that compare a predicted track with the viseme targets of a
 * phone-labelled utterance (the metrics of issue 6, documented in eval/README.md).
 *
 * Predictions are put on a 100 Hz grid t_k = 0.005 + 0.01·k s by sample-and-hold (the latest frame
 * whose time, the end of its analysed audio, is ≤ t; 0 before the first frame).
 */

/** The seven viseme classes of the corpus. */
export const VISEME_CLASSES = ['sil', 'closed', 'labiodental', 'round', 'open_round', 'open', 'other'] as const;
/** One of {@link VISEME_CLASSES}. */
export type VisemeClass = (typeof VISEME_CLASSES)[number];

/** Target weights of one viseme class, each in [0, 1]. */
export interface VisemeTarget {
  /** Lip rounding / protrusion. */
  readonly kiss: number;
  /** Jaw opening (compared with the prediction's mouthOpen). */
  readonly jaw: number;
  /** Lips closed. */
  readonly closed: number;
}

/** Vowels and fricatives of one phone set, in that set's spelling. */
export interface PhoneSet {
  /** Phones that are vowels. */
  readonly vowels: ReadonlySet<string>;
  /** Phones that are the fricatives f v s z ʃ ʒ θ ð. */
  readonly fricatives: ReadonlySet<string>;
}

/** One labelled phone interval, times in seconds. */
export interface PhoneInterval {
  /** Start in s. */
  readonly start: number;
  /** End in s (the next interval's start). */
  readonly end: number;
  /** The phone in the item's phone set. */
  readonly phone: string;
  /** Its viseme class. */
  readonly viseme: VisemeClass;
  /** Column 4 of the label file (the source or lexical phone), when the labels have one. */
  readonly sourcePhone?: string;
}

/** What the scorer needs of one corpus item. */
export interface LabelledItem {
  /** Item id, e.g. `en_fslt_01`. */
  readonly id: string;
  /** Duration in s. */
  readonly duration: number;
  /** Contiguous phone intervals from 0 to `duration`. */
  readonly labels: readonly PhoneInterval[];
  /** The item's phone set. */
  readonly phoneSet: PhoneSet;
  /**
   * Seconds of other audio the item's samples begin with (the `warm20` variant), in s; default 0. Systems run over
   * all of it; their tracks are scored from there on ({@link withoutLeadIn}), against `labels` and `duration`, which
   * are the item's own.
   */
  readonly leadInSeconds?: number;
}

/** A predicted track: one entry per engine frame, `times` increasing, in s (end of analysed audio). */
export interface Track {
  /** Frame times in s. */
  readonly times: ArrayLike<number>;
  /** Kiss weight per frame. */
  readonly kiss: ArrayLike<number>;
  /** Lips-closed weight per frame. */
  readonly lipsClosed: ArrayLike<number>;
  /** Mouth-open weight per frame. */
  readonly mouthOpen: ArrayLike<number>;
  /** Five vowel channels a i u e o, each in [0, 1] (issue 14's vowel-identity score); absent when the system has none. */
  readonly vowels?: Readonly<Record<'a' | 'i' | 'u' | 'e' | 'o', Float64Array>>;
}

/**
 * A track computed over an item's lead-in and the item, with its times moved to the item's (t − leadInSeconds) and
 * the frames more than a second before the item's start dropped (the lag search looks up to 150 ms before it).
 */
export function withoutLeadIn(track: Track, leadInSeconds: number): Track {
  if (!(leadInSeconds > 0)) return track;
  let first = 0;
  while (first < track.times.length && (track.times[first] as number) < leadInSeconds - 1) first++;
  const slice = (values: ArrayLike<number>) =>
    Float64Array.from({ length: values.length - first }, (_, i) => values[first + i] as number);
  const vowels = track.vowels;
  return {
    times: Float64Array.from(
      { length: track.times.length - first },
      (_, i) => (track.times[first + i] as number) - leadInSeconds,
    ),
    kiss: slice(track.kiss),
    lipsClosed: slice(track.lipsClosed),
    mouthOpen: slice(track.mouthOpen),
    ...(vowels
      ? {
          vowels: {
            a: slice(vowels.a),
            i: slice(vowels.i),
            u: slice(vowels.u),
            e: slice(vowels.e),
            o: slice(vowels.o),
          },
        }
      : {}),
  };
}

/** Grid step in s (100 Hz). */
export const GRID_STEP_S = 0.01;
/** Time of the first grid point in s. */
export const GRID_OFFSET_S = 0.005;
/** Lags searched, in grid steps either side of 0 (±150 ms). */
export const MAX_LAG_STEPS = 15;
/** Shortest /p b m/ interval scored for closure, in s. */
export const MIN_CLOSURE_S = 0.03;
/** Tolerance either side of a /p b m/ interval for the closure minimum, in s. */
export const CLOSURE_MARGIN_S = 0.02;
/** Silence right after speech that rest does not score, in s. */
export const REST_AFTER_SPEECH_S = 0.15;
/** Start of a file that rest does not score, in s. */
export const REST_FILE_START_S = 0.1;
/** mouthOpen and kiss must both stay below this for a silence frame to count as rest. */
export const REST_LIMIT = 0.1;
/** Closure threshold when the item's median open-vowel mouthOpen is 0. */
export const CLOSURE_FLOOR = 0.05;

const TIME_EPSILON = 1e-9;

/** Number of grid points inside an utterance of `duration` s. */
export function gridLength(duration: number): number {
  return Math.max(0, Math.ceil((duration - GRID_OFFSET_S) / GRID_STEP_S - TIME_EPSILON));
}

/** Time of grid point k in s. */
export function gridTime(k: number): number {
  return GRID_OFFSET_S + GRID_STEP_S * k;
}

/**
 * Samples one channel of a track at `count` grid points starting `firstStep` steps from grid point 0,
 * by sample-and-hold (0 before the first frame).
 */
export function holdOnGrid(
  times: ArrayLike<number>,
  values: ArrayLike<number>,
  count: number,
  firstStep = 0,
): Float64Array {
  const out = new Float64Array(count);
  let frame = -1;
  for (let i = 0; i < count; i++) {
    const t = gridTime(firstStep + i);
    while (frame + 1 < times.length && (times[frame + 1] as number) <= t + TIME_EPSILON) frame++;
    out[i] = frame < 0 ? 0 : (values[frame] as number);
  }
  return out;
}

/** Pearson correlation of two equal-length series; 0 when either is constant or shorter than 2. */
export function pearson(x: ArrayLike<number>, y: ArrayLike<number>): number {
  const n = Math.min(x.length, y.length);
  if (n < 2) return 0;
  let mx = 0;
  let my = 0;
  for (let i = 0; i < n; i++) {
    mx += x[i] as number;
    my += y[i] as number;
  }
  mx /= n;
  my /= n;
  let sxy = 0;
  let sxx = 0;
  let syy = 0;
  for (let i = 0; i < n; i++) {
    const dx = (x[i] as number) - mx;
    const dy = (y[i] as number) - my;
    sxy += dx * dy;
    sxx += dx * dx;
    syy += dy * dy;
  }
  // Rounding leaves a constant series with a variance of ~1e-32 per sample, not exactly 0.
  if (sxx <= n * 1e-20 || syy <= n * 1e-20) return 0;
  return sxy / Math.sqrt(sxx * syy);
}

/**
 * Area under the ROC curve: the probability that a random positive scores above a random
 * negative, ties counting half. `null` when either side is empty.
 */
export function auc(positives: readonly number[], negatives: readonly number[]): number | null {
  if (positives.length === 0 || negatives.length === 0) return null;
  const all = [
    ...positives.map((value) => ({ value, positive: true })),
    ...negatives.map((value) => ({ value, positive: false })),
  ].sort((a, b) => a.value - b.value);
  let rankSumPositive = 0;
  let i = 0;
  while (i < all.length) {
    let j = i;
    while (j + 1 < all.length && (all[j + 1] as { value: number }).value === (all[i] as { value: number }).value) j++;
    const midRank = (i + j) / 2 + 1;
    for (let m = i; m <= j; m++) if ((all[m] as { positive: boolean }).positive) rankSumPositive += midRank;
    i = j + 1;
  }
  const np = positives.length;
  const nn = negatives.length;
  return (rankSumPositive - (np * (np + 1)) / 2) / (np * nn);
}

function median(values: number[]): number {
  if (values.length === 0) return 0;
  const sorted = [...values].sort((a, b) => a - b);
  const mid = sorted.length >> 1;
  return sorted.length % 2 ? (sorted[mid] as number) : ((sorted[mid - 1] as number) + (sorted[mid] as number)) / 2;
}

/** Per grid point: the phone interval containing it and the targets of its class. */
export interface GridTargets {
  /** Index into `labels` of the interval containing each grid point. */
  readonly interval: Int32Array;
  /** Target jaw per grid point. */
  readonly jaw: Float64Array;
  /** Target kiss per grid point. */
  readonly kiss: Float64Array;
  /** Target closed per grid point. */
  readonly closed: Float64Array;
}

/** Target values of every grid point of an item. */
export function gridTargets(item: LabelledItem, targets: Readonly<Record<VisemeClass, VisemeTarget>>): GridTargets {
  const n = gridLength(item.duration);
  const interval = new Int32Array(n);
  const jaw = new Float64Array(n);
  const kiss = new Float64Array(n);
  const closed = new Float64Array(n);
  let index = 0;
  for (let k = 0; k < n; k++) {
    const t = gridTime(k);
    while (index + 1 < item.labels.length && (item.labels[index] as PhoneInterval).end <= t) index++;
    const target = targets[(item.labels[index] as PhoneInterval).viseme];
    interval[k] = index;
    jaw[k] = target.jaw;
    kiss[k] = target.kiss;
    closed[k] = target.closed;
  }
  return { interval, jaw, kiss, closed };
}

/** Scores of one item, with the raw material pooling needs. */
export interface ItemScore {
  /** Item id. */
  readonly id: string;
  /** Duration in s (the pooling weight). */
  readonly duration: number;
  /** r(L) for L = −150 … +150 ms in 10 ms steps (index 0 is −150 ms). */
  readonly rCurve: number[];
  /** Pearson r of mouthOpen vs jaw at lag 0. */
  readonly openR0: number;
  /** Best r over the lags. */
  readonly openR: number;
  /** Lag of the best r in ms; positive = the prediction is late. */
  readonly bestLagMs: number;
  /** kiss on rounded-vowel frames, at the best lag. */
  readonly roundPositives: number[];
  /** kiss on other vowel frames, at the best lag. */
  readonly roundNegatives: number[];
  /** AUC of the two, or null. */
  readonly roundAuc: number | null;
  /** /p b m/ intervals of at least 30 ms that closed. */
  readonly closureHits: number;
  /** /p b m/ intervals of at least 30 ms. */
  readonly closureTotal: number;
  /** Share closed, or null without such intervals. */
  readonly closureRate: number | null;
  /** Scored silence frames at rest. */
  readonly restHits: number;
  /** Scored silence frames. */
  readonly restTotal: number;
  /** Share at rest, or null. */
  readonly restRate: number | null;
  /** Mean |Δ mouthOpen| over grid steps that end on a speech frame, over the same for the target jaw, or null. */
  readonly jitter: number | null;
  /** lipsClosed on fricative frames. */
  readonly fricativePositives: number[];
  /** lipsClosed on vowel frames. */
  readonly fricativeNegatives: number[];
  /** AUC of the two, or null. */
  readonly fricativeAuc: number | null;
}

const ROUND_CLASSES: ReadonlySet<VisemeClass> = new Set(['round', 'open_round']);

/**
 * Scores one predicted track against one labelled item.
 *
 * @param item - The labelled utterance.
 * @param track - The prediction (frame times = end of analysed audio, in s).
 * @param targets - Target weights per viseme class.
 */
export function scoreItem(
  item: LabelledItem,
  track: Track,
  targets: Readonly<Record<VisemeClass, VisemeTarget>>,
): ItemScore {
  track = withoutLeadIn(track, item.leadInSeconds ?? 0);
  const grid = gridTargets(item, targets);
  const n = grid.jaw.length;
  const span = n + 2 * MAX_LAG_STEPS;
  // Predictions from −150 ms before grid point 0 to +150 ms after the last, so any lag is a slice.
  const open = holdOnGrid(track.times, track.mouthOpen, span, -MAX_LAG_STEPS);
  const kiss = holdOnGrid(track.times, track.kiss, span, -MAX_LAG_STEPS);
  const closedPrediction = holdOnGrid(track.times, track.lipsClosed, span, -MAX_LAG_STEPS);
  const at = (series: Float64Array, k: number, lagSteps: number) => series[k + lagSteps + MAX_LAG_STEPS] as number;

  const rCurve: number[] = [];
  for (let lag = -MAX_LAG_STEPS; lag <= MAX_LAG_STEPS; lag++) {
    const first = Math.max(0, -lag);
    const last = Math.min(n, n - lag);
    const predicted = open.subarray(first + lag + MAX_LAG_STEPS, last + lag + MAX_LAG_STEPS);
    rCurve.push(pearson(predicted, grid.jaw.subarray(first, last)));
  }
  const bestIndex = argmax(rCurve);
  const bestLag = bestIndex - MAX_LAG_STEPS;

  const labels = item.labels;
  const phoneAt = (k: number) => labels[grid.interval[k] as number] as PhoneInterval;
  const roundPositives: number[] = [];
  const roundNegatives: number[] = [];
  const fricativePositives: number[] = [];
  const fricativeNegatives: number[] = [];
  const openVowelOpen: number[] = [];
  let restHits = 0;
  let restTotal = 0;
  let speechStepsPredicted = 0;
  let speechStepsTarget = 0;
  let speechSteps = 0;
  let lastSpeechEnd = -Infinity;
  for (let k = 0; k < n; k++) {
    const phone = phoneAt(k);
    const t = gridTime(k);
    const isVowel = item.phoneSet.vowels.has(phone.phone);
    if (isVowel) {
      (ROUND_CLASSES.has(phone.viseme) ? roundPositives : roundNegatives).push(at(kiss, k, bestLag));
      fricativeNegatives.push(at(closedPrediction, k, 0));
      if (phone.viseme === 'open') openVowelOpen.push(at(open, k, 0));
    }
    if (item.phoneSet.fricatives.has(phone.phone)) fricativePositives.push(at(closedPrediction, k, 0));
    if (phone.viseme === 'sil') {
      if (t >= REST_FILE_START_S && t - lastSpeechEnd >= REST_AFTER_SPEECH_S) {
        restTotal++;
        if (at(open, k, 0) < REST_LIMIT && at(kiss, k, 0) < REST_LIMIT) restHits++;
      }
    } else {
      lastSpeechEnd = phone.end;
      // A step counts as speech when it ends on a speech frame (so the jump out of a pause counts too).
      if (k > 0) {
        speechSteps++;
        speechStepsPredicted += Math.abs(at(open, k, 0) - at(open, k - 1, 0));
        speechStepsTarget += Math.abs((grid.jaw[k] as number) - (grid.jaw[k - 1] as number));
      }
    }
  }

  const openMedian = median(openVowelOpen);
  const closureLimit = openMedian > 0 ? openMedian / 2 : CLOSURE_FLOOR;
  let closureHits = 0;
  let closureTotal = 0;
  for (const phone of labels) {
    if (phone.viseme !== 'closed' || phone.end - phone.start < MIN_CLOSURE_S - TIME_EPSILON) continue;
    closureTotal++;
    let minimum = Infinity;
    for (let k = 0; k < n; k++) {
      const t = gridTime(k);
      if (t >= phone.start - CLOSURE_MARGIN_S - TIME_EPSILON && t <= phone.end + CLOSURE_MARGIN_S + TIME_EPSILON) {
        minimum = Math.min(minimum, at(open, k, 0));
      }
    }
    if (minimum <= closureLimit) closureHits++;
  }

  return {
    id: item.id,
    duration: item.duration,
    rCurve,
    openR0: rCurve[MAX_LAG_STEPS] as number,
    openR: rCurve[bestIndex] as number,
    bestLagMs: bestLag * GRID_STEP_S * 1000,
    roundPositives,
    roundNegatives,
    roundAuc: auc(roundPositives, roundNegatives),
    closureHits,
    closureTotal,
    closureRate: closureTotal ? closureHits / closureTotal : null,
    restHits,
    restTotal,
    restRate: restTotal ? restHits / restTotal : null,
    jitter: speechSteps && speechStepsTarget > 0 ? speechStepsPredicted / speechStepsTarget : null,
    fricativePositives,
    fricativeNegatives,
    fricativeAuc: auc(fricativePositives, fricativeNegatives),
  };
}

function argmax(values: readonly number[]): number {
  let best = 0;
  for (let i = 1; i < values.length; i++) if ((values[i] as number) > (values[best] as number)) best = i;
  return best;
}

/** Pooled scores of a group of items. */
export interface PooledScore {
  /** Number of items. */
  readonly items: number;
  /** Total duration in s. */
  readonly duration: number;
  /** Duration-weighted mean of the items' open_r0. */
  readonly openR0: number;
  /** Duration-weighted mean of the items' open_r (each at its own best lag). */
  readonly openR: number;
  /** Lag that maximises the duration-weighted mean r(L) curve, in ms. */
  readonly bestLagMs: number;
  /** The duration-weighted mean r(L) curve, −150 … +150 ms. */
  readonly rCurve: number[];
  /** AUC over the pooled rounded / other vowel frames, or null. */
  readonly roundAuc: number | null;
  /** Pooled closure intervals closed, or null. */
  readonly closureRate: number | null;
  /** Pooled silence frames at rest, or null. */
  readonly restRate: number | null;
  /** Duration-weighted mean jitter over items that have one, or null. */
  readonly jitter: number | null;
  /** AUC over the pooled fricative / vowel frames, or null. */
  readonly fricativeAuc: number | null;
}

function weightedMean(scores: readonly ItemScore[], pick: (score: ItemScore) => number | null): number | null {
  let sum = 0;
  let weight = 0;
  for (const score of scores) {
    const value = pick(score);
    if (value === null || !Number.isFinite(value)) continue;
    sum += value * score.duration;
    weight += score.duration;
  }
  return weight > 0 ? sum / weight : null;
}

/** How far, in ms, an item's best lag may lie from the pooled one before {@link farLagItems} names it. */
export const FAR_LAG_MS = 100;

/**
 * The items whose own best lag lies at least `limitMs` from the pooled best lag, farthest first. Each item's kiss is
 * scored at its own best open lag, so such an item's round_auc is read where the mouth, not the lips, fits best (a
 * label problem, or a mouth that fits the labels nowhere): the eval names them beside the table.
 *
 * @param scores - Item scores of one system.
 * @param pooledLagMs - The pooled best lag, in ms.
 * @param limitMs - Distance in ms from which an item is named (default {@link FAR_LAG_MS}).
 */
export function farLagItems(
  scores: readonly ItemScore[],
  pooledLagMs: number,
  limitMs: number = FAR_LAG_MS,
): { id: string; bestLagMs: number }[] {
  return scores
    .filter((score) => Math.abs(score.bestLagMs - pooledLagMs) >= limitMs - 1e-9)
    .sort((a, b) => Math.abs(b.bestLagMs - pooledLagMs) - Math.abs(a.bestLagMs - pooledLagMs))
    .map((score) => ({ id: score.id, bestLagMs: score.bestLagMs }));
}

/** Pools item scores as issue 6 defines it (duration-weighted means; frames and intervals pooled). */
export function poolScores(scores: readonly ItemScore[]): PooledScore {
  const curveLength = 2 * MAX_LAG_STEPS + 1;
  const rCurve: number[] = [];
  for (let i = 0; i < curveLength; i++) rCurve.push(weightedMean(scores, (s) => s.rCurve[i] as number) ?? 0);
  const sumOf = (pick: (score: ItemScore) => number) => scores.reduce((total, score) => total + pick(score), 0);
  const closureTotal = sumOf((s) => s.closureTotal);
  const restTotal = sumOf((s) => s.restTotal);
  return {
    items: scores.length,
    duration: sumOf((s) => s.duration),
    openR0: weightedMean(scores, (s) => s.openR0) ?? 0,
    openR: weightedMean(scores, (s) => s.openR) ?? 0,
    bestLagMs: (argmax(rCurve) - MAX_LAG_STEPS) * GRID_STEP_S * 1000,
    rCurve,
    roundAuc: auc(
      scores.flatMap((s) => s.roundPositives),
      scores.flatMap((s) => s.roundNegatives),
    ),
    closureRate: closureTotal ? sumOf((s) => s.closureHits) / closureTotal : null,
    restRate: restTotal ? sumOf((s) => s.restHits) / restTotal : null,
    jitter: weightedMean(scores, (s) => s.jitter),
    fricativeAuc: auc(
      scores.flatMap((s) => s.fricativePositives),
      scores.flatMap((s) => s.fricativeNegatives),
    ),
  };
}
