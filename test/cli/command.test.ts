import { spawnSync } from 'node:child_process';
import { mkdirSync, readFileSync, readdirSync, writeFileSync, copyFileSync, existsSync } from 'node:fs';
import { join } from 'node:path';
import { describe, expect, it, vi } from 'vitest';
import * as THREE from 'three';
import { analyzeBuffer, DEFAULT_PRESET, OfflineAnalysis, PRESETS, PRESET_NAMES } from '../../src/core/index.js';
import { EXPORTERS, FORMAT_NAMES, TrackBuilder } from '../../src/core/formats/index.js';
import { RIGS, RIG_NAMES, evaluateChannel, type RigName } from '../../src/core/rigs.js';
import type { LipSyncOptions } from '../../src/core/index.js';
import { readWav } from '../helpers/wav.js';
import { buildWav } from '../helpers/wav-builder.js';
import { CLI, runCli, scratchDir } from '../helpers/cli.js';

// Each case spawns the real command; a loaded 2-core machine makes that slow, never a hang (runCli kills at 60 s).
vi.setConfig({ testTimeout: 180_000 });

const fixture = (name: string): string => new URL(`../fixtures/${name}`, import.meta.url).pathname;
const speech44 = fixture('speech-44100.wav');

function shiftOf(args: string[]): number {
  const run = runCli(['analyze', speech44, '--frame-rate', '5', ...args]);
  expect(run.status).toBe(0);
  return JSON.parse(run.stdout).metadata.shift as number;
}

function noStackTrace(text: string): void {
  expect(text).not.toMatch(/^\s+at /m);
  expect(text).not.toMatch(/Error:/);
}

function correlation(a: number[], b: number[]): number {
  const n = Math.min(a.length, b.length);
  const mean = (x: number[]): number => x.slice(0, n).reduce((s, v) => s + v, 0) / n;
  const ma = mean(a);
  const mb = mean(b);
  let ab = 0;
  let aa = 0;
  let bb = 0;
  for (let i = 0; i < n; i++) {
    ab += ((a[i] as number) - ma) * ((b[i] as number) - mb);
    aa += ((a[i] as number) - ma) ** 2;
    bb += ((b[i] as number) - mb) ** 2;
  }
  return ab / Math.sqrt(aa * bb);
}

describe('lipsync: help, version, usage errors', () => {
  it('prints help listing every preset, format and rig, exit 0', () => {
    const run = runCli(['--help']);
    expect(run.status).toBe(0);
    for (const name of [...PRESET_NAMES, ...FORMAT_NAMES, ...RIG_NAMES]) expect(run.stdout).toContain(name);
    expect(run.stdout).toMatch(/Exit codes: 0/);
  });

  it('prints the package version', () => {
    const manifest = JSON.parse(readFileSync(new URL('../../package.json', import.meta.url), 'utf8')) as {
      version: string;
    };
    const run = runCli(['--version']);
    expect(run.status).toBe(0);
    expect(run.stdout.trim()).toBe(`lipsync-live ${manifest.version}`);
  });

  const usage: [string, string[], RegExp][] = [
    ['no command', [], /no command given/],
    ['an unknown command', ['bake', 'a.wav'], /unknown command "bake"/],
    ['no input', ['analyze'], /at least one input/],
    ['an unknown option', ['analyze', speech44, '--colour'], /Unknown option '--colour'/],
    ['an unknown format', ['analyze', speech44, '-f', 'xml'], /--format must be one of csv, tsv/],
    [
      'an unknown preset',
      ['analyze', speech44, '--preset', 'loud'],
      new RegExp(`--preset must be one of ${PRESET_NAMES.join(', ')}`),
    ],
    ['an unknown rig', ['analyze', speech44, '--rig', 'maya'], /--rig must be one of paper, arkit, oculus, vrm/],
    ['a frame rate of 0', ['analyze', speech44, '--frame-rate', '0'], /--frame-rate must be > 0/],
    ['a non-numeric sensitivity', ['analyze', speech44, '--sensitivity', 'high'], /--sensitivity must be a number/],
    [
      'a smoothness out of range',
      ['analyze', speech44, '--smoothness', '1.5'],
      /--smoothness must be a number in \[0, 0.999\]/,
    ],
    [
      'a vocal tract out of range',
      ['analyze', speech44, '--vocal-tract', '3'],
      /--vocal-tract must be a number in \[0.5, 2\]/,
    ],
    [
      'an automatic vocal tract with a paper preset',
      ['analyze', speech44, '--preset', 'paper', '--vocal-tract', 'auto'],
      /--vocal-tract 'auto' needs the default model \(preset "paper" takes a number in \[0.5, 2\]\)/,
    ],
    [
      'a --vowels other than on or off',
      ['analyze', speech44, '--vowels', 'yes'],
      /--vowels must be one of on, off \(got "yes"\)/,
    ],
    ['an upper-case --vowels', ['analyze', speech44, '--vowels', 'ON'], /--vowels must be one of on, off \(got "ON"\)/],
    ['--vowels without its value', ['analyze', speech44, '--vowels'], /'--vowels <value>' argument missing/],
    ['jobs 0', ['analyze', speech44, '--jobs', '0'], /--jobs must be a whole number/],
    [
      'bad extended shapes',
      ['analyze', speech44, '--extended-shapes', 'GQ'],
      /--extended-shapes must be letters from GHX/,
    ],
    [
      '-o and --out-dir together',
      ['analyze', speech44, '-o', 'a', '--out-dir', 'b'],
      /either -o\/--output or --out-dir/,
    ],
    ['-o with two inputs', ['analyze', speech44, speech44, '-o', 'x.json'], /-o\/--output takes a single input/],
  ];
  for (const [name, args, message] of usage) {
    it(`exits 2 with one prefixed line for ${name}`, () => {
      const run = runCli(args);
      expect(run.status).toBe(2);
      expect(run.stdout).toBe('');
      expect(run.stderr.split('\n')[0]).toMatch(/^lipsync-live: /);
      expect(run.stderr).toMatch(message);
      noStackTrace(run.stderr);
    });
  }
});

describe('lipsync analyze: one input to stdout', () => {
  for (const [preset, rate] of [
    [DEFAULT_PRESET, PRESETS[DEFAULT_PRESET].frameRate],
    ['paper', PRESETS.paper.frameRate],
  ] as const) {
    it(`writes json whose frames are the library engine frames at equal rates (${preset} preset)`, () => {
      const run = runCli(['analyze', speech44, '--frame-rate', String(rate), '--preset', preset]);
      expect(run.status).toBe(0);
      expect(run.stderr).toBe('');
      const parsed = JSON.parse(run.stdout);
      const pcm = readWav(speech44);
      const frames = analyzeBuffer(pcm.samples, pcm.sampleRate, { preset });
      expect(parsed.metadata).toMatchObject({ source: 'speech-44100.wav', sampleRate: 44100, frameRate: rate, preset });
      expect(parsed.metadata.duration).toBeCloseTo(pcm.samples.length / pcm.sampleRate, 9);
      expect(parsed.frames).toHaveLength(Math.floor((pcm.samples.length / pcm.sampleRate) * rate) + 1);
      expect(parsed.frames[0]).toEqual([0, 0, 0, 0]);
      // A track stores its weights as float32 (the Python twin's bytes depend on it), so the 4 decimals written
      // are those of the float32 value: 0.74275001 is stored as 0.74274999 and written 0.7427.
      frames.forEach((frame, i) => {
        const row = parsed.frames[i + 1] as number[];
        expect(row[0]).toBeCloseTo((i + 1) / rate, 4);
        expect(row[1]).toBeCloseTo(Math.fround(frame.kiss), 4);
        expect(row[2]).toBeCloseTo(Math.fround(frame.lipsClosed), 4);
        expect(row[3]).toBeCloseTo(Math.fround(frame.mouthOpen), 4);
      });
    });
  }

  it('writes the offline bake by default and the live frames with --causal, and says which in the metadata', () => {
    const pcm = readWav(speech44);
    const rate = PRESETS[DEFAULT_PRESET].frameRate;
    for (const causal of [false, true]) {
      const run = runCli(['analyze', speech44, '--frame-rate', String(rate), ...(causal ? ['--causal'] : [])]);
      expect(run.status).toBe(0);
      const parsed = JSON.parse(run.stdout);
      const shift = causal ? 0 : new OfflineAnalysis(pcm.sampleRate).delaySeconds;
      expect(parsed.metadata).toMatchObject({ causal, shift });
      expect(Object.keys(parsed.metadata)).toEqual([
        'source',
        'duration',
        'sampleRate',
        'frameRate',
        'preset',
        'params',
        'causal',
        'shift',
        'generator',
        'rig',
      ]);
      const frames = analyzeBuffer(pcm.samples, pcm.sampleRate, { causal });
      expect(parsed.frames).toHaveLength(frames.length + 1);
      frames.forEach((frame, i) =>
        expect((parsed.frames[i + 1] as number[])[3]).toBeCloseTo(Math.fround(frame.mouthOpen), 4),
      );
    }
    expect(shiftOf(['--preset', 'paper'])).toBeCloseTo(512 / 44100 + 1.5 / 60, 6);
  });

  it(`uses the library's default preset (${DEFAULT_PRESET}) when none is named`, () => {
    expect(JSON.parse(runCli(['analyze', speech44]).stdout).metadata.preset).toBe(DEFAULT_PRESET);
  });

  it('writes every format; each parses as its format says', () => {
    for (const format of FORMAT_NAMES) {
      const run = runCli(['analyze', speech44, '--format', format, '--frame-rate', '30']);
      expect(run.status, format).toBe(0);
      if (format === 'csv') expect(run.stdout.split('\n')[0]).toBe('time,kiss,lipsClosed,mouthOpen');
      if (format === 'tsv') expect(run.stdout.split('\n')[1]).toMatch(/^0\.0000\t0\.0000\t0\.0000\t0\.0000$/);
      if (format === 'json') expect(JSON.parse(run.stdout).metadata.frameRate).toBe(30);
      if (format === 'rhubarb-json') expect(JSON.parse(run.stdout).mouthCues.length).toBeGreaterThan(5);
      if (format === 'rhubarb-tsv') expect(run.stdout.trim().split('\n').pop()).toMatch(/^4\.40\tX$/);
      if (format === 'three-clip') expect(THREE.AnimationClip.parse(JSON.parse(run.stdout)).tracks).toHaveLength(3);
      expect(run.stdout).not.toMatch(/NaN|Infinity/);
    }
  });

  it('uses only A–F with --extended-shapes "" and closes the TSV with A, as Rhubarb does', () => {
    const run = runCli(['analyze', speech44, '-f', 'rhubarb-tsv', '--extended-shapes', '']);
    expect(run.status).toBe(0);
    const shapes = run.stdout
      .trim()
      .split('\n')
      .map((line) => line.split('\t')[1]);
    expect(new Set(shapes).size).toBeGreaterThan(3);
    for (const shape of shapes) expect('ABCDEF').toContain(shape);
    expect(shapes[shapes.length - 1]).toBe('A');
  });

  it('names the channels of the chosen rig', () => {
    for (const rig of RIG_NAMES) {
      const run = runCli(['analyze', speech44, '--format', 'csv', '--rig', rig]);
      expect(run.stdout.split('\n')[0]).toBe(['time', ...Object.keys(RIGS[rig])].join(','));
    }
  });

  it('applies the analysis options and records them in the metadata', () => {
    const base = JSON.parse(runCli(['analyze', speech44]).stdout);
    expect(base.metadata.params.vocalTract).toBe('auto');
    // The default model's own window (16 ms at 44.1 kHz), not the paper's fftSize and band edges it does not use.
    expect(base.metadata.params.windowSamples).toBe(706);
    expect(base.metadata.params).not.toHaveProperty('fftSize');
    expect(base.metadata.params).not.toHaveProperty('bandEdges');
    const fixed = JSON.parse(runCli(['analyze', speech44, '--vocal-tract', '1.1']).stdout);
    expect(fixed.metadata.params.vocalTract).toBe(1.1);
    expect(JSON.stringify(fixed.frames)).not.toBe(JSON.stringify(base.frames));
    const tuned = JSON.parse(
      runCli([
        'analyze',
        speech44,
        '--preset',
        'paper-male',
        '--sensitivity',
        '1',
        '--smoothness',
        '0.3',
        '--vocal-tract',
        '0.9',
      ]).stdout,
    );
    expect(tuned.metadata.preset).toBe('paper-male');
    expect(tuned.metadata.params).toMatchObject({
      sensitivity: 1,
      smoothing: 0.3,
      vocalTract: 0.9,
      analysisFrameRate: 60,
    });
    expect(tuned.frames).toHaveLength(base.frames.length);
    expect(JSON.stringify(tuned.frames)).not.toBe(JSON.stringify(base.frames));
  });

  it('reads 8/24-bit, float and multichannel WAVs at unusual rates', () => {
    const speech = readWav(fixture('speech-22050.wav')).samples;
    const dir = scratchDir();
    const variants: [string, Buffer][] = [
      ['s24.wav', buildWav({ bits: 24, sampleRate: 22050, channels: [speech] })],
      [
        'f64-ext-6ch.wav',
        buildWav({ encoding: 'float', bits: 64, sampleRate: 22050, extensible: true, channels: Array(6).fill(speech) }),
      ],
      ['u8-stereo.wav', buildWav({ bits: 8, sampleRate: 22050, channels: [speech, speech] })],
    ];
    const [s24, f64, u8] = variants.map(([name, bytes]) => {
      writeFileSync(join(dir, name), bytes);
      const run = runCli(['analyze', join(dir, name), '-f', 'csv']);
      expect(run.status, name).toBe(0);
      return run.stdout
        .trim()
        .split('\n')
        .slice(1)
        .map((line) => Number(line.split(',')[3]));
    }) as [number[], number[], number[]];
    expect(f64).toHaveLength(s24.length);
    for (let i = 0; i < s24.length; i++) expect(Math.abs((f64[i] as number) - (s24[i] as number))).toBeLessThan(2e-3);
    // 8-bit PCM adds audible quantisation noise: the same speech, not the same numbers.
    expect(correlation(u8, s24)).toBeGreaterThan(0.9);
  });
});

describe('lipsync analyze: compressed inputs', () => {
  const reference = JSON.parse(runCli(['analyze', fixture('cli/speech.flac')]).stdout) as { frames: number[][] };
  const wavMouth = reference.frames.map((row) => row[3] as number);
  for (const [name, minCorrelation] of [
    ['speech.flac', 0.999],
    ['speech.ogg', 0.8],
    ['speech.mp3', 0.5],
    ['speech.opus', 0.5],
  ] as const) {
    it(`decodes ${name} offline and tracks the same speech`, () => {
      const run = runCli(['analyze', fixture(`cli/${name}`)]);
      expect(run.status).toBe(0);
      const parsed = JSON.parse(run.stdout);
      expect(parsed.metadata.duration).toBeGreaterThan(1.4);
      expect(parsed.metadata.duration).toBeLessThan(1.7);
      const mouth = (parsed.frames as number[][]).map((row) => row[3] as number);
      expect(correlation(mouth, wavMouth)).toBeGreaterThan(minCorrelation);
    });
  }
});

describe('lipsync analyze: batches', () => {
  function tree(): string {
    const dir = scratchDir();
    mkdirSync(join(dir, 'in', 'scene1', 'takes'), { recursive: true });
    copyFileSync(fixture('speech-22050.wav'), join(dir, 'in', 'scene1', 'a.wav'));
    copyFileSync(fixture('cli/speech.ogg'), join(dir, 'in', 'scene1', 'takes', 'b.ogg'));
    copyFileSync(fixture('cli/speech.flac'), join(dir, 'in', 'c.flac'));
    writeFileSync(join(dir, 'in', 'notes.txt'), 'not audio');
    return dir;
  }

  it('recurses folders, mirrors them under --out-dir, runs on worker threads, exit 0', () => {
    const dir = tree();
    const run = runCli(['analyze', join(dir, 'in'), '--out-dir', join(dir, 'out'), '--jobs', '2', '-f', 'csv']);
    expect(run.stderr).toBe('');
    expect(run.status).toBe(0);
    expect(run.stdout).toBe('');
    for (const out of ['scene1/a.csv', 'scene1/takes/b.csv', 'c.csv']) {
      expect(readFileSync(join(dir, 'out', out), 'utf8').split('\n')[0]).toBe('time,kiss,lipsClosed,mouthOpen');
    }
    expect(readdirSync(join(dir, 'out'), { recursive: true }).some((name) => String(name).endsWith('.tmp'))).toBe(
      false,
    );
  });

  it('gives the same bytes on one thread and on two', () => {
    const dir = tree();
    runCli(['analyze', join(dir, 'in'), '--out-dir', join(dir, 'one'), '--jobs', '1']);
    runCli(['analyze', join(dir, 'in'), '--out-dir', join(dir, 'two'), '--jobs', '2']);
    for (const out of ['scene1/a.json', 'scene1/takes/b.json', 'c.json']) {
      expect(readFileSync(join(dir, 'two', out), 'utf8')).toBe(readFileSync(join(dir, 'one', out), 'utf8'));
    }
  });

  it('writes beside each input when there are several and no --out-dir', () => {
    const dir = tree();
    const run = runCli(['analyze', join(dir, 'in', 'c.flac'), join(dir, 'in', 'scene1', 'a.wav'), '-f', 'rhubarb-tsv']);
    expect(run.status).toBe(0);
    expect(existsSync(join(dir, 'in', 'c.rhubarb.tsv'))).toBe(true);
    expect(existsSync(join(dir, 'in', 'scene1', 'a.rhubarb.tsv'))).toBe(true);
  });

  it('writes one file with -o', () => {
    const dir = scratchDir();
    const run = runCli(['analyze', speech44, '-o', join(dir, 'sub', 'track.tsv'), '-f', 'tsv']);
    expect(run.status).toBe(0);
    expect(run.stdout).toBe('');
    expect(readFileSync(join(dir, 'sub', 'track.tsv'), 'utf8')).toMatch(/^time\tkiss/);
  });

  it('reports JSON lines on stderr with --machine-readable', () => {
    const dir = tree();
    const run = runCli([
      'analyze',
      join(dir, 'in'),
      '--out-dir',
      join(dir, 'out'),
      '--machine-readable',
      '--jobs',
      '2',
    ]);
    expect(run.status).toBe(0);
    const events = run.stderr
      .trim()
      .split('\n')
      .map((line) => JSON.parse(line) as { type: string; [key: string]: unknown });
    expect(events[0]).toEqual({ type: 'start', files: 3, threads: 2 });
    expect(events.filter((event) => event.type === 'success')).toHaveLength(3);
    expect(events.some((event) => event.type === 'progress')).toBe(true);
    expect(events[events.length - 1]).toEqual({ type: 'done', succeeded: 3, failed: 0 });
  });

  it('prints nothing on a non-TTY stderr when all is well, and nothing with --quiet', () => {
    const dir = tree();
    expect(runCli(['analyze', join(dir, 'in'), '--out-dir', join(dir, 'a')]).stderr).toBe('');
    expect(runCli(['analyze', join(dir, 'in'), '--out-dir', join(dir, 'b'), '--quiet']).stderr).toBe('');
  });
});

describe('lipsync analyze: progress bar on a terminal', () => {
  const hasScript = spawnSync('script', ['--version']).status === 0;
  it.runIf(hasScript)(
    'draws a bar on a TTY stderr and ends with a summary line (util-linux script gives the pty)',
    () => {
      const dir = scratchDir();
      mkdirSync(join(dir, 'in'));
      copyFileSync(fixture('speech-22050.wav'), join(dir, 'in', 'a.wav'));
      copyFileSync(fixture('cli/speech.flac'), join(dir, 'in', 'b.flac'));
      const command = `${JSON.stringify(process.execPath)} ${JSON.stringify(CLI)} analyze ${JSON.stringify(join(dir, 'in'))} --out-dir ${JSON.stringify(join(dir, 'out'))}`;
      const run = spawnSync('script', ['-qec', command, '/dev/null'], { encoding: 'utf8', timeout: 60_000 });
      expect(run.status).toBe(0);
      expect(run.stdout).toContain('\r\u001b[2K');
      expect(run.stdout).toMatch(/\[#+-*\]\s+\d+%\s+\d\/2 files/);
      expect(run.stdout).toMatch(/lipsync-live: 2 done, 0 failed/);
    },
  );
});

describe('analyze --rig vrm (issue 14)', () => {
  it('writes time,aa,ih,ou,ee,oh from the vowel weights, as the library computes them', () => {
    const run = runCli(['analyze', speech44, '--rig', 'vrm', '-f', 'csv', '--frame-rate', '100']);
    expect(run.status).toBe(0);
    const lines = run.stdout.trim().split('\n');
    expect(lines[0]).toBe('time,aa,ih,ou,ee,oh');
    // The same audio through the library: the offline frames of the default preset, held at 100 frames/s.
    const { sampleRate, samples } = readWav(speech44);
    const frames = analyzeBuffer(samples, sampleRate, { preset: DEFAULT_PRESET });
    const builder = new TrackBuilder(100, 0.5 / sampleRate);
    for (const frame of frames) builder.add(frame);
    const track = builder.finish({
      source: 'speech-44100.wav',
      duration: samples.length / sampleRate,
      sampleRate,
      frameRate: 100,
      preset: DEFAULT_PRESET,
      params: {},
      generator: 'test',
    });
    const expected = [...EXPORTERS.csv.export(track, { rigName: 'vrm', rig: RIGS.vrm })].join('').trim().split('\n');
    expect(lines).toEqual(expected);
    // Each expression is the matching vowel weight: aa is a, ee is e, and so on.
    const rows = lines.slice(1).map((line) => line.split(',').map(Number));
    rows.forEach((row, k) => {
      const v = track.vowels as NonNullable<typeof track.vowels>;
      expect(row.slice(1)).toEqual(['a', 'i', 'u', 'e', 'o'].map((n) => Number((v[n as 'a'][k] as number).toFixed(4))));
    });
    // "Bob bought a blue balloon…": rounded vowels lead, and more than one expression leads somewhere.
    const leaders = new Set(
      rows.filter((r) => Math.max(...r.slice(1)) > 0.3).map((r) => r.slice(1).indexOf(Math.max(...r.slice(1)))),
    );
    expect(leaders.size).toBeGreaterThanOrEqual(3);
  });
});

/** The csv the library gives for the fixture: the offline frames of `options`, held at `frameRate`, through `rig`. */
function libraryCsv(options: LipSyncOptions, rig: RigName, frameRate: number): string {
  const { sampleRate, samples } = readWav(speech44);
  const builder = new TrackBuilder(frameRate, 0.5 / sampleRate);
  for (const frame of analyzeBuffer(samples, sampleRate, options)) builder.add(frame);
  const track = builder.finish({
    source: 'speech-44100.wav',
    duration: samples.length / sampleRate,
    sampleRate,
    frameRate,
    preset: options.preset as string,
    params: {},
    generator: 'test',
  });
  return [...EXPORTERS.csv.export(track, { rigName: rig, rig: RIGS[rig] })].join('');
}

function csvRows(text: string): number[][] {
  return text
    .trim()
    .split('\n')
    .slice(1)
    .map((line) => line.split(',').map(Number));
}

describe('analyze --vowels on|off (issue 14)', () => {
  const csv = (args: string[]): string => {
    const run = runCli(['analyze', speech44, '-f', 'csv', ...args]);
    expect(run.status, run.stderr).toBe(0);
    expect(run.stderr).toBe('');
    return run.stdout;
  };

  it('--vowels on drives the vrm expressions from the vowel weights under the paper preset', () => {
    const on = csv(['--preset', 'paper', '--rig', 'vrm', '--vowels', 'on']);
    expect(on.split('\n')[0]).toBe('time,aa,ih,ou,ee,oh');
    expect(on).toBe(libraryCsv({ preset: 'paper', vowels: true }, 'vrm', 60));
    const rows = csvRows(on);
    // Every expression moves; "Bob bought a blue balloon…" has few /i/, so ih stays small but not 0.
    for (let c = 1; c <= 5; c++) expect(Math.max(...rows.map((row) => row[c] as number))).toBeGreaterThan(0);
    const leading = [1, 2, 3, 4, 5].filter((c) => Math.max(...rows.map((row) => row[c] as number)) > 0.3);
    expect(leading.length).toBeGreaterThanOrEqual(3);
    // Without the flag the paper preset writes the linear-mix fallback, which is what --vowels off writes too.
    const fallback = csv(['--preset', 'paper', '--rig', 'vrm']);
    expect(csv(['--preset', 'paper', '--rig', 'vrm', '--vowels', 'off'])).toBe(fallback);
    expect(fallback).toBe(libraryCsv({ preset: 'paper' }, 'vrm', 60));
    const differing = rows.filter((row, k) => row.join() !== (csvRows(fallback)[k] as number[]).join()).length;
    expect(differing).toBeGreaterThan(rows.length / 2);
  });

  it("leaves the three weights as they are: the paper rig's columns are the same with --vowels on or off", () => {
    for (const preset of ['paper', 'paper-male', DEFAULT_PRESET]) {
      const json = (extra: string[]): string => {
        const run = runCli(['analyze', speech44, '--preset', preset, '--frame-rate', '100', ...extra]);
        expect(run.status, run.stderr).toBe(0);
        return run.stdout;
      };
      const plain = json([]);
      expect(json(['--vowels', 'on']), preset).toBe(plain);
      expect(json(['--vowels', 'off']), preset).toBe(plain);
    }
  });

  it('--vowels off under the default preset writes the rig fallback: withoutVowels of the three weights', () => {
    const three = csvRows(csv(['--frame-rate', '100']));
    for (const rig of ['vrm', 'oculus', 'arkit'] as const) {
      const off = csv(['--rig', rig, '--frame-rate', '100', '--vowels', 'off']);
      expect(off).not.toBe(csv(['--rig', rig, '--frame-rate', '100']));
      expect(off).toBe(libraryCsv({ preset: DEFAULT_PRESET, vowels: false }, rig, 100));
      // Each channel is its withoutVowels mapping (or the mapping with the vowels at 0) of the paper rig's columns,
      // within the 4-decimal rounding of both files.
      const channels = Object.keys(RIGS[rig]);
      const rows = csvRows(off);
      expect(rows).toHaveLength(three.length);
      rows.forEach((row, k) => {
        const [, kiss, lipsClosed, mouthOpen] = three[k] as number[];
        channels.forEach((channel, c) => {
          const mapping = (RIGS[rig] as Record<string, Parameters<typeof evaluateChannel>[0]>)[channel]!;
          const expected = evaluateChannel(mapping, { kiss: kiss!, lipsClosed: lipsClosed!, mouthOpen: mouthOpen! });
          expect(Math.abs((row[c + 1] as number) - expected)).toBeLessThanOrEqual(4e-4);
        });
      });
    }
  });

  it('carries the flag to worker threads: a two-thread batch writes what one input to stdout does', () => {
    const dir = scratchDir();
    mkdirSync(join(dir, 'in'));
    copyFileSync(speech44, join(dir, 'in', 'a.wav'));
    copyFileSync(speech44, join(dir, 'in', 'b.wav'));
    for (const args of [
      ['--preset', 'paper', '--rig', 'oculus', '--vowels', 'on'],
      ['--rig', 'arkit', '--vowels', 'off'],
    ]) {
      const out = join(dir, args.join('_'));
      const run = runCli(['analyze', join(dir, 'in'), '--out-dir', out, '-f', 'csv', '-j', '2', '-q', ...args]);
      expect(run.status, run.stderr).toBe(0);
      const single = csv(args);
      for (const name of ['a.csv', 'b.csv']) expect(readFileSync(join(out, name), 'utf8')).toBe(single);
    }
  });
});
