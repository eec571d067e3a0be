import { readFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { describe, expect, it } from 'vitest';
import { DEFAULT_PRESET, PRESET_NAMES, type PresetName } from '../../src/core/index.js';
import { loadCorpus, readVisemeTable } from '../../eval/lib/corpus.js';
import {
  COMMITTED_CORPORA,
  measurePreset,
  REGRESSION_VARIANTS,
  type ThresholdsFile,
} from '../../eval/lib/regression.js';

const evalDir = fileURLToPath(new URL('../../eval/', import.meta.url));
const sharedVisemes = readVisemeTable(`${evalDir}visemes.json`);

// The synthetic committed corpus (eval/corpus) and the committed recorded-speech sample (eval/corpus-real).
describe.each(COMMITTED_CORPORA)('accuracy on eval/%s does not regress', (folder, thresholdsName) => {
  const corpus = loadCorpus(`${evalDir}${folder}`, folder === 'corpus' ? sharedVisemes : undefined);
  const visemes = corpus.visemes;
  const file = JSON.parse(readFileSync(`${evalDir}${thresholdsName}`, 'utf8')) as ThresholdsFile;

  it('has thresholds for the default preset', () => {
    expect(Object.keys(file.presets), 'run `npm run eval -- --write-thresholds`').toContain(DEFAULT_PRESET);
  });

  const presets = [...new Set<PresetName>([DEFAULT_PRESET, ...PRESET_NAMES])].filter((name) => file.presets[name]);
  it.each(presets)(
    `preset %s stays at or above eval/${thresholdsName}`,
    (preset) => {
      const measured = measurePreset(corpus.items, visemes, preset, REGRESSION_VARIANTS);
      for (const variant of REGRESSION_VARIANTS) {
        const floor = file.presets[preset]?.[variant];
        const score = measured[variant];
        expect(floor, `${preset}/${variant} thresholds`).toBeDefined();
        if (!floor || !score) continue;
        const where = `${preset} on ${variant}`;
        expect(score.openR, `${where}: open_r`).toBeGreaterThanOrEqual(floor.openR);
        expect(score.openR0, `${where}: open_r0`).toBeGreaterThanOrEqual(floor.openR0);
        expect(score.roundAuc ?? 0, `${where}: round_auc`).toBeGreaterThanOrEqual(floor.roundAuc);
        expect(score.closureRate ?? 0, `${where}: closure_rate`).toBeGreaterThanOrEqual(floor.closureRate);
        expect(score.restRate ?? 0, `${where}: rest_rate`).toBeGreaterThanOrEqual(floor.restRate);
        expect(score.fricativeAuc ?? 0, `${where}: fricative_auc`).toBeGreaterThanOrEqual(floor.fricativeAuc);
        expect(score.bestLagMs, `${where}: best lag (ms)`).toBeLessThanOrEqual(floor.maxLagMs);
        expect(score.jitter ?? 0, `${where}: jitter`).toBeGreaterThanOrEqual(floor.jitter[0]);
        expect(score.jitter ?? 0, `${where}: jitter`).toBeLessThanOrEqual(floor.jitter[1]);
        // A preset whose frames carry vowel weights has a floor for them; one without has none and gives none.
        if (floor.vowelBalanced === undefined) expect(score.vowelBalanced, `${where}: vowels`).toBeNull();
        else expect(score.vowelBalanced ?? 0, `${where}: vowel balanced`).toBeGreaterThanOrEqual(floor.vowelBalanced);
      }
    },
    60_000,
  );
});
