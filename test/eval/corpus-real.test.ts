import { readFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { describe, expect, it } from 'vitest';
import { loadCorpus, type CorpusItem } from '../../eval/lib/corpus.js';

// The committed recorded sample's wideband copies (eval/build-corpus-real.py): each en_astwb_* item must be the 16 kHz
// edition of the same recording as its en_astdev_* item, with that item's phones re-timed, as its README says.
const dir = fileURLToPath(new URL('../../eval/corpus-real/', import.meta.url));
const corpus = loadCorpus(dir);
const byId = new Map(corpus.items.map((item) => [item.id, item]));
const wideband = corpus.items.filter((item) => item.id.startsWith('en_astwb_'));
const entries = JSON.parse(readFileSync(`${dir}corpus.json`, 'utf8')) as { id: string; voice: string; sr: number }[];

/** Normalised cross-correlation of the wideband item's pairwise means (a half-rate copy) with the 8 kHz item. */
function correlation(wide: Float32Array, narrow: Float32Array, lag: number): number {
  let product = 0;
  let wideEnergy = 0;
  let narrowEnergy = 0;
  const n = Math.min(narrow.length, wide.length >> 1);
  for (let k = Math.max(0, -lag); k < Math.min(n, n - lag); k++) {
    const half = ((wide[2 * (k + lag)] as number) + (wide[2 * (k + lag) + 1] as number)) / 2;
    product += half * (narrow[k] as number);
    wideEnergy += half * half;
    narrowEnergy += (narrow[k] as number) ** 2;
  }
  return product / Math.sqrt(wideEnergy * narrowEnergy);
}

const speechRows = (item: CorpusItem) => item.labels.filter((phone) => phone.phone !== 'SIL');

describe('eval/corpus-real: the wideband copies of the telephone prompts', () => {
  it('has one 16 kHz copy, voice asterisk-allison-g722, for each of the eight 8 kHz prompts', () => {
    const narrow = corpus.items.filter((item) => item.id.startsWith('en_astdev_'));
    expect(narrow).toHaveLength(8);
    expect(wideband.map((item) => item.id.replace('en_astwb_', 'en_astdev_')).sort()).toEqual(
      narrow.map((item) => item.id).sort(),
    );
    for (const item of wideband) {
      expect(item.sampleRate, item.id).toBe(16000);
      expect(entries.find((entry) => entry.id === item.id)).toMatchObject({
        voice: 'asterisk-allison-g722',
        sr: 16000,
      });
    }
  });

  it.each(wideband.map((item) => [item.id, item] as const))(
    '%s is the same recording as its 8 kHz prompt (twice its samples, lined up within 1 ms)',
    (_, item) => {
      const narrow = byId.get(item.id.replace('en_astwb_', 'en_astdev_')) as CorpusItem;
      expect(narrow.sampleRate).toBe(8000);
      expect(item.samples.length).toBe(2 * narrow.samples.length);
      // G.722 inverts some files' polarity: the peak is sought in magnitude, over ±2 ms (±16 samples at 8 kHz).
      let best = 0;
      let bestLag = 0;
      for (let lag = -16; lag <= 16; lag++) {
        const r = Math.abs(correlation(item.samples, narrow.samples, lag));
        if (r > best) [best, bestLag] = [r, lag];
      }
      expect(Math.abs(bestLag), 'offset in 8 kHz samples').toBeLessThanOrEqual(8);
      expect(best).toBeGreaterThan(0.6);
    },
  );

  it.each(wideband.map((item) => [item.id, item] as const))(
    '%s carries its 8 kHz prompt’s phones, re-timed, from 0 to the end of the file',
    (_, item) => {
      const narrow = byId.get(item.id.replace('en_astwb_', 'en_astdev_')) as CorpusItem;
      const strip = (rows: ReturnType<typeof speechRows>) =>
        rows.map(({ phone, sourcePhone, viseme }) => ({ phone, sourcePhone, viseme }));
      expect(strip(speechRows(item))).toEqual(strip(speechRows(narrow)));
      expect(item.labels[0]?.start).toBe(0);
      expect(item.labels.at(-1)?.end).toBeCloseTo(item.duration, 3);
      for (let k = 1; k < item.labels.length; k++) {
        expect(item.labels[k]?.start).toBeCloseTo(item.labels[k - 1]?.end as number, 6);
        expect((item.labels[k]?.end as number) > (item.labels[k]?.start as number)).toBe(true);
      }
    },
  );
});
