import { spawn } from 'node:child_process';
import { readFileSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { describe, expect, it, vi } from 'vitest';
import { RIGS } from '../../src/core/rigs.js';
import { CLI, HANG_TIMEOUT_MS, runCli, scratchDir, type CliRun } from '../helpers/cli.js';
import { buildWav } from '../helpers/wav-builder.js';
import { readWav } from '../helpers/wav.js';

vi.setConfig({ testTimeout: 180_000 });

const speechPath = new URL('../fixtures/speech-22050.wav', import.meta.url).pathname;
const speech = readWav(speechPath);
/** Bytes of 100 ms of 16-bit mono PCM at the fixture's rate. */
const PIECE_BYTES = Math.round(speech.sampleRate / 10) * 2;

/** Mono samples as s16le bytes; the fixture is 16-bit, so this gives back its exact samples. */
function s16le(samples: Float32Array): Buffer {
  const bytes = Buffer.alloc(samples.length * 2);
  for (let i = 0; i < samples.length; i++) {
    bytes.writeInt16LE(Math.max(-32768, Math.min(32767, Math.round((samples[i] as number) * 32768))), i * 2);
  }
  return bytes;
}

/** The fixture twice over (8.8 s): long enough that the process's start-up is a small part of the stream. */
const long = new Float32Array(speech.samples.length * 2);
long.set(speech.samples, 0);
long.set(speech.samples, speech.samples.length);
const longPcm = s16le(long);

/** A scratch WAV holding `samples` (16-bit mono at the fixture's rate): the file the stream is compared with. */
function wavFile(samples: Float32Array, name = 'same.wav'): string {
  const path = join(scratchDir(), name);
  writeFileSync(path, buildWav({ sampleRate: speech.sampleRate, channels: [samples] }));
  return path;
}

/** A finished run: exit status and both streams. */
type StdinRun = CliRun;

/** Runs the command with `input` as its standard input, written at once. */
const runWithStdin = (args: string[], input: Buffer): StdinRun => runCli(args, { input });

interface PacedRun extends StdinRun {
  /** Pieces written to stdin when the first whole line arrived on stdout (−1: none arrived). */
  piecesAtFirstLine: number;
  /** All pieces. */
  pieces: number;
}

/**
 * Writes `input` to the command's stdin in pieces of `pieceBytes`, one every `intervalMs`, and notes how many had
 * been written when the first whole line came out.
 */
function runPaced(args: string[], input: Buffer, pieceBytes: number, intervalMs: number): Promise<PacedRun> {
  return new Promise((resolve, reject) => {
    const child = spawn(process.execPath, [CLI, ...args], { stdio: ['pipe', 'pipe', 'pipe'] });
    const timer = setTimeout(() => child.kill('SIGKILL'), HANG_TIMEOUT_MS);
    const pieces = Math.ceil(input.length / pieceBytes);
    let written = 0;
    let piecesAtFirstLine = -1;
    let stdout = '';
    let stderr = '';
    child.stdout.setEncoding('utf8').on('data', (chunk: string) => {
      stdout += chunk;
      if (piecesAtFirstLine < 0 && stdout.includes('\n')) piecesAtFirstLine = written;
    });
    child.stderr.setEncoding('utf8').on('data', (chunk: string) => (stderr += chunk));
    child.stdin.on('error', () => undefined);
    const send = (): void => {
      if (written === pieces) {
        child.stdin.end();
        return;
      }
      child.stdin.write(input.subarray(written * pieceBytes, (written + 1) * pieceBytes));
      written++;
      setTimeout(send, intervalMs);
    };
    send();
    child.on('error', reject);
    child.on('close', (status) => {
      clearTimeout(timer);
      resolve({ status, stdout, stderr, piecesAtFirstLine, pieces });
    });
  });
}

/** A copy of a WAV with the RIFF size and the data chunk's size replaced, as a writer that cannot seek leaves them. */
function withDataSize(wav: Buffer, size: number): Buffer {
  const bytes = Buffer.from(wav);
  bytes.writeUInt32LE(size, bytes.indexOf('data') + 4);
  bytes.writeUInt32LE(size === 0 ? 0 : 0xffffffff, 4);
  return bytes;
}

type Line = Record<string, number>;

function parseLines(text: string): Line[] {
  expect(text === '' || text.endsWith('\n'), 'the output ends with a whole line').toBe(true);
  return text
    .split('\n')
    .filter((line) => line !== '')
    .map((line) => JSON.parse(line) as Line);
}

/** The largest difference between two line sequences, key by key; they must have the same frames and keys. */
function maxDeviation(actual: Line[], expected: Line[]): number {
  expect(actual.length).toBe(expected.length);
  let worst = 0;
  for (let k = 0; k < expected.length; k++) {
    const a = actual[k] as Line;
    const e = expected[k] as Line;
    expect(Object.keys(a)).toEqual(Object.keys(e));
    for (const key of Object.keys(e)) worst = Math.max(worst, Math.abs((a[key] as number) - (e[key] as number)));
  }
  return worst;
}

/** The one stderr line of a failure: the prefix, standard input, the problem; no stack trace. */
function expectStdinError(run: StdinRun, status: number, problem: RegExp): void {
  expect(run.status, run.stderr).toBe(status);
  const lines = run.stderr.split('\n').filter((line) => line !== '');
  expect(lines[0]).toMatch(/^lipsync-live: /);
  expect(lines[0]).toMatch(problem);
  expect(run.stderr).not.toMatch(/^\s+at /m);
  // Lines already streamed stay, but only whole ones.
  expect(run.stdout === '' || run.stdout.endsWith('\n')).toBe(true);
  for (const line of run.stdout.split('\n').filter((text) => text !== '')) expect(() => JSON.parse(line)).not.toThrow();
}

describe('lipsync analyze - (standard input)', () => {
  it('streams jsonl: PCM sent in 100 ms pieces at twice real time gives its first line before half is sent, and the frames of the file', async () => {
    const rate = String(speech.sampleRate);
    const run = await runPaced(
      ['analyze', '-', '--raw', 's16le', '--sample-rate', rate, '-f', 'jsonl'],
      longPcm,
      PIECE_BYTES,
      50,
    );
    expect(run.status, run.stderr).toBe(0);
    expect(run.stderr).toBe('');
    expect(run.piecesAtFirstLine).toBeGreaterThan(0);
    expect(run.piecesAtFirstLine).toBeLessThan(run.pieces / 2);
    const file = runCli(['analyze', wavFile(long), '-f', 'jsonl']);
    expect(file.status, file.stderr).toBe(0);
    const streamed = parseLines(run.stdout);
    expect(maxDeviation(streamed, parseLines(file.stdout))).toBeLessThanOrEqual(1e-4);
    // 8.8 s at 60 frames/s, frame 0 included.
    expect(streamed).toHaveLength(Math.floor((long.length / speech.sampleRate) * 60 + 1e-9) + 1);
    expect(Math.max(...streamed.map((line) => line.mouthOpen as number))).toBeGreaterThan(0.3);
  });

  it('gives the causal frames of the file with --causal, and equal bytes for every format at the end of the stream', () => {
    const rate = String(speech.sampleRate);
    const path = wavFile(speech.samples);
    const pcm = s16le(speech.samples);
    for (const extra of [
      ['-f', 'jsonl', '--causal'],
      ['-f', 'csv'],
      ['-f', 'rhubarb-tsv', '--preset', 'paper'],
      ['-f', 'jsonl', '--frame-rate', '24'],
      ['-f', 'jsonl', '--preset', 'paper', '--rig', 'vrm', '--vowels', 'on'],
      ['-f', 'csv', '--rig', 'oculus', '--vowels', 'off'],
    ]) {
      const streamed = runWithStdin(['analyze', '-', '--raw', 's16le', '--sample-rate', rate, ...extra], pcm);
      const file = runCli(['analyze', path, ...extra]);
      expect(streamed.status, streamed.stderr).toBe(0);
      expect(streamed.stdout, extra.join(' ')).toBe(file.stdout);
    }
  });

  it('reads f32le and interleaved channels, averaged to mono as a WAV file is', () => {
    const left = speech.samples;
    const right = speech.samples.map((value) => value * 0.5);
    const interleaved = Buffer.alloc(left.length * 8);
    for (let i = 0; i < left.length; i++) {
      interleaved.writeFloatLE(left[i] as number, i * 8);
      interleaved.writeFloatLE(right[i] as number, i * 8 + 4);
    }
    const path = join(scratchDir(), 'stereo.wav');
    writeFileSync(
      path,
      buildWav({ encoding: 'float', bits: 32, sampleRate: speech.sampleRate, channels: [left, right] }),
    );
    const args = ['--raw', 'f32le', '--sample-rate', String(speech.sampleRate), '--channels', '2', '-f', 'jsonl'];
    const streamed = runWithStdin(['analyze', '-', ...args], interleaved);
    const file = runCli(['analyze', path, '-f', 'jsonl']);
    expect(streamed.status, streamed.stderr).toBe(0);
    expect(streamed.stdout).toBe(file.stdout);
  });

  it('reads a WAV stream, also one written to a pipe with a placeholder data size (ffmpeg −1, sox 0x7ffff000, 0)', () => {
    const file = runCli(['analyze', speechPath, '-f', 'jsonl', '--rig', 'arkit']);
    const json = runCli(['analyze', speechPath, '-f', 'json']);
    expect(file.status, file.stderr).toBe(0);
    const wav = readFileSync(speechPath);
    for (const size of [null, 0xffffffff, 0x7ffff000, 0]) {
      const bytes = size === null ? wav : withDataSize(wav, size);
      const streamed = runWithStdin(['analyze', '-', '-f', 'jsonl', '--rig', 'arkit'], bytes);
      expect(streamed.status, streamed.stderr).toBe(0);
      expect(streamed.stdout, `data size ${size}`).toBe(file.stdout);
    }
    // Other formats come at the end, the same but for the source's name.
    const whole = runWithStdin(['analyze', '-', '-f', 'json'], wav);
    expect(whole.status, whole.stderr).toBe(0);
    expect(JSON.parse(whole.stdout).metadata.source).toBe('stdin');
    expect(whole.stdout.replace('"source":"stdin"', '"source":"speech-22050.wav"')).toBe(json.stdout);
  });

  it('writes -o FILE at the end of the stream', () => {
    const out = join(scratchDir(), 'out.jsonl');
    const run = runWithStdin(['analyze', '-', '-f', 'jsonl', '-o', out], readFileSync(speechPath));
    expect(run.status, run.stderr).toBe(0);
    expect(run.stdout).toBe('');
    expect(readFileSync(out, 'utf8')).toBe(runCli(['analyze', speechPath, '-f', 'jsonl']).stdout);
  });

  const rate = String(speech.sampleRate);
  const wav = readFileSync(speechPath);
  const errors: [string, string[], Buffer, number, RegExp][] = [
    [
      'raw PCM cut inside a sample',
      ['--raw', 's16le', '--sample-rate', rate],
      s16le(speech.samples).subarray(0, 44101),
      1,
      /standard input: truncated stream: it ends inside a sample frame \(1 of its 2 bytes\)/,
    ],
    [
      'a WAV whose header promises more than arrives',
      [],
      wav.subarray(0, 30000),
      1,
      /standard input: truncated WAV: the data chunk declares \d+ bytes but the file ends after \d+/,
    ],
    [
      'a WAV with a placeholder size cut inside a sample',
      [],
      withDataSize(wav, 0xffffffff).subarray(0, wav.indexOf('data') + 8 + 10001),
      1,
      /standard input: truncated WAV: it ends inside a sample frame \(1 of its 2 bytes\)/,
    ],
    [
      'a wrong --raw format',
      ['--raw', 's24le', '--sample-rate', rate],
      Buffer.alloc(100),
      2,
      /--raw must be one of s16le, f32le \(got "s24le"\)/,
    ],
    ['--raw without --sample-rate', ['--raw', 's16le'], Buffer.alloc(100), 2, /--raw needs --sample-rate HZ/],
    [
      'a sample rate out of range',
      ['--raw', 's16le', '--sample-rate', '100'],
      Buffer.alloc(100),
      2,
      /--sample-rate must be a whole number of Hz from 3000 to 768000 \(got 100\)/,
    ],
    [
      'a bad --channels',
      ['--raw', 's16le', '--sample-rate', rate, '--channels', '0'],
      Buffer.alloc(100),
      2,
      /--channels must be a whole number from 1 to 65535 \(got 0\)/,
    ],
    [
      '--sample-rate without --raw',
      ['--sample-rate', rate],
      wav,
      2,
      /--sample-rate and --channels describe --raw input/,
    ],
    [
      'not a WAV and no --raw',
      [],
      Buffer.from('ID3\u0004 not audio, an MP3 tag'),
      1,
      /standard input: not a WAV file: starts with "ID3\\x04", expected "RIFF"; standard input takes a WAV stream, or raw PCM with --raw/,
    ],
    [
      'an empty stream',
      ['--raw', 'f32le', '--sample-rate', rate],
      Buffer.alloc(0),
      1,
      /standard input: empty stream \(0 bytes\)/,
    ],
    [
      'a NaN sample in f32le',
      ['--raw', 'f32le', '--sample-rate', rate],
      Buffer.from(new Float32Array([0.1, 0.2, NaN, 0.3]).buffer),
      1,
      /sample 2 \(at 0\.000 s\) is NaN; audio samples must be finite/,
    ],
    ['--out-dir with standard input', ['--out-dir', 'x'], wav, 2, /--out-dir needs named inputs/],
  ];
  for (const [name, args, input, status, problem] of errors) {
    it(`fails clearly on ${name}`, () => {
      expectStdinError(runWithStdin(['analyze', '-', '-f', 'jsonl', ...args], input), status, problem);
    });
  }

  it('rejects --raw with named inputs and - beside other inputs (usage errors, nothing read)', () => {
    const raw = runCli(['analyze', speechPath, '--raw', 's16le', '--sample-rate', '16000']);
    expect(raw.status).toBe(2);
    expect(raw.stderr).toMatch(/^lipsync-live: --raw describes standard input: give - as the input\n/);
    const mixed = runCli(['analyze', '-', speechPath]);
    expect(mixed.status).toBe(2);
    expect(mixed.stderr).toMatch(/^lipsync-live: - \(standard input\) must be the only input\n/);
    expect(raw.stdout + mixed.stdout).toBe('');
  });
});

describe('-f jsonl', () => {
  it('writes one object per output frame with the numbers of -f json, on a file too', () => {
    const jsonl = runCli(['analyze', speechPath, '-f', 'jsonl']);
    const json = runCli(['analyze', speechPath, '-f', 'json']);
    expect(jsonl.status, jsonl.stderr).toBe(0);
    const lines = parseLines(jsonl.stdout);
    const parsed = JSON.parse(json.stdout) as { channels: string[]; frames: number[][] };
    expect(lines).toHaveLength(parsed.frames.length);
    expect(Object.keys(lines[0] as Line)).toEqual(['time', ...parsed.channels]);
    lines.forEach((line, k) => expect(Object.values(line)).toEqual(parsed.frames[k]));
    // The example line: 4 decimals, written as JSON numbers.
    expect(jsonl.stdout.split('\n')[1]).toMatch(
      /^\{"time":0\.0167,"kiss":[\d.]+,"lipsClosed":[\d.]+,"mouthOpen":[\d.]+\}$/,
    );
  });

  it('uses the rig channel names with --rig vrm, from a file and from a stream', () => {
    const file = runCli(['analyze', speechPath, '-f', 'jsonl', '--rig', 'vrm']);
    const stream = runWithStdin(['analyze', '-', '-f', 'jsonl', '--rig', 'vrm'], readFileSync(speechPath));
    expect(file.status, file.stderr).toBe(0);
    expect(stream.stdout).toBe(file.stdout);
    const lines = parseLines(file.stdout);
    expect(Object.keys(lines[0] as Line)).toEqual(['time', ...Object.keys(RIGS.vrm)]);
    expect(Object.keys(RIGS.vrm)).toEqual(['aa', 'ih', 'ou', 'ee', 'oh']);
    expect(Math.max(...lines.map((line) => line.aa as number))).toBeGreaterThan(0.3);
  });

  it.each(['oculus', 'arkit'])('streams the vowel-driven %s channels as the file gives them', (rig) => {
    // The first output frames are decided before the first analysis frame: they must take the zero vowels the
    // finished track gives them, not the rig's no-vowel fallback (viseme_sil, the linear mix).
    const file = runCli(['analyze', speechPath, '-f', 'jsonl', '--rig', rig]);
    const stream = runWithStdin(['analyze', '-', '-f', 'jsonl', '--rig', rig], readFileSync(speechPath));
    expect(file.status, file.stderr).toBe(0);
    expect(stream.stdout).toBe(file.stdout);
  });

  it.each([
    ['paper', 'on'],
    ['default', 'off'],
  ])('streams the vrm channels of --preset %s --vowels %s as the file gives them', (preset, vowels) => {
    const args = ['-f', 'jsonl', '--rig', 'vrm', '--preset', preset, '--vowels', vowels];
    const file = runCli(['analyze', speechPath, ...args]);
    const stream = runWithStdin(['analyze', '-', ...args], readFileSync(speechPath));
    expect(file.status, file.stderr).toBe(0);
    expect(stream.status, stream.stderr).toBe(0);
    expect(stream.stdout).toBe(file.stdout);
    // The flag reaches the stream: it differs from the preset's own choice.
    const other = runWithStdin(
      ['analyze', '-', '-f', 'jsonl', '--rig', 'vrm', '--preset', preset],
      readFileSync(speechPath),
    );
    expect(other.stdout).not.toBe(stream.stdout);
  });

  it('refuses a bad --vowels before reading standard input', () => {
    const run = runWithStdin(['analyze', '-', '--vowels', 'true'], readFileSync(speechPath));
    expect(run.status).toBe(2);
    expect(run.stdout).toBe('');
    expect(run.stderr.split('\n')[0]).toBe('lipsync-live: --vowels must be one of on, off (got "true")');
  });
});
