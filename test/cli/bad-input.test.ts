import { execFileSync } from 'node:child_process';
import {
  copyFileSync,
  createReadStream,
  mkdirSync,
  readFileSync,
  readdirSync,
  rmSync,
  statSync,
  writeFileSync,
} from 'node:fs';
import { join } from 'node:path';
import { describe, expect, it, vi } from 'vitest';
import { buildWav, sine } from '../helpers/wav-builder.js';
import { runCli, runCliStreaming, scratchDir, type CliRun } from '../helpers/cli.js';

vi.setConfig({ testTimeout: 180_000 });

const speech = new URL('../fixtures/speech-22050.wav', import.meta.url).pathname;
const tone = sine(16000, 0.5, 220, 0.5);
const good = buildWav({ sampleRate: 16000, channels: [tone] });

/** The one stderr line a failed input must give: prefix, the file, a problem; no trace. */
function expectOneErrorLine(run: CliRun, file: string, problem: RegExp): void {
  const lines = run.stderr.split('\n').filter((line) => line !== '');
  expect(lines, run.stderr).toHaveLength(1);
  expect(lines[0]?.startsWith(`lipsync-live: ${file}: `), lines[0]).toBe(true);
  expect(lines[0]).toMatch(problem);
  expect(run.stderr).not.toMatch(/^\s+at /m);
  expect(run.stdout).not.toMatch(/NaN|Infinity/);
}

/** Every file under `dir`, relative. */
function filesUnder(dir: string): string[] {
  return readdirSync(dir, { recursive: true }).map(String).sort();
}

const cases: [string, () => Buffer, RegExp][] = [
  [
    'a truncated WAV (cut inside the header)',
    () => good.subarray(0, 30),
    /truncated WAV: the file ends inside the fmt chunk/,
  ],
  ['a zero-length file', () => Buffer.alloc(0), /empty file \(0 bytes\)/],
  [
    'a header claiming more data than exists',
    () => good.subarray(0, good.length - 1000),
    /truncated WAV: the data chunk declares 16000 bytes but the file ends after 15000/,
  ],
  [
    'a chunk size of 4 GB',
    () => buildWav({ sampleRate: 16000, channels: [tone], dataSizeOverride: 0xffffffff }),
    /declares 4294967295 bytes/,
  ],
  [
    'an unsupported codec',
    () => buildWav({ channels: [tone], formatTag: 0x0011 }),
    /unsupported WAV codec IMA ADPCM \(0x0011\)/,
  ],
  [
    'text renamed to .wav',
    () => Buffer.from('These are my lines for scene 2.\n'),
    /not a supported audio file \(it looks like text\)/,
  ],
  [
    'NaN float samples',
    () =>
      buildWav({ encoding: 'float', bits: 32, channels: [[...tone.slice(0, 4000), Number.NaN, ...tone.slice(4000)]] }),
    /sample 4000 \(at 0\.250 s\) is NaN/,
  ],
  [
    'Infinity float samples',
    () => buildWav({ encoding: 'float', bits: 64, channels: [[0.1, Number.NEGATIVE_INFINITY, 0.1]] }),
    /sample 1 .* is -Infinity/,
  ],
];

describe('bad input: one clear line, non-zero exit, no partial output', () => {
  for (const [name, make, problem] of cases) {
    it(`${name}`, () => {
      const dir = scratchDir();
      const file = join(dir, 'bad.wav');
      writeFileSync(file, make());
      const toStdout = runCli(['analyze', file]);
      expect(toStdout.status).toBe(1);
      expect(toStdout.stdout).toBe('');
      expectOneErrorLine(toStdout, file, problem);

      // In a batch the bad file fails alone: the good one is written, nothing is left for the bad one.
      writeFileSync(join(dir, 'good.wav'), good);
      const batch = runCli(['analyze', file, join(dir, 'good.wav'), '--out-dir', join(dir, 'out')]);
      expect(batch.status).toBe(1);
      expectOneErrorLine(batch, file, problem);
      expect(filesUnder(join(dir, 'out'))).toEqual(['good.json']);
    });
  }

  it('a folder without audio', () => {
    const dir = scratchDir();
    mkdirSync(join(dir, 'empty', 'deeper'), { recursive: true });
    writeFileSync(join(dir, 'empty', 'readme.txt'), 'no audio here');
    const run = runCli(['analyze', join(dir, 'empty')]);
    expect(run.status).toBe(1);
    expectOneErrorLine(run, join(dir, 'empty'), /no audio files \(\.wav .*\) in this folder/);
  });

  it('an input that does not exist', () => {
    const run = runCli(['analyze', '/nonexistent/take.wav']);
    expect(run.status).toBe(1);
    expectOneErrorLine(run, '/nonexistent/take.wav', /file not found/);
  });

  it('an input that does not exist, with -o: not found (exit 1), not a usage error, and no output written', () => {
    const dir = scratchDir();
    const output = join(dir, 'out.csv');
    const run = runCli(['analyze', join(dir, 'missing.wav'), '-o', output]);
    expect(run.status).toBe(1);
    expectOneErrorLine(run, join(dir, 'missing.wav'), /file not found/);
    expect(filesUnder(dir)).toEqual([]);
  });

  it('-o with two inputs is still a usage error, even when one of them is missing', () => {
    const dir = scratchDir();
    const run = runCli(['analyze', speech, join(dir, 'missing.wav'), '-o', join(dir, 'out.csv')]);
    expect(run.status).toBe(2);
    expect(run.stderr).toMatch(/-o\/--output takes a single input file; use --out-dir for several/);
  });

  it('an unwritable output path', () => {
    const dir = scratchDir();
    writeFileSync(join(dir, 'a-file'), 'I am a file, not a folder');
    const output = join(dir, 'a-file', 'track.json');
    const run = runCli(['analyze', speech, '-o', output]);
    expect(run.status).toBe(1);
    expectOneErrorLine(run, speech, /cannot write .*track\.json: a part of the path is not a folder/);
    expect(filesUnder(dir)).toEqual(['a-file']);
  });

  it('an output path that is a folder: the rename fails, the temporary file is removed', () => {
    const dir = scratchDir();
    mkdirSync(join(dir, 'track.json', 'inside'), { recursive: true });
    const run = runCli(['analyze', speech, '-o', join(dir, 'track.json')]);
    expect(run.status).toBe(1);
    expectOneErrorLine(run, speech, /cannot write .*track\.json: /);
    expect(filesUnder(dir)).toEqual(['track.json', 'track.json/inside']);
  });

  it('a file that disappears mid-batch', async () => {
    const dir = scratchDir();
    mkdirSync(join(dir, 'in'));
    // A long first file keeps the batch busy while the test deletes the second one.
    const long = new Float64Array(16000 * 120);
    for (let i = 0; i < long.length; i++) long[i] = 0.3 * Math.sin(i / 7) * Math.sin(i / 3000);
    writeFileSync(join(dir, 'in', 'a-long.wav'), buildWav({ sampleRate: 16000, channels: [long] }));
    copyFileSync(speech, join(dir, 'in', 'b-vanishes.wav'));
    copyFileSync(speech, join(dir, 'in', 'c.wav'));
    const vanishing = join(dir, 'in', 'b-vanishes.wav');
    const run = await runCliStreaming(
      ['analyze', join(dir, 'in'), '--out-dir', join(dir, 'out'), '--jobs', '1', '--machine-readable'],
      (line) => {
        if ((JSON.parse(line) as { type: string }).type === 'start') rmSync(vanishing);
      },
    );
    expect(run.status).toBe(1);
    const events = run.stderr
      .trim()
      .split('\n')
      .map((line) => JSON.parse(line) as Record<string, unknown>);
    const failures = events.filter((event) => event.type === 'failure');
    expect(failures).toEqual([
      {
        type: 'failure',
        file: vanishing,
        index: 1,
        message: `lipsync-live: ${vanishing}: file not found (was it moved or deleted?)`,
      },
    ]);
    expect(events[events.length - 1]).toEqual({ type: 'done', succeeded: 2, failed: 1 });
    expect(filesUnder(join(dir, 'out'))).toEqual(['a-long.json', 'c.json']);
  });
});

describe('outputs that are not regular files', () => {
  it('writes into a FIFO in place instead of renaming over it', async () => {
    const dir = scratchDir();
    const fifo = join(dir, 'pipe');
    execFileSync('mkfifo', [fifo]);
    const received = new Promise<string>((resolve, reject) => {
      let text = '';
      createReadStream(fifo, { encoding: 'utf8' })
        .on('data', (chunk) => (text += chunk))
        .on('end', () => resolve(text))
        .on('error', reject);
    });
    const run = await runCliStreaming(['analyze', speech, '-o', fifo, '-f', 'csv'], () => undefined);
    expect(run.status).toBe(0);
    expect((await received).split('\n')[0]).toBe('time,kiss,lipsClosed,mouthOpen');
    expect(statSync(fifo).isFIFO()).toBe(true);
  });
});

describe('interruption', () => {
  it('exits 130 on SIGINT, promptly, leaving no temporary or partial output', async () => {
    const dir = scratchDir();
    mkdirSync(join(dir, 'in'));
    const long = new Float64Array(16000 * 300);
    for (let i = 0; i < long.length; i++) long[i] = 0.3 * Math.sin(i / 7) * Math.sin(i / 3000);
    const bytes = buildWav({ sampleRate: 16000, channels: [long] });
    for (const name of ['a.wav', 'b.wav', 'c.wav']) writeFileSync(join(dir, 'in', name), bytes);
    let signalled = false;
    const run = await runCliStreaming(
      ['analyze', join(dir, 'in'), '--out-dir', join(dir, 'out'), '--jobs', '2', '--machine-readable'],
      (line, child) => {
        if (!signalled && (JSON.parse(line) as { type: string }).type === 'progress') {
          signalled = true;
          child.kill('SIGINT');
        }
      },
    );
    expect(run.status).toBe(130);
    expect(run.stderr).toMatch(/lipsync-live: interrupted \(SIGINT\)/);
    expect(run.stderr).not.toMatch(/^\s+at /m);
    let written: string[] = [];
    try {
      written = filesUnder(join(dir, 'out'));
    } catch {
      written = [];
    }
    for (const name of written) {
      expect(name.endsWith('.tmp')).toBe(false);
      expect(() => JSON.parse(readFileSync(join(dir, 'out', name), 'utf8'))).not.toThrow();
    }
  });
});
