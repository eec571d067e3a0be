/**
 * `npm run eval`: scores every system on a phone-labelled corpus and its variants, prints the
 * tables (Markdown) on stdout, writes eval/results/NAME.json and NAME-mouth.svg. Progress on stderr.
 *
 * Options:
 *   --corpus DIR   corpus folder (default eval/corpus, the committed one)
 *   --out DIR      results folder (default eval/results)
 *   --no-wawa      skip wawa-lipsync in Chromium (it plays every file in real time)
 *   --variants a,b variants to run (default all: orig,44k1,48k,white20,speech20,formants85,formants120,
 *                  and the microphone and session variants laptop,reverb,talker20,up44k1,up48k,down8k,fast130,warm20,
 *                  which score only default, default (offline), paper and the volume baseline)
 *   --zero-phase   also score `default (zero-phase)`, a forward-backward alternative to the offline shift
 *   --plot ID      item drawn in the SVG (default: the first item)
 *   --rhubarb PATH also run this Rhubarb Lip Sync binary over every original item, with its phonetic recogniser and,
 *                  on English items, PocketSphinx, and score its mouth cues (eval/lib/rhubarb.ts); without it the
 *                  Rhubarb row says it is not re-measured
 *   --rhubarb-cache DIR  where Rhubarb's outputs are kept between runs (default eval/.rhubarb-cache, gitignored)
 *   --write-thresholds  only measure every preset on the committed corpus and rewrite
 *                  eval/baseline-thresholds.json (the regression floor of the tests)
 */
import { mkdirSync, writeFileSync } from 'node:fs';
import { basename, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { PRESET_NAMES } from '../src/core/index.js';
import { EvalError, loadCorpus, readVisemeTable, type CorpusItem } from './lib/corpus.js';
import {
  makeVariant,
  MIC_VARIANTS,
  runNodeSystems,
  scoreSystem,
  VARIANT_DOC,
  VARIANT_NAMES,
  GAMMA_GRID,
  type SystemResult,
  type VariantName,
} from './lib/evaluate.js';
import { mouthPlotSvg, type PlotSeries } from './lib/plot.js';
import { FAR_LAG_MS, farLagItems, gridLength, gridTargets, holdOnGrid, type PooledScore } from './lib/score.js';
import { WAWA_VISEME_WEIGHTS } from './lib/systems.js';
import {
  MIN_VOWEL_SEGMENT_S,
  VOWEL_CLASSES,
  VOWEL_PREDICTIONS,
  VOWEL_SILENT_LIMIT,
  type VowelScore,
} from './lib/vowel-score.js';
import { runWawa } from './lib/wawa.js';
import {
  checkRhubarb,
  QUOTED_RHUBARB,
  RHUBARB_EXTENDED_SHAPES,
  RHUBARB_MIN_RATE_HZ,
  RHUBARB_RECOGNISERS,
  RHUBARB_SHAPE_CLASS,
  RHUBARB_SHAPE_VOWEL,
  rhubarbResults,
} from './lib/rhubarb.js';
import { buildThresholdsFile, COMMITTED_CORPORA } from './lib/regression.js';

const EVAL_DIR = fileURLToPath(new URL('.', import.meta.url));

interface Args {
  corpus: string;
  out: string;
  wawa: boolean;
  variants: VariantName[];
  plot: string | null;
  writeThresholds: boolean;
  zeroPhase: boolean;
  rhubarb: string | null;
  rhubarbCache: string;
}

const USAGE = `usage: npm run eval -- [--corpus DIR] [--out DIR] [--no-wawa] [--variants LIST] [--plot ID] [--zero-phase]
                      [--rhubarb PATH] [--rhubarb-cache DIR] | --write-thresholds
  --corpus DIR         corpus folder (default eval/corpus)
  --out DIR            results folder (default eval/results)
  --no-wawa            skip wawa-lipsync in Chromium (it plays every file in real time)
  --variants LIST      comma-separated, default all: ${VARIANT_NAMES.join(',')}
  --plot ID            item drawn in the SVG (default: the first)
  --zero-phase         also score default (zero-phase)
  --rhubarb PATH       also score this Rhubarb Lip Sync binary (phonetic; PocketSphinx on English items)
  --rhubarb-cache DIR  Rhubarb's cached outputs (default eval/.rhubarb-cache)
  --write-thresholds   rewrite the regression floors from the committed corpora`;

function parseArgs(argv: string[]): Args {
  const args: Args = {
    corpus: join(EVAL_DIR, 'corpus'),
    out: join(EVAL_DIR, 'results'),
    wawa: true,
    variants: [...VARIANT_NAMES],
    plot: null,
    writeThresholds: false,
    zeroPhase: false,
    rhubarb: null,
    rhubarbCache: join(EVAL_DIR, '.rhubarb-cache'),
  };
  for (let i = 0; i < argv.length; i++) {
    const flag = argv[i] as string;
    const value = () => {
      const next = argv[++i];
      if (next === undefined) throw new EvalError(`${flag} needs a value`);
      return next;
    };
    if (flag === '--corpus') args.corpus = resolve(value());
    else if (flag === '--out') args.out = resolve(value());
    else if (flag === '--no-wawa') args.wawa = false;
    else if (flag === '--write-thresholds') args.writeThresholds = true;
    else if (flag === '--zero-phase') args.zeroPhase = true;
    else if (flag === '--plot') args.plot = value();
    else if (flag === '--rhubarb') args.rhubarb = resolve(value());
    else if (flag === '--rhubarb-cache') args.rhubarbCache = resolve(value());
    else if (flag === '--help' || flag === '-h') {
      process.stdout.write(`${USAGE}\n`);
      process.exit(0);
    } else if (flag === '--variants') {
      const names = value().split(',');
      for (const name of names) {
        if (!(VARIANT_NAMES as readonly string[]).includes(name)) {
          throw new EvalError(`unknown variant "${name}" (known: ${VARIANT_NAMES.join(', ')})`);
        }
      }
      args.variants = names as VariantName[];
    } else
      throw new EvalError(
        `unknown option "${flag}" (known: --corpus DIR, --out DIR, --no-wawa, --variants LIST, --plot ID, --zero-phase, --rhubarb PATH, --rhubarb-cache DIR, --write-thresholds, --help)`,
      );
  }
  if (!args.variants.includes('orig')) args.variants.unshift('orig');
  return args;
}

const fixed = (value: number | null, digits = 2) => (value === null ? '–' : value.toFixed(digits));
const lag = (ms: number) => `${ms > 0 ? '+' : ''}${ms.toFixed(0)} ms`;

function mainTable(
  results: readonly SystemResult[],
  pick: (result: SystemResult) => PooledScore = (r) => r.pooled,
): string {
  const lines = [
    '| system | open_r | open_r0 | lag | round_auc | closure | rest | jitter | fricative_auc |',
    '|---|---|---|---|---|---|---|---|---|',
  ];
  for (const result of results) {
    const p = pick(result);
    lines.push(
      `| ${result.system} | ${fixed(p.openR)} | ${fixed(p.openR0)} | ${lag(p.bestLagMs)} | ${fixed(p.roundAuc)} | ${fixed(p.closureRate)} | ${fixed(p.restRate)} | ${fixed(p.jitter)} | ${fixed(p.fricativeAuc)} |`,
    );
  }
  return lines.join('\n');
}

/** Rows of the main table for Rhubarb when no binary is given: the quoted figures, marked, or dashes. */
function rhubarbNotMeasuredRows(corpusName: string): string[] {
  const quoted = QUOTED_RHUBARB[corpusName];
  if (!quoted) return ['| Rhubarb (not re-measured: run with --rhubarb PATH) | – | – | – | – | – | – | – | – |'];
  return [
    `| ${quoted.system} | ${fixed(quoted.openR)} | – | ${lag(quoted.lagMs)} | ${fixed(quoted.roundAuc)} | ${fixed(quoted.closure)} | ${fixed(quoted.rest)} | ${fixed(quoted.jitter)} | – |`,
  ];
}

function groupTable(results: readonly SystemResult[], groups: readonly string[]): string {
  const lines = [
    `| system | ${groups.map((g) => `${g} open_r / closure / rest`).join(' | ')} |`,
    `|---|${groups.map(() => '---').join('|')}|`,
  ];
  for (const result of results) {
    const cells = groups.map((g) => {
      const p = result.groups[g];
      return p ? `${fixed(p.openR)} / ${fixed(p.closureRate)} / ${fixed(p.restRate)}` : '–';
    });
    lines.push(`| ${result.system} | ${cells.join(' | ')} |`);
  }
  return lines.join('\n');
}

function variantTable(byVariant: ReadonlyMap<VariantName, SystemResult[]>): string {
  const lines = [
    '| variant | system | open_r | lag | round_auc | closure | rest | jitter | fricative_auc | vowel balanced |',
    '|---|---|---|---|---|---|---|---|---|---|',
  ];
  const systems = (byVariant.get('orig') ?? []).map((r) => r.system);
  const vowelBalanced = (r: SystemResult | undefined) => fixed(r?.vowels?.pooled.balancedAccuracy ?? null);
  for (const [variant, results] of byVariant) {
    if (variant === 'orig') continue;
    for (const system of systems) {
      const result = results.find((r) => r.system === system);
      if (!result) continue;
      const p = result.pooled;
      lines.push(
        `| ${variant} | ${system} | ${fixed(p.openR)} | ${lag(p.bestLagMs)} | ${fixed(p.roundAuc)} | ${fixed(p.closureRate)} | ${fixed(p.restRate)} | ${fixed(p.jitter)} | ${fixed(p.fricativeAuc)} | ${vowelBalanced(result)} |`,
      );
    }
  }
  return lines.join('\n');
}

function vowelTable(results: readonly SystemResult[], groups: readonly string[]): string {
  const lines = [
    `| system | segments | accuracy | balanced | ${VOWEL_CLASSES.map((c) => `recall ${c}`).join(' | ')} | ${groups.map((g) => `${g} balanced`).join(' | ')} |`,
    `|---|---|---|---|${VOWEL_CLASSES.map(() => '---').join('|')}|${groups.map(() => '---').join('|')}|`,
  ];
  for (const result of results) {
    const v = result.vowels;
    if (!v) continue;
    const p = v.pooled;
    lines.push(
      `| ${result.system} | ${p.segments} | ${fixed(p.accuracy)} | ${fixed(p.balancedAccuracy)} | ${VOWEL_CLASSES.map((c) => fixed(p.recall[c])).join(' | ')} | ${groups.map((g) => fixed(v.groups[g]?.balancedAccuracy ?? null)).join(' | ')} |`,
    );
  }
  return lines.join('\n');
}

/** The confusion matrix of one vowel score: rows the labelled class, columns the prediction. */
function confusionTable(score: VowelScore): string {
  const lines = [
    `| labelled \\ predicted | ${VOWEL_PREDICTIONS.join(' | ')} | recall |`,
    `|---|${VOWEL_PREDICTIONS.map(() => '---').join('|')}|---|`,
  ];
  for (const truth of VOWEL_CLASSES) {
    const row = score.confusion[truth];
    lines.push(`| ${truth} | ${VOWEL_PREDICTIONS.map((p) => row[p]).join(' | ')} | ${fixed(score.recall[truth])} |`);
  }
  return lines.join('\n');
}

function forJson(result: SystemResult) {
  const { tracks: _tracks, items, ...rest } = result;
  void _tracks;
  return {
    ...rest,
    items: items.map(
      ({ roundPositives: _a, roundNegatives: _b, fricativePositives: _c, fricativeNegatives: _d, ...score }) => {
        void [_a, _b, _c, _d];
        return score;
      },
    ),
  };
}

async function main(): Promise<void> {
  const started = Date.now();
  const args = parseArgs(process.argv.slice(2));
  const log = (line: string) => process.stderr.write(`eval: ${line}\n`);
  // Checked before anything slow runs: a wrong path fails at once.
  const rhubarb = args.rhubarb === null ? null : checkRhubarb(args.rhubarb);
  const visemes = readVisemeTable(join(EVAL_DIR, 'visemes.json'));
  if (args.writeThresholds) {
    // The synthetic committed corpus and the committed recorded-speech sample (which carries its own viseme table).
    for (const [folder, output] of COMMITTED_CORPORA) {
      const corpus = loadCorpus(join(EVAL_DIR, folder), folder === 'corpus' ? visemes : undefined);
      const file = buildThresholdsFile(corpus.items, corpus.visemes, `eval/${folder}`);
      writeFileSync(
        join(EVAL_DIR, output),
        JSON.stringify(file, null, 2).replace(/\[\s+([-\d.]+),\s+([-\d.]+)\s+\]/g, '[$1, $2]') + '\n',
      );
      log(`wrote eval/${output} for ${Object.keys(file.presets).join(', ')}`);
    }
    return;
  }
  const corpus = loadCorpus(args.corpus, visemes);
  const name = basename(args.corpus);
  log(`${corpus.items.length} items from ${name}, ${corpus.items.reduce((s, i) => s + i.duration, 0).toFixed(1)} s`);
  const plotIndex = args.plot === null ? 0 : corpus.items.findIndex((item) => item.id === args.plot);
  if (plotIndex < 0) throw new EvalError(`--plot: no item "${args.plot}" in ${name}`);

  const byVariant = new Map<VariantName, SystemResult[]>();
  let origItems: CorpusItem[] = corpus.items;
  for (const variant of args.variants) {
    const items = variant === 'orig' ? corpus.items : makeVariant(corpus.items, variant);
    if (items.length === 0) {
      log(`${variant}: no items (every item is at 44.1 kHz or above), skipped`);
      continue;
    }
    if (variant === 'orig') origItems = items;
    const systems = MIC_VARIANTS.includes(variant) ? 'core' : 'all';
    byVariant.set(variant, runNodeSystems(items, visemes.targets, { systems, zeroPhase: args.zeroPhase }));
    log(`${variant}: node systems done (${((Date.now() - started) / 1000).toFixed(1)} s)`);
  }
  let wawaContextRate: number | null = null;
  if (args.wawa) {
    const { tracks, contextRate } = await runWawa(origItems, log);
    wawaContextRate = contextRate;
    const description = `wawa-lipsync 0.0.2 in headless Chromium (AudioContext at ${contextRate} Hz), visemes mapped by WAWA_VISEME_WEIGHTS`;
    (byVariant.get('orig') as SystemResult[]).push(
      scoreSystem('wawa-lipsync 0.0.2', description, origItems, tracks, visemes.targets),
    );
  }
  const withVowelOnly = byVariant.get('orig') as SystemResult[];
  if (rhubarb) {
    withVowelOnly.push(...rhubarbResults(rhubarb, origItems, visemes.targets, args.rhubarbCache, log));
    log(`Rhubarb ${rhubarb.version} done (${((Date.now() - started) / 1000).toFixed(1)} s)`);
  }
  // Rows that only the vowel table shows (the same three weights as another row) stay out of the other tables.
  const orig = withVowelOnly.filter((r) => !r.vowelOnly);

  const presetResults = orig.filter((r) => (PRESET_NAMES as readonly string[]).includes(r.system));
  const bestPreset = presetResults.reduce((best, r) => (r.pooled.openR > best.pooled.openR ? r : best));
  const plotItem = origItems[plotIndex] as CorpusItem;
  const n = gridLength(plotItem.duration);
  const onGrid = (result: SystemResult) => {
    const track = result.tracks[plotIndex];
    return track ? holdOnGrid(track.times, track.mouthOpen, n) : new Float64Array(n);
  };
  const paper = orig.find((r) => r.system === 'paper') as SystemResult;
  const paperBestGamma = orig.find((r) => r.gammaPerVoice) as SystemResult;
  const series: PlotSeries[] = [
    { label: 'target jaw', colour: '#222', values: gridTargets(plotItem, visemes.targets).jaw, steps: true },
    { label: 'paper mouthOpen', colour: '#d62728', values: onGrid(paper) },
  ];
  if (bestPreset.system !== 'paper') {
    series.push({
      label: `${bestPreset.system} mouthOpen (best preset)`,
      colour: '#1f77b4',
      values: onGrid(bestPreset),
    });
  }
  series.push({
    label: `paper γ ${paperBestGamma.gammaPerVoice?.[plotItem.voice]} (best for ${plotItem.voice}) mouthOpen`,
    colour: '#2ca02c',
    values: onGrid(paperBestGamma),
    dash: '5 3',
  });
  const svg = mouthPlotSvg(
    `${plotItem.id} “${plotItem.text}” (${plotItem.voice}, ${plotItem.sampleRate} Hz)`,
    plotItem.duration,
    plotItem.labels,
    series,
  );

  mkdirSync(args.out, { recursive: true });
  const svgName = `${name}-mouth.svg`;
  writeFileSync(join(args.out, svgName), svg);
  const groups = Object.keys(paper.groups).filter((g) => g.startsWith('lang:') || g.startsWith('sex:'));
  const report = {
    format: 'lipsync-live-eval',
    version: 1,
    corpus: name,
    // Absolute paths are cut to their last part: results carry no machine-specific paths.
    command: ['npm run eval', ...process.argv.slice(2).map((arg) => (arg.startsWith('/') ? `…/${basename(arg)}` : arg))]
      .join(' ')
      .replace('npm run eval ', 'npm run eval -- '),
    vowelIdentity: {
      minSegmentS: MIN_VOWEL_SEGMENT_S,
      window: 'middle half of each segment, 100 Hz grid, no lag',
      silentLimit: VOWEL_SILENT_LIMIT,
    },
    items: origItems.map(({ id, lang, sex, voice, sampleRate, duration, phoneSetName }) => ({
      id,
      lang,
      sex,
      voice,
      sampleRate,
      duration,
      phoneSet: phoneSetName,
    })),
    gammaGrid: GAMMA_GRID,
    variants: Object.fromEntries(args.variants.map((v) => [v, VARIANT_DOC[v]])),
    wawa: args.wawa ? { contextRate: wawaContextRate, visemeWeights: WAWA_VISEME_WEIGHTS } : null,
    rhubarb: rhubarb
      ? {
          measured: true,
          version: rhubarb.version,
          binary: basename(rhubarb.path),
          recognisers: RHUBARB_RECOGNISERS,
          extendedShapes: RHUBARB_EXTENDED_SHAPES,
          minRateHz: RHUBARB_MIN_RATE_HZ,
          shapeClasses: RHUBARB_SHAPE_CLASS,
          shapeVowels: RHUBARB_SHAPE_VOWEL,
        }
      : { measured: false, quoted: QUOTED_RHUBARB[name] ?? null },
    bestPreset: bestPreset.system,
    plot: { item: plotItem.id, file: svgName },
    results: Object.fromEntries([...byVariant].map(([variant, results]) => [variant, results.map(forJson)])),
  };
  // Four decimals are far below any difference the metrics can resolve and keep the file small.
  const rounded = (_key: string, value: unknown) =>
    typeof value === 'number' && !Number.isInteger(value) ? Math.round(value * 1e4) / 1e4 : value;
  writeFileSync(join(args.out, `${name}.json`), JSON.stringify(report, rounded, 1) + '\n');

  const out: string[] = [];
  out.push(
    `## ${name}: ${origItems.length} items, ${origItems.reduce((s, i) => s + i.duration, 0).toFixed(1)} s (pooled, original files)`,
    '',
    mainTable(orig),
    ...(rhubarb ? [] : rhubarbNotMeasuredRows(name)),
    '',
  );
  const best = orig.find((r) => r.gammaPerVoice);
  if (best?.gammaPerVoice)
    out.push(
      `paper best γ per voice: ${Object.entries(best.gammaPerVoice)
        .map(([v, g]) => `${v} ${g}`)
        .join(', ')}`,
      '',
    );
  for (const result of orig) {
    if (!result.estimatedGammaPerVoice) continue;
    out.push(
      `${result.system}: γ estimated per voice (median over its items of the γ in use at the end of each): ${Object.entries(
        result.estimatedGammaPerVoice,
      )
        .map(([v, g]) => `${v} ${g.toFixed(2)}`)
        .join(', ')}`,
      '',
    );
  }
  const live = orig.find((r) => r.system === 'default');
  const far = live ? farLagItems(live.items, live.pooled.bestLagMs) : [];
  if (live && far.length > 0)
    out.push(
      `default: items whose best lag is ${FAR_LAG_MS} ms or more from the pooled ${live.pooled.bestLagMs} ms (their kiss is scored there too): ${far
        .map((item) => `${item.id} ${item.bestLagMs > 0 ? '+' : ''}${item.bestLagMs} ms`)
        .join(', ')}`,
      '',
    );
  out.push('### By language and sex (open_r / closure / rest)', '', groupTable(orig, groups), '');
  out.push(
    '### Vowel identity (issue 14: segments ≥ 60 ms, channel means over the middle half, argmax)',
    '',
    vowelTable(withVowelOnly, groups),
    '',
  );
  const defaultVowels = withVowelOnly.find((r) => r.system === 'default')?.vowels;
  if (defaultVowels) out.push('Confusion matrix of `default` (live):', '', confusionTable(defaultVowels.pooled), '');
  if (byVariant.size > 1) out.push('### Variants (pooled)', '', variantTable(byVariant), '');
  out.push(
    `Results: ${join(args.out, `${name}.json`)}; plot: ${join(args.out, svgName)} (${((Date.now() - started) / 1000).toFixed(0)} s)`,
  );
  process.stdout.write(out.join('\n') + '\n');
}

main().catch((error: unknown) => {
  const message = error instanceof Error ? error.message : String(error);
  process.stderr.write(`${message.startsWith('lipsync-live: ') ? message : `lipsync-live: eval failed: ${message}`}\n`);
  process.exit(1);
});
