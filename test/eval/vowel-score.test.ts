import { describe, expect, it } from 'vitest';
import type { PhoneInterval, Track, VisemeClass } from '../../eval/lib/score.js';
import {
  MIN_VOWEL_SEGMENT_S,
  poolVowelSegments,
  predictVowel,
  scoreVowelItem,
  VOWEL_CLASSES,
  VOWEL_IDENTITY_PHONES,
  vowelClassOf,
  type VowelClass,
  type VowelLabelledItem,
  type VowelSegment,
} from '../../eval/lib/vowel-score.js';
import { linearMixTrack, volumeBaselineTrack, wawaTrack } from '../../eval/lib/systems.js';

function labels(spec: [number, string, VisemeClass, string?][]): PhoneInterval[] {
  let start = 0;
  return spec.map(([duration, phone, viseme, sourcePhone]) => {
    const interval = { start, end: start + duration, phone, viseme, sourcePhone: sourcePhone ?? phone };
    start += duration;
    return interval;
  });
}

/** A made-up SAMPA item: silence, /a/ 120 ms, /m/, /i/ 100 ms, /@/ 100 ms (schwa), /u/ 50 ms (too short), /o/, silence. */
const ITEM: VowelLabelledItem = {
  id: 'es_test_01',
  duration: 1,
  phoneSetName: 'mbrola-sampa',
  phoneSet: { vowels: new Set(['a', 'i', '@', 'u', 'o']), fricatives: new Set() },
  labels: labels([
    [0.2, '_', 'sil'],
    [0.12, 'a', 'open'],
    [0.08, 'm', 'closed'],
    [0.1, 'i', 'other'],
    [0.1, '@', 'other'],
    [0.05, 'u', 'round'],
    [0.15, 'o', 'round'],
    [0.2, '_', 'sil'],
  ]),
};

/** A 100 Hz track (frame k ends at 0.01·k s) whose channel `which(t)` is 1 and the others 0. */
function oneHotTrack(duration: number, which: (t: number) => VowelClass | null): Track {
  const count = Math.round(duration * 100);
  const times = Float64Array.from({ length: count }, (_, k) => (k + 1) * 0.01);
  const vowels = Object.fromEntries(
    VOWEL_CLASSES.map((c) => [c, Float64Array.from(times, (t) => (which(t) === c ? 1 : 0))]),
  ) as Record<VowelClass, Float64Array>;
  const zeros = new Float64Array(count);
  return { times, kiss: zeros, lipsClosed: zeros, mouthOpen: zeros, vowels };
}

describe('vowel classes of phones', () => {
  it("follow the issue's mapping in every phone set, with schwa, r-coloured vowels and other diphthongs left out", () => {
    const radio = VOWEL_IDENTITY_PHONES['festival-radio'];
    const classOf = (phone: string, table = radio, sourcePhone = phone) =>
      vowelClassOf({ start: 0, end: 0.1, phone, sourcePhone, viseme: 'other' }, table);
    expect(['aa', 'ae', 'ah', 'eh', 'ey', 'ih', 'iy', 'uh', 'uw', 'ao', 'ow'].map((p) => classOf(p))).toEqual([
      'a',
      'a',
      'a',
      'e',
      'e',
      'i',
      'i',
      'u',
      'u',
      'o',
      'o',
    ]);
    expect(['ax', 'er', 'axr', 'ay', 'aw', 'oy'].map((p) => classOf(p))).toEqual([null, null, null, null, null, null]);
    const sampa = VOWEL_IDENTITY_PHONES['mbrola-sampa'];
    expect(['A', '{', 'V', 'E', 'EI', 'I', 'i', 'U', 'u', 'O', '@U'].map((p) => classOf(p, sampa))).toEqual([
      'a',
      'a',
      'a',
      'e',
      'e',
      'i',
      'i',
      'u',
      'u',
      'o',
      'o',
    ]);
    expect(['a', 'e', 'i', 'o', 'u', '@', 'r=', 'AI', 'aU'].map((p) => classOf(p, sampa))).toEqual([
      'a',
      'e',
      'i',
      'o',
      'u',
      null,
      null,
      null,
      null,
    ]);
  });

  it('read ARPAbet items by their lexical phone (column 4), which tells the schwa from the vowel of "nut"', () => {
    const arpabet = VOWEL_IDENTITY_PHONES['arpabet'];
    const interval = (sourcePhone: string) => ({
      start: 0,
      end: 0.1,
      phone: 'AH',
      sourcePhone,
      viseme: 'open' as const,
    });
    expect(vowelClassOf(interval('ah'), arpabet)).toBe('a');
    expect(vowelClassOf(interval('ax'), arpabet)).toBeNull();
  });

  it(`count segments of at least ${MIN_VOWEL_SEGMENT_S * 1000} ms only, and none of an unknown phone set`, () => {
    const sampa = VOWEL_IDENTITY_PHONES['mbrola-sampa'];
    expect(vowelClassOf({ start: 1, end: 1.06, phone: 'a', viseme: 'open' }, sampa)).toBe('a');
    expect(vowelClassOf({ start: 1, end: 1.059, phone: 'a', viseme: 'open' }, sampa)).toBeNull();
    expect(vowelClassOf({ start: 1, end: 1.2, phone: 'a', viseme: 'open' }, undefined)).toBeNull();
  });
});

describe('the vowel prediction of one segment', () => {
  it('is the argmax of the five means, or none when every mean is below 0.05', () => {
    expect(predictVowel([0.1, 0.3, 0.2, 0.05, 0])).toBe('i');
    expect(predictVowel([0.049, 0.04, 0, 0, 0.01])).toBe('none');
    expect(predictVowel([0.2, 0.2, 0, 0, 0])).toBe('a');
  });
});

describe('scoreVowelItem', () => {
  it('scores the middle half of each classed segment: the right vowel there counts, whatever happens at the edges', () => {
    // Every classed segment shows its vowel from 20 % to 80 % of its length only, /e/ elsewhere.
    const truth = (t: number): VowelClass | null => {
      for (const l of ITEM.labels) {
        const c = vowelClassOf(l, VOWEL_IDENTITY_PHONES['mbrola-sampa']);
        if (c && t >= l.start + 0.2 * (l.end - l.start) && t < l.end - 0.2 * (l.end - l.start)) return c;
      }
      return 'e';
    };
    const segments = scoreVowelItem(ITEM, oneHotTrack(1, truth));
    expect(segments.map((s) => [s.phone, s.truth, s.predicted])).toEqual([
      ['a', 'a', 'a'],
      ['i', 'i', 'i'],
      ['o', 'o', 'o'],
    ]);
    // The /a/ spans 0.2–0.32 s: its middle half 0.23–0.29 s holds grid points 0.235 … 0.285 (6 of them).
    expect(segments[0]?.means).toEqual([1, 0, 0, 0, 0]);
  });

  it('counts a silent prediction as none and a wrong vowel as itself', () => {
    const segments = scoreVowelItem(
      ITEM,
      oneHotTrack(1, (t) => (t < 0.5 ? null : 'u')),
    );
    expect(segments.map((s) => s.predicted)).toEqual(['none', 'none', 'u']);
  });

  it('scores an item heard after a lead-in (warm20) from the item’s start on', () => {
    // 2 s of lead-in showing /u/ everywhere, then the item's track as above (u from 0.5 s on).
    const item = oneHotTrack(1, (t) => (t < 0.5 ? null : 'u'));
    const lead = oneHotTrack(2, () => 'u');
    const join = (a: ArrayLike<number>, b: ArrayLike<number>) =>
      Float64Array.from([...Array.from(a), ...Array.from(b)]);
    const vowels = Object.fromEntries(VOWEL_CLASSES.map((c) => [c, join(lead.vowels![c], item.vowels![c])])) as Record<
      VowelClass,
      Float64Array
    >;
    const zeros = new Float64Array(300);
    const track = {
      times: join(
        lead.times,
        Float64Array.from(item.times, (t) => t + 2),
      ),
      kiss: zeros,
      lipsClosed: zeros,
      mouthOpen: zeros,
      vowels,
    };
    const segments = scoreVowelItem({ ...ITEM, leadInSeconds: 2 }, track);
    expect(segments.map((s) => s.predicted)).toEqual(['none', 'none', 'u']);
  });

  it('refuses a track without vowel channels', () => {
    const { vowels: _vowels, ...plain } = oneHotTrack(1, () => 'a');
    void _vowels;
    expect(() => scoreVowelItem(ITEM, plain)).toThrow(/^lipsync-live: the track of es_test_01 has no vowel channels/);
  });
});

describe('poolVowelSegments', () => {
  const segment = (truth: VowelClass, predicted: VowelSegment['predicted']): VowelSegment => ({
    start: 0,
    end: 0.1,
    phone: truth,
    truth,
    means: [0, 0, 0, 0, 0],
    predicted,
  });

  it('gives accuracy, balanced accuracy over the classes that occur, recall per class and the confusion matrix', () => {
    const score = poolVowelSegments([
      segment('a', 'a'),
      segment('a', 'a'),
      segment('a', 'a'),
      segment('a', 'o'),
      segment('i', 'e'),
      segment('i', 'i'),
      segment('o', 'none'),
    ]);
    expect(score.segments).toBe(7);
    expect(score.accuracy).toBeCloseTo(4 / 7, 12);
    // Recall a 3/4, i 1/2, o 0; u and e do not occur and do not count.
    expect(score.recall).toEqual({ a: 0.75, i: 0.5, u: null, e: null, o: 0 });
    expect(score.balancedAccuracy).toBeCloseTo((0.75 + 0.5 + 0) / 3, 12);
    expect(score.confusion.a).toEqual({ a: 3, i: 0, u: 0, e: 0, o: 1, none: 0 });
    expect(score.confusion.i).toEqual({ a: 0, i: 1, u: 0, e: 1, o: 0, none: 0 });
    expect(score.confusion.o.none).toBe(1);
  });

  it('is null without segments', () => {
    const score = poolVowelSegments([]);
    expect([score.accuracy, score.balancedAccuracy]).toEqual([null, null]);
  });
});

describe('the vowel channels of the baselines', () => {
  const track: Track = {
    times: Float64Array.of(0.01, 0.02, 0.03),
    kiss: Float64Array.of(0, 1, 0.5),
    lipsClosed: Float64Array.of(0, 0, 1),
    mouthOpen: Float64Array.of(1, 0, 0.5),
  };

  it('linear mix: the VRM rig before issue 14 (aa = mouthOpen − 0.6·kiss, ou = 0.9·kiss − 0.3·mouthOpen, …)', () => {
    const v = linearMixTrack(track).vowels as Record<VowelClass, Float64Array>;
    expect(Array.from(v.a)).toEqual([1, 0, 0.5 - 0.3]);
    expect(Array.from(v.u)).toEqual([0, 0.9, Math.max(0, 0.45 - 0.15)]);
    expect(Array.from(v.e).map((x) => Math.round(x * 1e12) / 1e12)).toEqual([0.4, 0, 0.3]);
    expect(Array.from(v.o)).toEqual([0.5, 0.6, 0.3 + 0.25]);
  });

  it('volume: aa alone follows the volume mouth, the other four stay 0', () => {
    const samples = Float32Array.from({ length: 4800 }, (_, i) => 0.3 * Math.sin(i / 5));
    const volume = volumeBaselineTrack({ sampleRate: 48000, samples });
    expect(Array.from(volume.vowels?.a ?? [])).toEqual(Array.from(volume.mouthOpen));
    for (const c of ['i', 'u', 'e', 'o'] as const) expect(volume.vowels?.[c].every((x) => x === 0)).toBe(true);
  });

  it('wawa-lipsync: 1 on the frames of the matching Oculus vowel viseme (aa E I O U), 0 on consonants', () => {
    const wawa = wawaTrack([0.1, 0.2, 0.3, 0.4], ['viseme_aa', 'viseme_E', 'viseme_PP', 'viseme_U']);
    expect(Array.from(wawa.vowels?.a ?? [])).toEqual([1, 0, 0, 0]);
    expect(Array.from(wawa.vowels?.e ?? [])).toEqual([0, 1, 0, 0]);
    expect(Array.from(wawa.vowels?.u ?? [])).toEqual([0, 0, 0, 1]);
  });
});
