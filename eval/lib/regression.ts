import { PRESET_NAMES, type PresetName } from '../../src/core/index.js';
import type { CorpusItem, VisemeTable } from './corpus.js';
import { makeVariant, scoreVowels, summarise, type VariantName } from './evaluate.js';
import { scoreItem, type PooledScore } from './score.js';
import { engineTrack } from './systems.js';

/** Variants the regression test measures. */
export const REGRESSION_VARIANTS: readonly VariantName[] = ['orig', '48k', 'white20', 'formants120'];
/** How far below the measured value a "higher is better" threshold sits. */
export const REGRESSION_MARGIN = 0.02;

/** The committed corpora the regression test covers (folder under eval/) and their thresholds files. */
export const COMMITTED_CORPORA: readonly (readonly [string, string])[] = [
  ['corpus', 'baseline-thresholds.json'],
  ['corpus-real', 'baseline-thresholds-real.json'],
];
/** How far the pooled lag may move later than measured, in ms. */
export const REGRESSION_LAG_MARGIN_MS = 10;
/** Jitter may move this far (ratio) either way from the measured value. */
export const REGRESSION_JITTER_MARGIN = 0.1;

/** Lower bounds (and a lag / jitter band) for one preset on one variant. */
export interface Thresholds {
  /** Minimum pooled open_r. */
  openR: number;
  /** Minimum pooled open_r0. */
  openR0: number;
  /** Minimum pooled round_auc. */
  roundAuc: number;
  /** Minimum pooled closure_rate. */
  closureRate: number;
  /** Minimum pooled rest_rate. */
  restRate: number;
  /** Minimum pooled fricative_auc. */
  fricativeAuc: number;
  /** Maximum pooled best lag in ms. */
  maxLagMs: number;
  /** Allowed pooled jitter range [min, max]. */
  jitter: [number, number];
  /** Minimum vowel-identity balanced accuracy (issue 14), for presets whose frames carry vowel weights. */
  vowelBalanced?: number;
}

/** A preset's pooled scores on one variant, with its vowel-identity balanced accuracy (null without vowels). */
export type MeasuredScore = PooledScore & { readonly vowelBalanced: number | null };

/** The committed thresholds file (eval/baseline-thresholds.json). */
export interface ThresholdsFile {
  /** What the file is. */
  doc: string;
  /** Corpus folder relative to the repository. */
  corpus: string;
  /** Per preset, per variant. */
  presets: Record<string, Record<string, Thresholds>>;
}

/** Scores one preset on the given variants of a corpus, pooled. */
export function measurePreset(
  items: readonly CorpusItem[],
  visemes: VisemeTable,
  preset: PresetName,
  variants: readonly VariantName[] = REGRESSION_VARIANTS,
): Record<string, MeasuredScore> {
  const out: Record<string, MeasuredScore> = {};
  for (const variant of variants) {
    const variantItems = variant === 'orig' ? [...items] : makeVariant(items, variant);
    const tracks = variantItems.map((item) => engineTrack(item, { preset }));
    const scores = variantItems.map((item, index) => scoreItem(item, tracks[index]!, visemes.targets));
    const vowelBalanced = scoreVowels(variantItems, tracks)?.pooled.balancedAccuracy ?? null;
    out[variant] = { ...summarise(variantItems, scores).pooled, vowelBalanced };
  }
  return out;
}

const floor2 = (value: number | null) => (value === null ? 0 : Math.floor((value - REGRESSION_MARGIN) * 100) / 100);

/** Thresholds a little below what was measured. */
export function thresholdsFrom(measured: MeasuredScore): Thresholds {
  const jitter = measured.jitter ?? 0;
  return {
    openR: floor2(measured.openR),
    openR0: floor2(measured.openR0),
    roundAuc: floor2(measured.roundAuc),
    closureRate: floor2(measured.closureRate),
    restRate: floor2(measured.restRate),
    fricativeAuc: floor2(measured.fricativeAuc),
    maxLagMs: measured.bestLagMs + REGRESSION_LAG_MARGIN_MS,
    jitter: [
      Math.floor((jitter - REGRESSION_JITTER_MARGIN) * 100) / 100,
      Math.ceil((jitter + REGRESSION_JITTER_MARGIN) * 100) / 100,
    ],
    ...(measured.vowelBalanced !== null ? { vowelBalanced: floor2(measured.vowelBalanced) } : {}),
  };
}

/**
 * Measures every preset and returns a thresholds file for a committed corpus.
 *
 * @param corpus - Its folder relative to the repository, written into the file (`eval/corpus`, `eval/corpus-real`).
 */
export function buildThresholdsFile(
  items: readonly CorpusItem[],
  visemes: VisemeTable,
  corpus = 'eval/corpus',
): ThresholdsFile {
  const presets: Record<string, Record<string, Thresholds>> = {};
  for (const preset of PRESET_NAMES) {
    const measured = measurePreset(items, visemes, preset);
    presets[preset] = Object.fromEntries(Object.entries(measured).map(([v, p]) => [v, thresholdsFrom(p)]));
  }
  return {
    doc:
      `Regression floor for test/eval/regression.test.ts: per preset and variant of ${corpus}, the pooled scores ` +
      `measured minus ${REGRESSION_MARGIN} (vowel-identity balanced accuracy too, where the preset has vowels), the lag plus ${REGRESSION_LAG_MARGIN_MS} ms, jitter ±${REGRESSION_JITTER_MARGIN}. ` +
      'Regenerate with `npm run eval -- --write-thresholds` after an intended change, and say why in the commit.',
    corpus,
    presets,
  };
}
