/**
 * `npm run eval:ablation`: what each mechanism of the `default` model is worth. Scores `default` as it is
 * and with one mechanism switched off at a time (by overriding its constants in DEFAULT_MODEL_TUNING),
 * on the original files, with white noise at 20 dB SNR and with every frequency raised by 20 % (a shorter
 * vocal tract). Prints a Markdown table on stdout.
 *
 * Options: --corpus DIR (default eval/corpus), --variants a,b (default orig,white20,formants120).
 */
import { fileURLToPath } from 'node:url';
import { DEFAULT_MODEL_TUNING } from '../src/core/default-model.js';
import type { LipSyncOptions } from '../src/core/index.js';
import { loadCorpus, readVisemeTable } from './lib/corpus.js';
import { makeVariant, scoreSystem, type VariantName } from './lib/evaluate.js';
import { engineTrack } from './lib/systems.js';

const EVAL_DIR = fileURLToPath(new URL('.', import.meta.url));

/** Each ablation: what is switched off, and the constants that switch it off. */
const ABLATIONS: readonly {
  name: string;
  overrides: Partial<Record<keyof typeof DEFAULT_MODEL_TUNING, unknown>>;
  options?: LipSyncOptions;
}[] = [
  { name: 'default (all mechanisms)', overrides: {} },
  { name: 'γ fixed at 1 instead of estimated from the voice', overrides: {}, options: { vocalTract: 1 } },
  { name: 'no first-formant weight', overrides: { f1Floor: 1 } },
  { name: 'jaw weight without the vowel openness (bands only)', overrides: { vowelJawShare: 0 } },
  { name: 'no reverberation closure', overrides: { closureDipStartDb: 1e9 } },
  { name: 'no fricative jaw floor (a sibilant may close the mouth)', overrides: { fricativeJawFloor: 0 } },
  { name: 'no relative gate (peak assumption, 35 dB rule)', overrides: { initialPeakDb: -200, relativeGateDb: 200 } },
  { name: 'no noise-floor gate', overrides: { gateLowDb: -200, gateHighDb: -190 } },
  {
    name: 'no voicing rule after a pause (mouth opens on a voiceless onset)',
    overrides: { voicedLevelStartDb: -200, voicedBalanceStartDb: -200 },
  },
  { name: 'kiss without the low-F1 weight', overrides: { kissF1StartDb: 200 } },
  {
    name: 'kiss without the formant lowering (band balance alone, over 12 dB)',
    overrides: { kissFormantWeights: [0, 0, 0], roundSpanDb: 12 },
  },
  { name: 'kiss without the jaw-band level factor', overrides: { kissLevelGain: 0 } },
  { name: 'kiss without the running rounding reference (fixed at 20 dB)', overrides: { roundAdaptDbPerS: 0 } },
  { name: '32 ms window instead of 16 ms', overrides: { windowMs: 32 } },
];

function argument(name: string, fallback: string): string {
  const at = process.argv.indexOf(name);
  return at >= 0 && process.argv[at + 1] ? (process.argv[at + 1] as string) : fallback;
}

const corpusDir = argument('--corpus', `${EVAL_DIR}corpus`);
const variants = argument('--variants', 'orig,white20,formants120').split(',') as VariantName[];
const corpus = loadCorpus(corpusDir, readVisemeTable(`${EVAL_DIR}visemes.json`));
const tuning = DEFAULT_MODEL_TUNING as unknown as Record<string, unknown>;
const original = { ...tuning };
const fmt = (value: number | null) => (value === null ? '–' : value.toFixed(2));

console.log(`| ablation | variant | open_r | open_r0 | lag | round_auc | closure | rest | jitter | fricative_auc |`);
console.log(`|---|---|---|---|---|---|---|---|---|---|`);
for (const ablation of ABLATIONS) {
  Object.assign(tuning, original, ablation.overrides);
  for (const variant of variants) {
    const items = variant === 'orig' ? corpus.items : makeVariant(corpus.items, variant);
    const tracks = items.map((item) => engineTrack(item, { preset: 'default', ...ablation.options }));
    const { pooled: p } = scoreSystem('default', ablation.name, items, tracks, corpus.visemes.targets);
    console.log(
      `| ${ablation.name} | ${variant} | ${fmt(p.openR)} | ${fmt(p.openR0)} | ${p.bestLagMs >= 0 ? '+' : ''}${p.bestLagMs} ms | ${fmt(p.roundAuc)} | ${fmt(p.closureRate)} | ${fmt(p.restRate)} | ${fmt(p.jitter)} | ${fmt(p.fricativeAuc)} |`,
    );
  }
  process.stderr.write(`eval:ablation: ${ablation.name} done\n`);
}
Object.assign(tuning, original);
