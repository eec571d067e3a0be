import {
  chmodSync,
  copyFileSync,
  existsSync,
  mkdirSync,
  mkdtempSync,
  readFileSync,
  readdirSync,
  rmSync,
  writeFileSync,
} from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { afterAll, describe, expect, it } from 'vitest';
import { ROOT, runEvalScript } from '../helpers/eval-script.js';
import { decodeWav, loadCorpus, readVisemeTable, type CorpusItem } from '../../eval/lib/corpus.js';
import {
  checkRhubarb,
  parseRhubarbJson,
  RHUBARB_SHAPE_CLASS,
  RHUBARB_SHAPE_VOWEL,
  rhubarbCues,
  rhubarbItems,
  rhubarbResults,
  rhubarbShapeWeights,
  rhubarbTrack,
  VOWEL_CHANNELS,
} from '../../eval/lib/rhubarb.js';
import { gridLength, holdOnGrid, VISEME_CLASSES } from '../../eval/lib/score.js';
import { WAWA_VISEME_WEIGHTS } from '../../eval/lib/systems.js';
import { MOUTH_SHAPES } from '../../src/core/formats/index.js';

const visemes = readVisemeTable(join(ROOT, 'eval/visemes.json'));
const scratch = mkdtempSync(join(tmpdir(), 'lipsync-rhubarb-test-'));
afterAll(() => rmSync(scratch, { recursive: true, force: true }));

/** Rhubarb 1.14.0's JSON export of eval/corpus-real/en_astdev_im_sorry.wav (PocketSphinx), as it printed it. */
const RECORDED_JSON = `{
  "metadata": {
    "soundFile": "/tmp/lipsync-rhubarb-EhuRxe/en_astdev_im_sorry.wav",
    "duration": 1.02
  },
  "mouthCues": [
    { "start": 0.00, "end": 0.07, "value": "X" },
    { "start": 0.07, "end": 0.13, "value": "C" },
    { "start": 0.13, "end": 0.19, "value": "B" },
    { "start": 0.19, "end": 0.44, "value": "A" },
    { "start": 0.44, "end": 0.48, "value": "B" },
    { "start": 0.48, "end": 0.59, "value": "D" },
    { "start": 0.59, "end": 0.87, "value": "B" },
    { "start": 0.87, "end": 1.02, "value": "X" }
  ]
}
`;

/**
 * A stand-in for the Rhubarb binary, run as a real process: `--version` prints what Rhubarb 1.14.0 prints; otherwise
 * it logs its arguments and the WAV's rate to calls.log beside it, refuses rates below 16 kHz as Rhubarb does, and
 * prints the recorded cues (cut to the file's duration) in Rhubarb's JSON layout.
 */
function fakeRhubarb(name: string, body?: string): string {
  const dir = join(scratch, name);
  mkdirSync(dir, { recursive: true });
  const path = join(dir, 'rhubarb');
  const cues = JSON.parse(RECORDED_JSON).mouthCues;
  const script =
    body ??
    `const fs = require('node:fs');
const path = require('node:path');
const args = process.argv.slice(2);
if (args.includes('--version')) { process.stdout.write('\\nRhubarb Lip Sync version 1.14.0\\n\\n'); process.exit(0); }
const file = args[args.length - 1];
const wav = fs.readFileSync(file);
const rate = wav.readUInt32LE(24);
let offset = 12; let dataBytes = 0;
while (offset + 8 <= wav.length) { const id = wav.toString('ascii', offset, offset + 4); const size = wav.readUInt32LE(offset + 4); if (id === 'data') { dataBytes = size; break; } offset += 8 + size + (size & 1); }
fs.appendFileSync(path.join(__dirname, 'calls.log'), JSON.stringify({ args, rate }) + '\\n');
if (rate < 16000) { process.stderr.write('[Fatal] Application terminating with error: Error processing file ' + file + '.\\nUpsampling not supported. Input sample rate must not be below 16000Hz.\\n'); process.exit(1); }
const duration = Math.round((dataBytes / 2 / rate) * 100) / 100;
const cues = ${JSON.stringify(cues)}.filter((c) => c.start < duration).map((c) => ({ ...c, end: Math.min(c.end, duration) }));
const lines = cues.map((c) => '    { "start": ' + c.start.toFixed(2) + ', "end": ' + c.end.toFixed(2) + ', "value": "' + c.value + '" }');
process.stdout.write('{\\n  "metadata": {\\n    "soundFile": ' + JSON.stringify(file) + ',\\n    "duration": ' + duration.toFixed(2) + '\\n  },\\n  "mouthCues": [\\n' + lines.join(',\\n') + '\\n  ]\\n}\\n');
`;
  writeFileSync(path, `#!${process.execPath}\n${script}`);
  chmodSync(path, 0o755);
  return path;
}

const calls = (binary: string): { args: string[]; rate: number }[] => {
  const log = join(binary, '..', 'calls.log');
  return existsSync(log)
    ? readFileSync(log, 'utf8')
        .trim()
        .split('\n')
        .map((line) => JSON.parse(line))
    : [];
};

const item = (id: string, sampleRate: number, seconds: number, lang = 'en'): CorpusItem => ({
  id,
  text: '',
  lang,
  sex: 'F',
  voice: 'v',
  phoneSetName: 'arpabet',
  phoneSet: { vowels: new Set(['AA']), fricatives: new Set(['S']) },
  variant: 'orig',
  sampleRate,
  samples: Float32Array.from(
    { length: Math.round(sampleRate * seconds) },
    (_, i) => 0.3 * Math.sin(i * (0.7 + id.length)),
  ),
  duration: seconds,
  labels: [
    { start: 0, end: seconds / 2, phone: 'pau', viseme: 'sil' },
    { start: seconds / 2, end: seconds, phone: 'AA', viseme: 'open' },
  ],
});

describe('Rhubarb JSON and the shape mapping', () => {
  it('reads the cues of a recorded export', () => {
    const cues = parseRhubarbJson(RECORDED_JSON, 'recorded.json');
    expect(cues).toHaveLength(8);
    expect(cues[3]).toEqual({ start: 0.19, end: 0.44, value: 'A' });
    expect(cues.map((c) => c.value).join('')).toBe('XCBABDBX');
  });

  it('rejects what is not Rhubarb JSON', () => {
    expect(() => parseRhubarbJson('Rhubarb Lip Sync', 'a')).toThrow(/^lipsync-live: a: Rhubarb's output is not JSON/);
    expect(() => parseRhubarbJson('{"cues": []}', 'b')).toThrow(/^lipsync-live: b: Rhubarb's output has no mouthCues/);
    expect(() => parseRhubarbJson('{"mouthCues": [{"start": 0, "end": 0.1, "value": "Y"}]}', 'c')).toThrow(
      /^lipsync-live: c: mouth cue 0: unknown shape "Y"/,
    );
    const overlapping =
      '{"mouthCues": [{"start": 0, "end": 0.2, "value": "A"}, {"start": 0.1, "end": 0.3, "value": "B"}]}';
    expect(() => parseRhubarbJson(overlapping, 'd')).toThrow(
      /^lipsync-live: d: mouth cue 1: times 0.1–0.3 out of order/,
    );
    expect(() => parseRhubarbJson('{"mouthCues": [{"start": "0", "end": 0.1, "value": "A"}]}', 'e')).toThrow(
      /start and end must be numbers/,
    );
  });

  it('scores each shape as the corpus target of the class of the phones it is named after', () => {
    const weights = rhubarbShapeWeights(visemes.targets);
    for (const shape of MOUTH_SHAPES) {
      expect(VISEME_CLASSES).toContain(RHUBARB_SHAPE_CLASS[shape]);
      const target = visemes.targets[RHUBARB_SHAPE_CLASS[shape]];
      expect(weights[shape]).toEqual({ kiss: target.kiss, lipsClosed: target.closed, mouthOpen: target.jaw });
    }
    expect(weights.A).toEqual({ kiss: 0, lipsClosed: 1, mouthOpen: 0 });
    expect(weights.X).toEqual({ kiss: 0, lipsClosed: 0, mouthOpen: 0 });
    // The same phones give the same weights through wawa-lipsync's visemes (both follow eval/visemes.json).
    const samePhones = {
      A: 'viseme_PP',
      B: 'viseme_I',
      C: 'viseme_E',
      D: 'viseme_aa',
      E: 'viseme_O',
      F: 'viseme_U',
      G: 'viseme_FF',
      H: 'viseme_nn',
      X: 'viseme_sil',
    } as const;
    for (const [shape, viseme] of Object.entries(samePhones))
      expect(weights[shape as keyof typeof samePhones]).toEqual(WAWA_VISEME_WEIGHTS[viseme]);
  });

  it('samples the cues on a 10 ms frame grid that the scorer holds back to the cues', () => {
    const cues = parseRhubarbJson(RECORDED_JSON, 'recorded.json');
    // 1.1 s: the last 80 ms have no cue and are rest.
    const track = rhubarbTrack(cues, 1.1, visemes.targets);
    expect(track.times.length).toBe(110);
    expect(track.times[19]).toBeCloseTo(0.19, 12);
    const onGrid = holdOnGrid(track.times, track.lipsClosed, gridLength(1.1));
    // Grid point k is at 5 + 10k ms: A holds from 0.19 to 0.44 s, i.e. points 19 … 43.
    expect(onGrid[18]).toBe(0);
    expect(Array.from(onGrid.slice(19, 44))).toEqual(new Array(25).fill(1));
    expect(onGrid[44]).toBe(0);
    const open = holdOnGrid(track.times, track.mouthOpen, gridLength(1.1));
    expect(open[50]).toBe(1); // D
    expect(open[60]).toBe(0.35); // B
    expect(open[105]).toBe(0); // after the last cue: X
  });

  it('fills the vowel channels one-hot: D a, C e, B i, F u, E o, none for A G H X', () => {
    expect(RHUBARB_SHAPE_VOWEL).toEqual({ D: 'a', C: 'e', B: 'i', F: 'u', E: 'o' });
    const shapes = MOUTH_SHAPES.map((value, i) => ({ start: i * 0.1, end: (i + 1) * 0.1, value }));
    const track = rhubarbTrack(shapes, shapes.length * 0.1, visemes.targets);
    const vowels = track.vowels as NonNullable<typeof track.vowels>;
    expect(Object.keys(vowels)).toEqual([...VOWEL_CHANNELS]);
    MOUTH_SHAPES.forEach((shape, i) => {
      const frame = i * 10 + 5;
      const on = VOWEL_CHANNELS.filter((v) => vowels[v][frame] === 1);
      const total = VOWEL_CHANNELS.reduce((sum, v) => sum + (vowels[v][frame] as number), 0);
      expect(on).toEqual(RHUBARB_SHAPE_VOWEL[shape] ? [RHUBARB_SHAPE_VOWEL[shape]] : []);
      expect(total).toBe(on.length);
    });
  });
});

describe('the Rhubarb runner (a fake binary, run as a process)', () => {
  it('checks the binary by its --version', () => {
    expect(checkRhubarb(fakeRhubarb('version'))).toEqual({
      path: join(scratch, 'version', 'rhubarb'),
      version: '1.14.0',
    });
  });

  it('refuses a missing path, a folder, a file that is not executable and a program that is not Rhubarb', () => {
    expect(() => checkRhubarb(join(scratch, 'nowhere', 'rhubarb'))).toThrow(
      /^lipsync-live: --rhubarb .*nowhere\/rhubarb: no such file$/,
    );
    expect(() => checkRhubarb(scratch)).toThrow(/^lipsync-live: --rhubarb .*: not a file$/);
    const plain = join(scratch, 'plain-file');
    writeFileSync(plain, 'not a program');
    chmodSync(plain, 0o644);
    expect(() => checkRhubarb(plain)).toThrow(/^lipsync-live: --rhubarb .*plain-file: not executable$/);
    const other = fakeRhubarb('other', 'process.stdout.write("ffmpeg version 5.1\\n");');
    expect(() => checkRhubarb(other)).toThrow(
      /^lipsync-live: --rhubarb .*: not Rhubarb Lip Sync \(`--version` exited 0 and printed "ffmpeg version 5.1"\)$/,
    );
  });

  it('runs each recogniser once per audio, resamples 8 kHz to 16 kHz, and answers again from the cache', () => {
    const binary = checkRhubarb(fakeRhubarb('runs'));
    const cache = join(scratch, 'runs-cache');
    const telephone = item('tel', 8000, 0.6);
    const first = rhubarbCues(binary, telephone, 'phonetic', cache);
    expect(first.cached).toBe(false);
    expect(first.cues.map((c) => c.value).join('')).toBe('XCBABDB');
    expect(first.cues[first.cues.length - 1]?.end).toBe(0.6);
    const [call] = calls(binary.path);
    expect(call?.rate).toBe(16000);
    expect(call?.args.slice(0, 7)).toEqual(['-r', 'phonetic', '-f', 'json', '--extendedShapes', 'GHX', '-q']);
    expect(rhubarbCues(binary, telephone, 'phonetic', cache)).toEqual({ cues: first.cues, cached: true });
    expect(calls(binary.path)).toHaveLength(1);
    rhubarbCues(binary, telephone, 'pocketSphinx', cache);
    rhubarbCues(binary, item('wideband', 48000, 0.3), 'phonetic', cache);
    expect(calls(binary.path).map((c) => [c.args[1], c.rate])).toEqual([
      ['phonetic', 16000],
      ['pocketSphinx', 16000],
      ['phonetic', 48000],
    ]);
    expect(readdirSync(cache).sort()).toEqual(['1.14.0-phonetic-GHX', '1.14.0-pocketSphinx-GHX']);
  });

  it('scores the phonetic recogniser on every item and PocketSphinx on the English ones', () => {
    const binary = checkRhubarb(fakeRhubarb('scores'));
    const items = [item('one', 16000, 1.1), item('second', 16000, 1.1, 'es')];
    expect(rhubarbItems(items, 'pocketSphinx').map((i) => i.id)).toEqual(['one']);
    const lines: string[] = [];
    const results = rhubarbResults(binary, items, visemes.targets, join(scratch, 'scores-cache'), (l) => lines.push(l));
    expect(results.map((r) => [r.system, r.items.length])).toEqual([
      ['Rhubarb 1.14.0 phonetic', 2],
      ['Rhubarb 1.14.0 PocketSphinx (English items)', 1],
    ]);
    expect(results[0]?.groups['lang:es']).toBeDefined();
    expect(results[1]?.groups['lang:es']).toBeUndefined();
    expect(Number.isFinite(results[0]?.pooled.openR)).toBe(true);
    expect(lines.at(-1)).toBe('Rhubarb pocketSphinx: 1/1 items (1 run, the rest cached)');
  });

  it('reports a failing run with what Rhubarb said, and caches nothing', () => {
    const failing = fakeRhubarb(
      'failing',
      `if (process.argv.includes('--version')) { console.log('Rhubarb Lip Sync version 1.14.0'); process.exit(0); }
process.stderr.write('[Fatal] Application terminating with error: Error processing file.\\n'); process.exit(1);`,
    );
    const cache = join(scratch, 'failing-cache');
    expect(() => rhubarbCues(checkRhubarb(failing), item('x', 16000, 0.2), 'phonetic', cache)).toThrow(
      /^lipsync-live: Rhubarb 1.14.0 \(phonetic\) on x: exited 1: \[Fatal\] Application terminating with error: Error processing file\.$/,
    );
    expect(existsSync(cache)).toBe(false);
    const garbage = fakeRhubarb(
      'garbage',
      `if (process.argv.includes('--version')) { console.log('Rhubarb Lip Sync version 1.14.0'); process.exit(0); }
console.log('0.00\\tX');`,
    );
    expect(() => rhubarbCues(checkRhubarb(garbage), item('x', 16000, 0.2), 'phonetic', cache)).toThrow(
      /on x: Rhubarb's output is not JSON/,
    );
  });
});

describe('npm run eval with --rhubarb (processes)', () => {
  const runEval = (args: string[]) => runEvalScript('eval/run.ts', args);

  it('fails at once, with a prefixed message and no stack trace, when the binary is not there', () => {
    const run = runEval(['--rhubarb', join(scratch, 'missing-rhubarb')]);
    expect(run.status).toBe(1);
    expect(run.stderr).toMatch(/^lipsync-live: --rhubarb .*missing-rhubarb: no such file\n$/);
    expect(run.stdout).toBe('');
  });

  it('prints the measured rows with a binary and "not re-measured" without one', () => {
    // A two-item corpus cut from the committed recorded sample (one 8 kHz, one 16 kHz item).
    const corpus = join(scratch, 'corpus-two');
    mkdirSync(corpus);
    const source = join(ROOT, 'eval/corpus-real');
    const entries = (JSON.parse(readFileSync(join(source, 'corpus.json'), 'utf8')) as { id: string; sr: number }[])
      .filter((entry, index, all) => all.findIndex((other) => other.sr === entry.sr) === index)
      .filter((entry) => entry.sr <= 16000);
    expect(entries.map((e) => e.sr)).toEqual([8000, 16000]);
    writeFileSync(join(corpus, 'corpus.json'), JSON.stringify(entries));
    for (const { id } of entries)
      for (const ext of ['wav', 'lab']) copyFileSync(join(source, `${id}.${ext}`), join(corpus, `${id}.${ext}`));
    expect(
      loadCorpus(corpus, visemes).items.map(
        (i) => decodeWav(readFileSync(join(corpus, `${i.id}.wav`)), i.id).sampleRate,
      ),
    ).toEqual([8000, 16000]);
    const out = join(scratch, 'out-two');
    const common = ['--corpus', corpus, '--out', out, '--no-wawa', '--variants', 'orig'];
    const binary = fakeRhubarb('eval');
    const measured = runEval([...common, '--rhubarb', binary, '--rhubarb-cache', join(scratch, 'eval-cache')]);
    expect(measured.stderr).not.toMatch(/lipsync-live:/);
    expect(measured.status).toBe(0);
    expect(measured.stdout).toMatch(/\n\| Rhubarb 1\.14\.0 phonetic \| \d\.\d\d \|/);
    expect(measured.stdout).toMatch(/\n\| Rhubarb 1\.14\.0 PocketSphinx \(English items\) \| \d\.\d\d \|/);
    expect(measured.stdout).not.toMatch(/not re-measured/);
    const report = JSON.parse(readFileSync(join(out, 'corpus-two.json'), 'utf8'));
    expect(report.rhubarb).toMatchObject({
      measured: true,
      version: '1.14.0',
      binary: 'rhubarb',
      extendedShapes: 'GHX',
    });
    expect(report.results.orig.map((r: { system: string }) => r.system)).toContain('Rhubarb 1.14.0 phonetic');
    expect(calls(binary).map((c) => c.rate)).toEqual([16000, 16000, 16000, 16000]);

    const unmeasured = runEval(common);
    expect(unmeasured.status).toBe(0);
    expect(unmeasured.stdout).toMatch(/\n\| Rhubarb \(not re-measured: run with --rhubarb PATH\) \| – \|/);
    expect(JSON.parse(readFileSync(join(out, 'corpus-two.json'), 'utf8')).rhubarb).toEqual({
      measured: false,
      quoted: null,
    });
  }, 240_000);
});
