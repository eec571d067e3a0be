import { describe, expect, it } from 'vitest';
import {
  auc,
  FAR_LAG_MS,
  farLagItems,
  gridLength,
  gridTargets,
  gridTime,
  holdOnGrid,
  pearson,
  poolScores,
  scoreItem,
  withoutLeadIn,
  type ItemScore,
  type LabelledItem,
  type PhoneInterval,
  type Track,
  type VisemeClass,
  type VisemeTarget,
} from '../../eval/lib/score.js';

const TARGETS: Record<VisemeClass, VisemeTarget> = {
  sil: { kiss: 0, jaw: 0, closed: 0 },
  closed: { kiss: 0, jaw: 0, closed: 1 },
  labiodental: { kiss: 0, jaw: 0.1, closed: 0.5 },
  round: { kiss: 1, jaw: 0.2, closed: 0 },
  open_round: { kiss: 0.5, jaw: 0.7, closed: 0 },
  open: { kiss: 0, jaw: 1, closed: 0 },
  other: { kiss: 0, jaw: 0.35, closed: 0 },
};

function labels(spec: [number, string, VisemeClass][]): PhoneInterval[] {
  let start = 0;
  return spec.map(([duration, phone, viseme]) => {
    const interval = { start, end: start + duration, phone, viseme };
    start += duration;
    return interval;
  });
}

/** A made-up utterance: "bab usmi o" with silences, in a SAMPA-like phone set. */
const ITEM: LabelledItem = {
  id: 'test_01',
  duration: 2,
  labels: labels([
    [0.3, '_', 'sil'],
    [0.07, 'b', 'closed'],
    [0.13, 'a', 'open'],
    [0.06, 'b', 'closed'],
    [0.14, 'u', 'round'],
    [0.1, 's', 'other'],
    [0.08, 'm', 'closed'],
    [0.12, 'i', 'other'],
    [0.1, 'f', 'labiodental'],
    [0.15, 'O', 'open_round'],
    [0.11, 'a', 'open'],
    [0.54, '_', 'sil'],
  ]),
  phoneSet: { vowels: new Set(['a', 'u', 'i', 'O']), fricatives: new Set(['s', 'f']) },
};

/** The item's own targets as a prediction, one frame per grid point, delayed by `delay` s. */
function targetTrack(item: LabelledItem, delay = 0): Track {
  const grid = gridTargets(item, TARGETS);
  const times = Float64Array.from(grid.jaw, (_, k) => gridTime(k) + delay);
  return { times, kiss: grid.kiss, lipsClosed: grid.closed, mouthOpen: grid.jaw };
}

function constantTrack(item: LabelledItem, value: number): Track {
  const n = gridLength(item.duration);
  const times = Float64Array.from({ length: n }, (_, k) => gridTime(k));
  const values = new Float64Array(n).fill(value);
  return { times, kiss: values, lipsClosed: values, mouthOpen: values };
}

describe('scorer building blocks', () => {
  it('puts the grid at 5 ms + 10 ms steps inside the utterance', () => {
    expect(gridLength(2)).toBe(200);
    expect(gridLength(0.016)).toBe(2);
    expect(gridTime(0)).toBeCloseTo(0.005, 12);
    expect(gridTime(199)).toBeCloseTo(1.995, 12);
  });

  it('samples and holds the latest frame, 0 before the first', () => {
    const held = holdOnGrid([0.012, 0.03], [0.5, 0.9], 5);
    expect(Array.from(held)).toEqual([0, 0.5, 0.5, 0.9, 0.9]);
  });

  it('computes Pearson r and returns 0 for a constant', () => {
    expect(pearson([1, 2, 3], [2, 4, 6])).toBeCloseTo(1, 12);
    expect(pearson([1, 2, 3], [3, 2, 1])).toBeCloseTo(-1, 12);
    expect(pearson([1, 1, 1], [1, 2, 3])).toBe(0);
  });

  it('computes the AUC with ties counting half', () => {
    expect(auc([2, 3], [0, 1])).toBe(1);
    expect(auc([0], [1])).toBe(0);
    expect(auc([1, 1], [1, 1, 1])).toBe(0.5);
    expect(auc([1, 2], [1])).toBe(0.75);
    expect(auc([], [1])).toBeNull();
  });
});

describe('scoreItem', () => {
  it('gives the targets themselves open_r 1 at lag 0, closure 1, rest 1 and AUC 1', () => {
    const score = scoreItem(ITEM, targetTrack(ITEM), TARGETS);
    expect(score.openR).toBeCloseTo(1, 12);
    expect(score.openR0).toBeCloseTo(1, 12);
    expect(score.bestLagMs).toBe(0);
    expect(score.closureTotal).toBe(3);
    expect(score.closureRate).toBe(1);
    expect(score.restTotal).toBeGreaterThan(0);
    expect(score.restRate).toBe(1);
    expect(score.roundAuc).toBe(1);
    expect(score.jitter).toBeCloseTo(1, 12);
  });

  it('gives a constant prediction AUC 0.5 and r 0', () => {
    const score = scoreItem(ITEM, constantTrack(ITEM, 0.4), TARGETS);
    expect(score.roundAuc).toBe(0.5);
    expect(score.fricativeAuc).toBe(0.5);
    expect(score.openR).toBe(0);
    expect(score.jitter).toBe(0);
    expect(score.restRate).toBe(0);
  });

  it('reports best_lag +50 ms for a prediction 50 ms late, −30 ms for one 30 ms early', () => {
    const late = scoreItem(ITEM, targetTrack(ITEM, 0.05), TARGETS);
    expect(late.bestLagMs).toBe(50);
    expect(late.openR).toBeCloseTo(1, 12);
    expect(late.openR0).toBeLessThan(0.9);
    expect(late.roundAuc).toBe(1);
    const early = scoreItem(ITEM, targetTrack(ITEM, -0.03), TARGETS);
    expect(early.bestLagMs).toBe(-30);
  });

  it('counts only /p b m/ intervals of at least 30 ms and uses half the open-vowel median', () => {
    const short: LabelledItem = {
      ...ITEM,
      labels: labels([
        [0.3, '_', 'sil'],
        [0.02, 'b', 'closed'],
        [0.2, 'a', 'open'],
        [0.05, 'm', 'closed'],
        [0.2, 'a', 'open'],
        [1.23, '_', 'sil'],
      ]),
    };
    // mouthOpen 0.6 in the vowels and 0.31 in the /m/: 0.31 > 0.6 / 2, so the /m/ did not close.
    const track = targetTrack(short);
    const open = Float64Array.from(track.mouthOpen, (v) => (v === 1 ? 0.6 : 0.31));
    const score = scoreItem(short, { ...track, mouthOpen: open }, TARGETS);
    expect(score.closureTotal).toBe(1);
    expect(score.closureRate).toBe(0);
  });

  it('does not score rest in the first 100 ms of the file nor 150 ms after speech', () => {
    const track = targetTrack(ITEM);
    const open = Float64Array.from(track.mouthOpen);
    // Mouth still open for 140 ms after the last vowel ends at 1.36 s, and in the first 90 ms.
    for (let k = 0; k < open.length; k++) {
      const t = gridTime(k);
      if ((t >= 1.36 && t < 1.5) || t < 0.09) open[k] = 0.8;
    }
    const score = scoreItem(ITEM, { ...track, mouthOpen: open }, TARGETS);
    expect(score.restRate).toBe(1);
    for (let k = 0; k < open.length; k++) if (gridTime(k) >= 1.52 && gridTime(k) < 1.6) open[k] = 0.8;
    expect(scoreItem(ITEM, { ...track, mouthOpen: open }, TARGETS).restRate).toBeLessThan(1);
  });
});

describe('poolScores', () => {
  it('weights by duration and takes the pooled lag from the mean r(L) curve', () => {
    const long: LabelledItem = { ...ITEM, id: 'long', duration: 2 };
    const shortItem: LabelledItem = {
      ...ITEM,
      id: 'short',
      duration: 1.5,
      labels: ITEM.labels.map((phone, index, all) => (index === all.length - 1 ? { ...phone, end: 1.5 } : phone)),
    };
    const a = scoreItem(long, targetTrack(long, 0.05), TARGETS);
    const b = scoreItem(shortItem, constantTrack(shortItem, 0.3), TARGETS);
    const pooled = poolScores([a, b]);
    expect(pooled.items).toBe(2);
    expect(pooled.duration).toBeCloseTo(3.5, 12);
    expect(pooled.openR).toBeCloseTo((a.openR * 2 + b.openR * 1.5) / 3.5, 12);
    expect(pooled.bestLagMs).toBe(50);
    expect(pooled.closureRate).toBeCloseTo((a.closureHits + b.closureHits) / (a.closureTotal + b.closureTotal), 12);
  });
});

describe('lead-in (warm20)', () => {
  it('scores a track computed over a lead-in exactly as the item’s own track', () => {
    const own = targetTrack(ITEM, 0.02);
    const leadIn = 3.2;
    // Before the item: one second of frames the scorer may look at (the lag search) and more it must drop.
    const before = Float64Array.from({ length: 320 }, (_, k) => 0.005 + 0.01 * k);
    const junk = new Float64Array(before.length).fill(0.9);
    const join = (a: ArrayLike<number>, b: ArrayLike<number>) =>
      Float64Array.from([...Array.from(a), ...Array.from(b)]);
    const shifted: Track = {
      times: join(
        before,
        Float64Array.from(own.times, (t) => t + leadIn),
      ),
      kiss: join(junk, own.kiss),
      lipsClosed: join(junk, own.lipsClosed),
      mouthOpen: join(new Float64Array(before.length), own.mouthOpen),
    };
    const cut = withoutLeadIn(shifted, leadIn);
    expect(cut.times[0]).toBeCloseTo(before[220]! - leadIn, 9);
    const plain = scoreItem(ITEM, own, TARGETS);
    const warm = scoreItem({ ...ITEM, leadInSeconds: leadIn }, shifted, TARGETS);
    expect(warm.openR).toBeCloseTo(plain.openR, 9);
    expect(warm.bestLagMs).toBe(plain.bestLagMs);
    expect(warm.roundAuc).toBeCloseTo(plain.roundAuc as number, 9);
    expect(warm.closureRate).toBe(plain.closureRate);
    expect(withoutLeadIn(own, 0)).toBe(own);
  });
});

describe('farLagItems', () => {
  const score = (id: string, bestLagMs: number) => ({ id, bestLagMs }) as unknown as ItemScore;
  it('names the items whose best lag is 100 ms or more from the pooled one, farthest first', () => {
    const scores = [score('a', 20), score('b', -140), score('c', 120), score('d', 110), score('e', -70)];
    expect(FAR_LAG_MS).toBe(100);
    expect(farLagItems(scores, 20)).toEqual([
      { id: 'b', bestLagMs: -140 },
      { id: 'c', bestLagMs: 120 },
    ]);
    expect(farLagItems(scores, 20, 90)).toEqual([
      { id: 'b', bestLagMs: -140 },
      { id: 'c', bestLagMs: 120 },
      { id: 'd', bestLagMs: 110 },
      { id: 'e', bestLagMs: -70 },
    ]);
    expect(farLagItems([score('a', 20)], 20)).toEqual([]);
  });
});
