/**
 * Rhubarb Lip Sync measured by the harness (`npm run eval -- --rhubarb PATH`): runs a Rhubarb binary over every
 * item, reads its JSON mouth cues and turns them into a track the same scorer scores. Rhubarb itself is not part of
 * the project; the binary is the user's (eval/README.md says how the published figures' binary was built).
 */
import { createHash } from 'node:crypto';
import { spawnSync } from 'node:child_process';
import {
  accessSync,
  constants,
  existsSync,
  mkdirSync,
  mkdtempSync,
  readFileSync,
  renameSync,
  rmSync,
  statSync,
  writeFileSync,
} from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { MOUTH_SHAPES, type MouthCue, type MouthShape } from '../../src/core/formats/index.js';
import { EvalError, encodeWav16, type CorpusItem } from './corpus.js';
import { scoreSystem, type SystemResult } from './evaluate.js';
import type { Track, VisemeClass, VisemeTarget } from './score.js';
import { resample } from './variants.js';

/** Rhubarb's recognisers (`-r`): `phonetic` is language-independent, `pocketSphinx` knows English words only. */
export const RHUBARB_RECOGNISERS = ['phonetic', 'pocketSphinx'] as const;
/** One of {@link RHUBARB_RECOGNISERS}. */
export type RhubarbRecogniser = (typeof RHUBARB_RECOGNISERS)[number];

/** The extended shapes asked for (`--extendedShapes`): all of them, Rhubarb's own default, as the project's exporter. */
export const RHUBARB_EXTENDED_SHAPES = 'GHX';

/**
 * The corpus viseme class each Rhubarb shape stands for: the class of the phones Rhubarb's documentation names the
 * shape after, which are also the phones its animation rules (src/animation/animationRules.cpp, 1.14.0) give that
 * shape alone: the same rule as WAWA_VISEME_WEIGHTS in systems.ts. The project's own Rhubarb exporter
 * (src/core/formats/rhubarb.ts) goes the other way, weights → shapes, and is no exact inverse of this table (it draws
 * A only for a short rest inside speech, B where lipsClosed dominates); eval/README.md compares the two.
 */
export const RHUBARB_SHAPE_CLASS: Readonly<Record<MouthShape, VisemeClass>> = {
  A: 'closed', // closed mouth: P B M
  B: 'other', // slightly open, clenched teeth: most consonants (K S T), and IY IH ("bee")
  C: 'open', // open mouth: EH ("men"), AE ("bat")
  D: 'open', // wide open: AA ("father")
  E: 'open_round', // slightly rounded: AO ("off"); also ER, and between C and F
  F: 'round', // puckered: UW ("you"), UH, W ("way"); OW ends on it
  G: 'labiodental', // upper teeth on the lower lip: F V
  H: 'other', // tongue raised behind the upper teeth: long L
  X: 'sil', // idle: pauses
};

/** The five vowel channels of a track (issue 14). */
export type VowelChannel = 'a' | 'i' | 'u' | 'e' | 'o';
/** Every vowel channel, in the Track's order. */
export const VOWEL_CHANNELS: readonly VowelChannel[] = ['a', 'i', 'u', 'e', 'o'];

/**
 * The vowel channel each shape sets to 1 (the others 0), by the vowel its rules give it: D AA → a, C EH/AE → e,
 * B IY/IH → i, F UW/UH → u, E AO → o. A, G, H and X are no vowel: every channel 0.
 */
export const RHUBARB_SHAPE_VOWEL: Readonly<Partial<Record<MouthShape, VowelChannel>>> = {
  D: 'a',
  C: 'e',
  B: 'i',
  F: 'u',
  E: 'o',
};

/** Frame step of a Rhubarb track in s: Rhubarb's own resolution (its cue times are whole centiseconds). */
export const RHUBARB_FRAME_S = 0.01;

/**
 * Lowest input rate Rhubarb accepts, in Hz ("Upsampling not supported. Input sample rate must not be below
 * 16000Hz."): items below it (telephone speech at 8 kHz) are resampled to it first, by the harness's windowed sinc.
 */
export const RHUBARB_MIN_RATE_HZ = 16000;

/** The 16-bit WAV Rhubarb is given for an item: the item's own samples, at {@link RHUBARB_MIN_RATE_HZ} if below it. */
export function rhubarbInputWav(item: Pick<CorpusItem, 'samples' | 'sampleRate'>): Uint8Array {
  if (item.sampleRate >= RHUBARB_MIN_RATE_HZ) return encodeWav16(item.samples, item.sampleRate);
  return encodeWav16(resample(item.samples, item.sampleRate, RHUBARB_MIN_RATE_HZ), RHUBARB_MIN_RATE_HZ);
}

/** Time limit of one Rhubarb run, in ms (a long recording with PocketSphinx on a busy machine). */
export const RHUBARB_TIMEOUT_MS = 20 * 60 * 1000;

/** Tolerance on cue times, in s: Rhubarb writes two decimals. */
const CUE_EPSILON = 1e-6;

/** The three weights a Rhubarb shape is scored as: the corpus target of its class ({@link RHUBARB_SHAPE_CLASS}). */
export function rhubarbShapeWeights(
  targets: Readonly<Record<VisemeClass, VisemeTarget>>,
): Record<MouthShape, { kiss: number; lipsClosed: number; mouthOpen: number }> {
  const weights = {} as Record<MouthShape, { kiss: number; lipsClosed: number; mouthOpen: number }>;
  for (const shape of MOUTH_SHAPES) {
    const target = targets[RHUBARB_SHAPE_CLASS[shape]];
    weights[shape] = { kiss: target.kiss, lipsClosed: target.closed, mouthOpen: target.jaw };
  }
  return weights;
}

/**
 * Reads Rhubarb's JSON export (`-f json`: `{ metadata, mouthCues: [{ start, end, value }] }`), checking that the cues
 * are shapes A–H or X, in order, without overlaps.
 *
 * @param text - The JSON text.
 * @param where - What it came from, for error messages.
 */
export function parseRhubarbJson(text: string, where: string): MouthCue[] {
  let json: unknown;
  try {
    json = JSON.parse(text);
  } catch (error) {
    throw new EvalError(`${where}: Rhubarb's output is not JSON (${(error as Error).message})`);
  }
  const cues = (json as { mouthCues?: unknown } | null)?.mouthCues;
  if (!Array.isArray(cues)) throw new EvalError(`${where}: Rhubarb's output has no mouthCues array`);
  let previousEnd = 0;
  return cues.map((cue: unknown, index) => {
    const { start, end, value } = (cue ?? {}) as { start?: unknown; end?: unknown; value?: unknown };
    const bad = (why: string) => new EvalError(`${where}: mouth cue ${index}: ${why}`);
    if (typeof start !== 'number' || typeof end !== 'number' || !Number.isFinite(start) || !Number.isFinite(end))
      throw bad('start and end must be numbers');
    if (start < previousEnd - CUE_EPSILON || end < start) throw bad(`times ${start}–${end} out of order`);
    if (typeof value !== 'string' || !(MOUTH_SHAPES as readonly string[]).includes(value))
      throw bad(`unknown shape ${JSON.stringify(value)} (known: ${MOUTH_SHAPES.join(' ')})`);
    previousEnd = end;
    return { start, end, value: value as MouthShape };
  });
}

/**
 * Turns mouth cues into a track: one frame every {@link RHUBARB_FRAME_S} from 0 to `duration`, each with the
 * weights ({@link rhubarbShapeWeights}) and vowel channels ({@link RHUBARB_SHAPE_VOWEL}) of the cue that holds at
 * its time, X (rest) where no cue does. A frame's time is when its shape starts, so the scorer's sample-and-hold
 * reproduces the cues at their own resolution.
 */
export function rhubarbTrack(
  cues: readonly MouthCue[],
  duration: number,
  targets: Readonly<Record<VisemeClass, VisemeTarget>>,
): Track {
  const weights = rhubarbShapeWeights(targets);
  const count = Math.max(1, Math.ceil(duration / RHUBARB_FRAME_S - CUE_EPSILON));
  const times = new Float64Array(count);
  const kiss = new Float64Array(count);
  const lipsClosed = new Float64Array(count);
  const mouthOpen = new Float64Array(count);
  const vowels = Object.fromEntries(VOWEL_CHANNELS.map((v) => [v, new Float64Array(count)])) as Record<
    VowelChannel,
    Float64Array
  >;
  let cue = 0;
  for (let k = 0; k < count; k++) {
    const t = k * RHUBARB_FRAME_S;
    while (cue < cues.length && (cues[cue] as MouthCue).end <= t + CUE_EPSILON) cue++;
    const current = cues[cue];
    const shape: MouthShape = current && current.start <= t + CUE_EPSILON ? current.value : 'X';
    times[k] = t;
    kiss[k] = weights[shape].kiss;
    lipsClosed[k] = weights[shape].lipsClosed;
    mouthOpen[k] = weights[shape].mouthOpen;
    const vowel = RHUBARB_SHAPE_VOWEL[shape];
    if (vowel) vowels[vowel][k] = 1;
  }
  return { times, kiss, lipsClosed, mouthOpen, vowels };
}

/** A checked Rhubarb binary. */
export interface RhubarbBinary {
  /** Path as given. */
  readonly path: string;
  /** The version it reports, e.g. `1.14.0`. */
  readonly version: string;
}

/**
 * Checks that `path` is an executable Rhubarb Lip Sync (its `--version` names it) and returns its version.
 * A missing, non-executable or foreign file is an {@link EvalError}.
 */
export function checkRhubarb(path: string): RhubarbBinary {
  const where = `--rhubarb ${path}`;
  if (!existsSync(path)) throw new EvalError(`${where}: no such file`);
  if (!statSync(path).isFile()) throw new EvalError(`${where}: not a file`);
  try {
    accessSync(path, constants.X_OK);
  } catch {
    throw new EvalError(`${where}: not executable`);
  }
  const run = spawnSync(path, ['--version'], { encoding: 'utf8', timeout: 30_000 });
  if (run.error) throw new EvalError(`${where}: could not run it (${run.error.message})`);
  // TCLAP, Rhubarb's option parser, prints "Rhubarb Lip Sync  version: 1.14.0".
  const match = /Rhubarb Lip Sync\s+version:?\s+(\d+\.\d+\.\d+\S*)/.exec(`${run.stdout}\n${run.stderr}`);
  if (run.status !== 0 || !match) {
    const said = `${run.stdout}${run.stderr}`.trim().split('\n')[0]?.slice(0, 120) ?? '';
    throw new EvalError(
      `${where}: not Rhubarb Lip Sync (\`--version\` exited ${run.status ?? run.signal} and printed ${JSON.stringify(said)})`,
    );
  }
  return { path, version: match[1] as string };
}

/** Where one item's output is cached: per audio content, Rhubarb version, recogniser and extended shapes. */
export function rhubarbCachePath(
  cacheDir: string,
  binary: RhubarbBinary,
  recogniser: RhubarbRecogniser,
  wav: Uint8Array,
): string {
  const hash = createHash('sha256').update(wav).digest('hex');
  return join(cacheDir, `${binary.version}-${recogniser}-${RHUBARB_EXTENDED_SHAPES}`, `${hash}.json`);
}

/**
 * Rhubarb's mouth cues for one item: from the cache when this audio has been through this version and recogniser,
 * else by running `rhubarb -r RECOGNISER -f json --extendedShapes GHX -q FILE` on a 16-bit WAV of the item (no
 * dialog text: it hears the audio only, as every other system does; below 16 kHz resampled to 16 kHz,
 * {@link rhubarbInputWav}) and caching its JSON.
 */
export function rhubarbCues(
  binary: RhubarbBinary,
  item: CorpusItem,
  recogniser: RhubarbRecogniser,
  cacheDir: string,
): { cues: MouthCue[]; cached: boolean } {
  const wav = rhubarbInputWav(item);
  const cachePath = rhubarbCachePath(cacheDir, binary, recogniser, wav);
  if (existsSync(cachePath))
    return { cues: parseRhubarbJson(readFileSync(cachePath, 'utf8'), cachePath), cached: true };
  const work = mkdtempSync(join(tmpdir(), 'lipsync-rhubarb-'));
  try {
    const wavPath = join(work, `${item.id}.wav`);
    writeFileSync(wavPath, wav);
    const run = spawnSync(
      binary.path,
      ['-r', recogniser, '-f', 'json', '--extendedShapes', RHUBARB_EXTENDED_SHAPES, '-q', wavPath],
      { encoding: 'utf8', timeout: RHUBARB_TIMEOUT_MS, maxBuffer: 64 * 1024 * 1024 },
    );
    const where = `Rhubarb ${binary.version} (${recogniser}) on ${item.id}`;
    if (run.error) throw new EvalError(`${where}: ${run.error.message}`);
    if (run.status !== 0) {
      const said = run.stderr.trim().split('\n').slice(-3).join(' / ');
      throw new EvalError(`${where}: exited ${run.status ?? run.signal}${said ? `: ${said}` : ''}`);
    }
    const cues = parseRhubarbJson(run.stdout, where);
    mkdirSync(join(cachePath, '..'), { recursive: true });
    // Written whole, then renamed: an interrupted run leaves no half file that a later run would read.
    writeFileSync(`${cachePath}.part`, run.stdout);
    renameSync(`${cachePath}.part`, cachePath);
    return { cues, cached: false };
  } finally {
    rmSync(work, { recursive: true, force: true });
  }
}

/** The items a recogniser is run on: PocketSphinx only on English (it has an English dictionary alone). */
export function rhubarbItems(items: readonly CorpusItem[], recogniser: RhubarbRecogniser): CorpusItem[] {
  return recogniser === 'pocketSphinx' ? items.filter((item) => item.lang === 'en') : [...items];
}

/** The row name of a recogniser's results. */
export function rhubarbSystemName(binary: Pick<RhubarbBinary, 'version'>, recogniser: RhubarbRecogniser): string {
  return `Rhubarb ${binary.version} ${recogniser === 'phonetic' ? 'phonetic' : 'PocketSphinx (English items)'}`;
}

/**
 * Figures quoted from elsewhere for a corpus, printed (marked as quoted) when no binary is given: the only ones are
 * the development corpus's, which issue 6 quoted for Rhubarb 1.14 with PocketSphinx.
 */
export const QUOTED_RHUBARB: Readonly<
  Record<
    string,
    { system: string; openR: number; lagMs: number; roundAuc: number; closure: number; rest: number; jitter: number }
  >
> = {
  'corpus-dev': {
    system: 'Rhubarb 1.14 PocketSphinx (quoted from issue 6, not re-measured)',
    openR: 0.63,
    lagMs: -20,
    roundAuc: 0.76,
    closure: 0.98,
    rest: 0.98,
    jitter: 0.69,
  },
};

/**
 * Runs both recognisers over the items (PocketSphinx over the English ones, {@link rhubarbItems}) and scores each
 * as one system, in the order of {@link RHUBARB_RECOGNISERS}.
 */
export function rhubarbResults(
  binary: RhubarbBinary,
  items: readonly CorpusItem[],
  targets: Readonly<Record<VisemeClass, VisemeTarget>>,
  cacheDir: string,
  log: (line: string) => void,
): SystemResult[] {
  const results: SystemResult[] = [];
  for (const recogniser of RHUBARB_RECOGNISERS) {
    const chosen = rhubarbItems(items, recogniser);
    if (chosen.length === 0) {
      log(`Rhubarb ${recogniser}: no items (it runs on English items only), skipped`);
      continue;
    }
    let ran = 0;
    const tracks = chosen.map((item, index) => {
      const { cues, cached } = rhubarbCues(binary, item, recogniser, cacheDir);
      if (!cached) ran++;
      if ((index + 1) % 10 === 0 || index + 1 === chosen.length)
        log(`Rhubarb ${recogniser}: ${index + 1}/${chosen.length} items (${ran} run, the rest cached)`);
      return rhubarbTrack(cues, item.duration, targets);
    });
    results.push(
      scoreSystem(
        rhubarbSystemName(binary, recogniser),
        `Rhubarb Lip Sync ${binary.version} (\`-r ${recogniser} -f json --extendedShapes ${RHUBARB_EXTENDED_SHAPES}\`, no dialog text, items below ${RHUBARB_MIN_RATE_HZ} Hz resampled to it), shapes scored as the targets of RHUBARB_SHAPE_CLASS`,
        chosen,
        tracks,
        targets,
      ),
    );
  }
  return results;
}
