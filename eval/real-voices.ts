/**
 * `npm run eval:voices`: the measurements behind the default model's handling of recorded voices (issue 13),
 * on any number of corpus folders at once. Two reports, Markdown on stdout:
 *
 * 1. `default` per group — recorded 8 kHz English / 8 kHz Spanish / wideband, and every voice — on the original
 *    files and on spectrally tilted copies (`dark`: a one-pole low-pass at 500 Hz, −6 dB/octave above it, a dark or
 *    breathy voice or microphone; `bright`: first-order pre-emphasis 1 − 0.95 z⁻¹, +6 dB/octave, a close or bright
 *    microphone; `tel`: resampled to 8 kHz and back, a telephone band on a wideband file).
 * 2. The rounding cue itself: the rounding balance (0.3–0.9 kHz over the high band, × the voice's γ) of 16 ms Hann
 *    windows centred on every vowel grid point, for the old (1.8–3 kHz) and the new (2.4–3 kHz) high band: AUC of
 *    rounded against unrounded vowels per voice, and the voice's median balance on unrounded and rounded vowels
 *    (how far apart voices and microphones put the same vowels).
 *
 * Options: --corpus DIR (repeatable; default eval/corpus), --variants orig,dark,bright,tel (default orig,dark,bright),
 * --warm (each tilted item heard after up to 20 s of the same tilted voice, as `npm run eval`'s `warm20`: a long
 * session), --no-cue (skip report 2). `TUNE='{"key":value}'` overrides DEFAULT_MODEL_TUNING for an experiment.
 */
import { fileURLToPath } from 'node:url';
import { DEFAULT_MODEL_TUNING } from '../src/core/default-model.js';
import { RealFft } from '../src/core/fft.js';
import { EvalError, loadCorpus, readVisemeTable, type CorpusItem } from './lib/corpus.js';
import { engineRun } from './lib/systems.js';
import { auc, gridLength, gridTime, poolScores, scoreItem, type ItemScore, type Track } from './lib/score.js';
import { makeVariant } from './lib/evaluate.js';
import { poolVowelSegments, scoreVowelItem, type VowelSegment } from './lib/vowel-score.js';
import { resample } from './lib/variants.js';

const EVAL_DIR = fileURLToPath(new URL('.', import.meta.url));
Object.assign(DEFAULT_MODEL_TUNING as unknown as Record<string, unknown>, JSON.parse(process.env.TUNE ?? '{}'));

/** A usage error: the message on stderr and exit code 2, no stack trace. */
function usage(message: string): never {
  process.stderr.write(
    `lipsync-live: ${message}\nusage: npm run eval:voices -- [--corpus DIR]... [--variants orig,dark,bright,tel] [--warm] [--no-cue]\n`,
  );
  process.exit(2);
}

const VOICE_VARIANTS = ['orig', 'dark', 'bright', 'tel'];
const args = process.argv.slice(2);
const corpora: string[] = [];
let variants = ['orig', 'dark', 'bright'];
let cue = true;
let warm = false;
for (let i = 0; i < args.length; i++) {
  const value = () => args[++i] ?? usage(`${args[i - 1]} needs a value`);
  if (args[i] === '--corpus') corpora.push(value());
  else if (args[i] === '--variants') variants = value().split(',');
  else if (args[i] === '--no-cue') cue = false;
  else if (args[i] === '--warm') warm = true;
  else usage(`unknown option ${args[i]} (known: --corpus DIR, --variants LIST, --warm, --no-cue)`);
}
for (const variant of variants) {
  if (!VOICE_VARIANTS.includes(variant)) usage(`unknown variant "${variant}" (known: ${VOICE_VARIANTS.join(', ')})`);
}
if (!corpora.length) corpora.push(`${EVAL_DIR}corpus`);
const visemes = readVisemeTable(`${EVAL_DIR}visemes.json`);

function variantOf(item: CorpusItem, variant: string): CorpusItem {
  const x = Float64Array.from(item.samples);
  if (variant === 'dark') {
    const pole = Math.exp((-2 * Math.PI * 500) / item.sampleRate);
    let state = 0;
    for (let n = 0; n < x.length; n++) x[n] = state = (1 - pole) * (x[n] as number) + pole * state;
  } else if (variant === 'bright') {
    for (let n = x.length - 1; n > 0; n--) x[n] = (x[n] as number) - 0.95 * (x[n - 1] as number);
  } else if (variant === 'tel') {
    if (item.sampleRate <= 8000) return item;
    return { ...item, samples: resample(resample(item.samples, item.sampleRate, 8000), 8000, item.sampleRate) };
  } else if (variant !== 'orig') throw new Error(`lipsync-live: unknown variant ${variant}`);
  let peak = 0;
  for (const v of x) peak = Math.max(peak, Math.abs(v));
  const gain = peak > 0.99 ? 0.99 / peak : 1;
  return { ...item, samples: Float32Array.from(x, (v) => v * gain) };
}

const groupsOf = (item: CorpusItem) => [
  `sex ${item.sex}`,
  `${item.sampleRate <= 8000 ? '8 kHz' : 'wideband'} ${item.lang}`,
  `voice ${item.voice} (${item.lang} ${item.sex}, ${item.sampleRate / 1000} kHz)`,
];
const f2 = (v: number | null) => (v === null ? '–' : v.toFixed(2));

// Every corpus is read before any report, so a wrong folder fails at once, with its message and no stack trace.
const loaded = corpora.map((dir) => {
  try {
    return { dir, corpus: loadCorpus(dir, visemes) };
  } catch (error) {
    if (!(error instanceof EvalError)) throw error;
    process.stderr.write(`${error.message}\n`);
    process.exit(1);
  }
});

for (const { dir, corpus } of loaded) {
  console.log(`\n## ${dir}: default per group\n`);
  console.log('| variant | group | items | open_r | lag | round_auc | closure | rest | jitter | vowel balanced |');
  console.log('|---|---|---|---|---|---|---|---|---|---|');
  for (const variant of variants) {
    const tilted = corpus.items.map((item) => variantOf(item, variant));
    // --warm: each tilted item after up to 20 s of the same tilted voice, as `npm run eval`'s warm20.
    const items = warm ? makeVariant(tilted, 'warm20') : tilted;
    const tracks = items.map((item) => engineRun(item, { preset: 'default' }).track);
    const scores = items.map((item, i) => scoreItem(item, tracks[i] as Track, corpus.visemes.targets));
    const vowels = items.map((item, i) => scoreVowelItem(item, tracks[i] as Track));
    const groups = new Map<string, number[]>([['all', items.map((_, i) => i)]]);
    items.forEach((item, i) => {
      for (const key of groupsOf(item)) (groups.get(key) ?? groups.set(key, []).get(key)!).push(i);
    });
    const rank = (key: string) => (key === 'all' ? 0 : key.startsWith('sex') ? 1 : key.startsWith('voice') ? 3 : 2);
    for (const [key, members] of [...groups].sort((a, b) => rank(a[0]) - rank(b[0]) || a[0].localeCompare(b[0]))) {
      const p = poolScores(members.map((i) => scores[i] as ItemScore));
      const segments = members.flatMap((i) => vowels[i] as VowelSegment[]);
      const balanced = segments.length ? poolVowelSegments(segments).balancedAccuracy : null;
      console.log(
        `| ${variant}${warm ? ' (warm)' : ''} | ${key} | ${members.length} | ${f2(p.openR)} | ${p.bestLagMs > 0 ? '+' : ''}${p.bestLagMs} ms | ${f2(p.roundAuc)} | ${f2(p.closureRate)} | ${f2(p.restRate)} | ${f2(p.jitter)} | ${f2(balanced)} |`,
      );
    }
  }
  if (!cue) continue;
  const bands: Record<string, [number, number]> = { 'old 1.8–3 kHz': [1800, 3000], 'new 2.4–3 kHz': [2400, 3000] };
  const rows = new Map<string, { round: boolean; values: number[] }[]>();
  for (const item of corpus.items) {
    const gamma = engineRun(item, { preset: 'default' }).finalGamma;
    const sr = item.sampleRate;
    const length = Math.round(sr * 0.016);
    let size = 32;
    while (size < length) size *= 2;
    const fft = new RealFft(size);
    const input = new Float64Array(size);
    const power = new Float64Array(size >> 1);
    const binHz = sr / size;
    const band = (lo: number, hi: number) => {
      const a = Math.max(1, Math.round((lo * gamma) / binHz));
      const b = Math.min(size >> 1, Math.max(a + 1, Math.round((hi * gamma) / binHz)));
      let sum = 0;
      for (let k = a; k < b; k++) sum += power[k] as number;
      return 10 * Math.log10(sum + 1e-14);
    };
    const list = rows.get(item.voice) ?? rows.set(item.voice, []).get(item.voice)!;
    let at = 0;
    for (let k = 0; k < gridLength(item.duration); k++) {
      const t = gridTime(k);
      while (at < item.labels.length - 1 && (item.labels[at] as { end: number }).end <= t) at++;
      const phone = item.labels[at] as { phone: string; viseme: string };
      if (!item.phoneSet.vowels.has(phone.phone)) continue;
      const start = Math.round(t * sr) - (length >> 1);
      if (start < 0 || start + length > item.samples.length) continue;
      input.fill(0);
      for (let n = 0; n < length; n++)
        input[n] = (item.samples[start + n] as number) * (0.5 - 0.5 * Math.cos((2 * Math.PI * (n + 0.5)) / length));
      fft.power(input, power, size >> 1, 4 / (length * length));
      const low = band(300, 900);
      list.push({
        round: phone.viseme === 'round' || phone.viseme === 'open_round',
        values: Object.values(bands).map(([lo, hi]) => low - band(lo, hi)),
      });
    }
  }
  console.log(`\n## ${dir}: the rounding balance on vowels (window centred on each grid point)\n`);
  console.log(
    `| voice | rounded / other points | ${Object.keys(bands)
      .map((b) => `AUC ${b} | median other / rounded ${b}`)
      .join(' | ')} |`,
  );
  console.log(
    `|---|---|${Object.keys(bands)
      .map(() => '---|---')
      .join('|')}|`,
  );
  const median = (v: number[]) => {
    const s = [...v].sort((a, b) => a - b);
    return s.length ? (s[s.length >> 1] as number) : Number.NaN;
  };
  for (const [voice, list] of rows) {
    const cells = Object.keys(bands).map((_, b) => {
      const pos = list.filter((r) => r.round).map((r) => r.values[b] as number);
      const neg = list.filter((r) => !r.round).map((r) => r.values[b] as number);
      return `${f2(auc(pos, neg))} | ${median(neg).toFixed(1)} / ${median(pos).toFixed(1)} dB`;
    });
    console.log(
      `| ${voice} | ${list.filter((r) => r.round).length} / ${list.filter((r) => !r.round).length} | ${cells.join(' | ')} |`,
    );
  }
}
