import { readFileSync, existsSync } from 'node:fs';
import { join } from 'node:path';
import { decodeWavBuffer, WavFormatError } from '../../src/cli/wav-parser.js';
import {
  VISEME_CLASSES,
  type LabelledItem,
  type PhoneInterval,
  type PhoneSet,
  type VisemeClass,
  type VisemeTarget,
} from './score.js';

/** An error of the evaluation tools, printed as `lipsync-live: …` without a stack trace. */
export class EvalError extends Error {
  constructor(message: string) {
    super(`lipsync-live: ${message}`);
    this.name = 'EvalError';
  }
}

/** The viseme table of a corpus (`visemes.json`). */
export interface VisemeTable {
  /** Target weights per class. */
  readonly targets: Readonly<Record<VisemeClass, VisemeTarget>>;
  /** Vowels and fricatives per phone-set name. */
  readonly phoneSets: ReadonlyMap<string, PhoneSet>;
}

/** One corpus item with its audio. */
export interface CorpusItem extends LabelledItem {
  /** Language code (`en`, `es`). */
  readonly lang: string;
  /** `F` or `M`. */
  readonly sex: string;
  /** Voice name. */
  readonly voice: string;
  /** The sentence. */
  readonly text: string;
  /** Phone-set name. */
  readonly phoneSetName: string;
  /** Variant label (`orig`, `44k1`, `white20`, …). */
  readonly variant: string;
  /** Sample rate in Hz. */
  readonly sampleRate: number;
  /** Mono samples, full scale ±1. */
  readonly samples: Float32Array;
}

interface VisemesJson {
  targets: Record<string, VisemeTarget>;
  phonesets: Record<string, { vowel_phones: string[]; fricative_phones: string[] }>;
}

interface CorpusJsonItem {
  id: string;
  text: string;
  lang: string;
  sex: string;
  voice: string;
  sr: number;
  dur_s: number;
  phoneset: string;
}

/** Reads a `visemes.json` file. */
export function readVisemeTable(path: string): VisemeTable {
  const json = JSON.parse(readFileSync(path, 'utf8')) as VisemesJson;
  for (const name of VISEME_CLASSES) {
    if (!json.targets?.[name]) throw new EvalError(`${path}: no target for viseme class "${name}"`);
  }
  const phoneSets = new Map<string, PhoneSet>();
  for (const [name, set] of Object.entries(json.phonesets ?? {})) {
    phoneSets.set(name, { vowels: new Set(set.vowel_phones), fricatives: new Set(set.fricative_phones) });
  }
  return { targets: json.targets as Record<VisemeClass, VisemeTarget>, phoneSets };
}

/** Parses a `.lab` file (start, end, phone, source phone, viseme; tab-separated, times in s). */
export function parseLab(text: string, where: string): PhoneInterval[] {
  const classes = new Set<string>(VISEME_CLASSES);
  const intervals: PhoneInterval[] = [];
  for (const [index, line] of text.split('\n').entries()) {
    if (!line.trim()) continue;
    const [start, end, phone, sourcePhone, viseme] = line.split('\t');
    const interval = {
      start: Number(start),
      end: Number(end),
      phone: phone ?? '',
      sourcePhone: sourcePhone ?? '',
      viseme: viseme as VisemeClass,
    };
    if (!Number.isFinite(interval.start) || !Number.isFinite(interval.end) || !classes.has(interval.viseme)) {
      throw new EvalError(`${where}:${index + 1}: expected "start end phone source_phone viseme"`);
    }
    intervals.push(interval);
  }
  if (intervals.length === 0) throw new EvalError(`${where}: no labels`);
  return intervals;
}

/** Decodes a WAV (any format the CLI reads), mixed to mono, with the CLI's own parser. */
export function decodeWav(bytes: Uint8Array, where: string): { sampleRate: number; samples: Float32Array } {
  try {
    const { format, samples } = decodeWavBuffer(bytes);
    return { sampleRate: format.sampleRate, samples };
  } catch (error) {
    if (error instanceof WavFormatError) throw new EvalError(`${where}: ${error.message}`);
    throw error;
  }
}

/** Encodes mono samples as a 16-bit PCM WAV (clipped to ±1). */
export function encodeWav16(samples: Float32Array, sampleRate: number): Uint8Array {
  const out = new Uint8Array(44 + samples.length * 2);
  const view = new DataView(out.buffer);
  const ascii = (at: number, text: string) => {
    for (let i = 0; i < text.length; i++) out[at + i] = text.charCodeAt(i);
  };
  ascii(0, 'RIFF');
  view.setUint32(4, 36 + samples.length * 2, true);
  ascii(8, 'WAVEfmt ');
  view.setUint32(16, 16, true);
  view.setUint16(20, 1, true);
  view.setUint16(22, 1, true);
  view.setUint32(24, sampleRate, true);
  view.setUint32(28, sampleRate * 2, true);
  view.setUint16(32, 2, true);
  view.setUint16(34, 16, true);
  ascii(36, 'data');
  view.setUint32(40, samples.length * 2, true);
  for (let i = 0; i < samples.length; i++) {
    const v = Math.max(-1, Math.min(1, samples[i] as number));
    view.setInt16(44 + i * 2, Math.round(v * 32767), true);
  }
  return out;
}

/** A loaded corpus folder. */
export interface Corpus {
  /** The folder. */
  readonly dir: string;
  /** Its viseme table. */
  readonly visemes: VisemeTable;
  /** Its items, in corpus.json order. */
  readonly items: CorpusItem[];
}

/**
 * Loads a corpus folder (corpus.json, ID.wav, ID.lab). Items whose phone set the viseme table
 * lacks are an error.
 *
 * @param dir - The folder.
 * @param visemes - The viseme table; default: the folder's own visemes.json.
 */
export function loadCorpus(dir: string, visemes?: VisemeTable): Corpus {
  const listPath = join(dir, 'corpus.json');
  if (!existsSync(listPath)) throw new EvalError(`${dir}: no corpus.json (not a corpus folder)`);
  visemes ??= readVisemeTable(join(dir, 'visemes.json'));
  const list = JSON.parse(readFileSync(listPath, 'utf8')) as CorpusJsonItem[];
  const table = visemes;
  const items = list.map((entry): CorpusItem => {
    const phoneSet = table.phoneSets.get(entry.phoneset);
    if (!phoneSet) throw new EvalError(`${entry.id}: phone set "${entry.phoneset}" is not in visemes.json`);
    const wavPath = join(dir, `${entry.id}.wav`);
    const { sampleRate, samples } = decodeWav(readFileSync(wavPath), wavPath);
    const labels = parseLab(readFileSync(join(dir, `${entry.id}.lab`), 'utf8'), `${entry.id}.lab`);
    return {
      id: entry.id,
      text: entry.text,
      lang: entry.lang,
      sex: entry.sex,
      voice: entry.voice,
      phoneSetName: entry.phoneset,
      phoneSet,
      variant: 'orig',
      sampleRate,
      samples,
      duration: samples.length / sampleRate,
      labels,
    };
  });
  return { dir, visemes, items };
}
