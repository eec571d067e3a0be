// Benchmark of the `lipsync` command (run with `npm run bench:cli`, which builds first):
// - throughput as × real time (audio seconds / wall seconds, and / CPU seconds of all threads), WAV → JSON,
//   on a 10-minute generated speech file: one thread with the default and the paper preset, and a
//   batch of four such files on --jobs 1 vs --jobs 2;
// - peak memory (max RSS) for a 60-minute WAV vs a 1-minute one, and the same for FLAC;
// - where the time goes, in this process: reading and parsing, analysis, JSON text;
// - the WAV parser fuzz at 10^5 mutated files.
// Every figure is measured in this run; the machine is shared, so read ratios, not absolutes.
import { execFileSync, spawnSync } from 'node:child_process';
import { closeSync, copyFileSync, mkdirSync, openSync, readFileSync, rmSync, writeSync } from 'node:fs';
import { availableParallelism, loadavg } from 'node:os';
import { join } from 'node:path';
import { Buffer } from 'node:buffer';
import { fileURLToPath } from 'node:url';
import { WavFormatError, WavParser } from '../dist/cli/wav-parser.js';
import { decodeFile } from '../dist/cli/decode.js';
import { analyzeFile } from '../dist/cli/analyze.js';
import { EXPORTERS } from '../dist/core/formats/index.js';
import { RIGS } from '../dist/core/rigs.js';
import { fuzzWavParser } from './wav-fuzz.mjs';

const root = fileURLToPath(new URL('..', import.meta.url));
const cli = join(root, 'dist/cli/main.js');
const work = join(root, '.tmp/bench-cli');
rmSync(work, { recursive: true, force: true });
mkdirSync(work, { recursive: true });

const SAMPLE_RATE = 22050;
const TEXT =
  'The quick brown fox jumps over the lazy dog. Peter Piper picked a peck of pickled peppers. ' +
  'She sells sea shells by the sea shore, and the shells she sells are surely seashells. ' +
  'How much wood would a woodchuck chuck if a woodchuck could chuck wood? ' +
  'Unique New York, red lorry, yellow lorry, a proper copper coffee pot. ' +
  'We will meet at the station at half past nine, and then walk over the old bridge to the market.';

/** Speech from espeak-ng, 16-bit mono at 22050 Hz: the PCM bytes of its data chunk. */
function speechPcm() {
  const wav = join(work, 'phrase.wav');
  execFileSync('espeak-ng', ['-s', '160', '-w', wav, TEXT]);
  execFileSync('sox', [wav, '-r', String(SAMPLE_RATE), '-c', '1', '-b', '16', join(work, 'phrase-22k.wav')]);
  const bytes = readFileSync(join(work, 'phrase-22k.wav'));
  let at = 12;
  while (at + 8 <= bytes.length) {
    const id = bytes.toString('ascii', at, at + 4);
    const size = bytes.readUInt32LE(at + 4);
    if (id === 'data') return bytes.subarray(at + 8, at + 8 + size);
    at += 8 + size + (size & 1);
  }
  throw new Error('no data chunk in the espeak-ng output');
}

/** Writes a WAV of `seconds` by looping the phrase, streaming to disk (no whole-file buffer). */
function loopedWav(path, pcm, seconds) {
  const total = seconds * SAMPLE_RATE * 2;
  const header = Buffer.alloc(44);
  header.write('RIFF', 0, 'ascii');
  header.writeUInt32LE(36 + total, 4);
  header.write('WAVEfmt ', 8, 'ascii');
  header.writeUInt32LE(16, 16);
  header.writeUInt16LE(1, 20);
  header.writeUInt16LE(1, 22);
  header.writeUInt32LE(SAMPLE_RATE, 24);
  header.writeUInt32LE(SAMPLE_RATE * 2, 28);
  header.writeUInt16LE(2, 32);
  header.writeUInt16LE(16, 34);
  header.write('data', 36, 'ascii');
  header.writeUInt32LE(total, 40);
  const fd = openSync(path, 'w');
  writeSync(fd, header);
  let written = 0;
  while (written < total) {
    const part = pcm.subarray(0, Math.min(pcm.length, total - written));
    writeSync(fd, part);
    written += part.length;
  }
  closeSync(fd);
}

/** Runs the command once; returns wall seconds, CPU seconds (all threads) and the child's peak RSS in MB. */
function run(args) {
  const started = process.hrtime.bigint();
  const result = spawnSync(process.execPath, [join(root, 'bench/max-rss.mjs'), cli, ...args, '--quiet'], {
    encoding: 'utf8',
    maxBuffer: 64 * 1024 * 1024,
  });
  const seconds = Number(process.hrtime.bigint() - started) / 1e9;
  if (result.status !== 0) throw new Error(`lipsync ${args.join(' ')} failed: ${result.stderr}`);
  const usage = /max-rss-kb (\d+) cpu-us (\d+)/.exec(result.stderr);
  if (!usage) throw new Error(`no usage report from lipsync ${args.join(' ')}`);
  return { seconds, cpuSeconds: Number(usage[2]) / 1e6, rssMb: Number(usage[1]) / 1024 };
}

/** The fastest of `times` runs by wall time; `leastCpuSeconds` is the lowest CPU time among them (CPU time is noisy too). */
function best(times, fn) {
  let fastest = null;
  let leastCpuSeconds = Infinity;
  for (let i = 0; i < times; i++) {
    const result = fn();
    leastCpuSeconds = Math.min(leastCpuSeconds, result.cpuSeconds);
    if (fastest === null || result.seconds < fastest.seconds) fastest = result;
  }
  return { ...fastest, leastCpuSeconds };
}

const pcm = speechPcm();
const tenMinutes = join(work, 'speech-10min.wav');
loopedWav(tenMinutes, pcm, 600);
const oneMinute = join(work, 'speech-1min.wav');
loopedWav(oneMinute, pcm, 60);
const sixtyMinutes = join(work, 'speech-60min.wav');
loopedWav(sixtyMinutes, pcm, 3600);
const batch = join(work, 'batch');
mkdirSync(batch);
for (let i = 0; i < 4; i++) copyFileSync(tenMinutes, join(batch, `take-${i}.wav`));

console.log(
  `lipsync CLI bench (node ${process.version}, ${availableParallelism()} cores, load average ${loadavg()
    .map((value) => value.toFixed(1))
    .join(' ')}; best of 3 runs, wall and CPU time each)`,
);
const startup = best(3, () => run(['--version']));
console.log(`  process start-up (--version):               ${startup.seconds.toFixed(3)} s`);
for (const preset of ['default', 'paper']) {
  const single = best(3, () =>
    run(['analyze', tenMinutes, '-o', join(work, 'out.json'), '--jobs', '1', '--preset', preset]),
  );
  console.log(
    `  10-min WAV -> JSON, 1 thread, ${preset.padEnd(8)}     ${single.seconds.toFixed(3)} s  = ${(600 / single.seconds).toFixed(0)}x real time` +
      ` (${(600 / Math.max(1e-3, single.seconds - startup.seconds)).toFixed(0)}x without start-up;` +
      ` ${(600 / single.leastCpuSeconds).toFixed(0)}x per CPU second)${preset === 'default' ? '  (goal >= 1000x)' : ''}`,
  );
}
const batch1 = best(3, () => run(['analyze', batch, '--out-dir', join(work, 'out1'), '--jobs', '1']));
const batch2 = best(3, () => run(['analyze', batch, '--out-dir', join(work, 'out2'), '--jobs', '2']));
console.log(
  `  4 x 10-min WAV -> JSON, --jobs 1:            ${batch1.seconds.toFixed(3)} s  = ${(2400 / batch1.seconds).toFixed(0)}x real time`,
);
console.log(
  `  4 x 10-min WAV -> JSON, --jobs 2:            ${batch2.seconds.toFixed(3)} s  = ${(2400 / batch2.seconds).toFixed(0)}x real time`,
);
console.log(
  `  CPU seconds, --jobs 1 vs --jobs 2:           ${batch1.cpuSeconds.toFixed(2)} s vs ${batch2.cpuSeconds.toFixed(2)} s`,
);
console.log(`  --jobs 2 speed-up over --jobs 1:             ${(batch1.seconds / batch2.seconds).toFixed(2)}x`);

const rss1 = best(1, () => run(['analyze', oneMinute, '-o', join(work, 'one.json'), '--jobs', '1']));
const rss60 = best(1, () => run(['analyze', sixtyMinutes, '-o', join(work, 'sixty.json'), '--jobs', '1']));
console.log(`  peak RSS, 1-min WAV:                         ${rss1.rssMb.toFixed(1)} MB`);
console.log(
  `  peak RSS, 60-min WAV (${((3600 * SAMPLE_RATE * 2) / 1e6).toFixed(0)} MB file):           ${rss60.rssMb.toFixed(1)} MB`,
);
console.log(`  peak RSS ratio 60-min / 1-min:               ${(rss60.rssMb / rss1.rssMb).toFixed(2)}x (file is 60x)`);

// Compressed input streams through the WebAssembly decoders with the same fixed read buffer.
const oneMinuteFlac = join(work, 'speech-1min.flac');
const sixtyMinutesFlac = join(work, 'speech-60min.flac');
execFileSync('sox', [oneMinute, oneMinuteFlac]);
execFileSync('sox', [sixtyMinutes, sixtyMinutesFlac]);
const flac1 = best(1, () => run(['analyze', oneMinuteFlac, '-o', join(work, 'one-flac.json'), '--jobs', '1']));
const flac60 = best(1, () => run(['analyze', sixtyMinutesFlac, '-o', join(work, 'sixty-flac.json'), '--jobs', '1']));
console.log(`  peak RSS, 1-min FLAC:                        ${flac1.rssMb.toFixed(1)} MB`);
console.log(`  peak RSS, 60-min FLAC:                       ${flac60.rssMb.toFixed(1)} MB`);
console.log(`  peak RSS ratio 60-min / 1-min FLAC:          ${(flac60.rssMb / flac1.rssMb).toFixed(2)}x`);
console.log(
  `  60-min FLAC -> JSON, 1 thread:               ${flac60.seconds.toFixed(1)} s = ${(3600 / flac60.seconds).toFixed(0)}x real time` +
    ` (${(3600 / flac60.cpuSeconds).toFixed(0)}x per CPU second)`,
);

// Where the time of one run goes, in this process (no start-up), best of 3 after a warm-up run.
async function fastest(times, fn) {
  let best = Infinity;
  await fn();
  for (let i = 0; i < times; i++) {
    const started = process.hrtime.bigint();
    await fn();
    best = Math.min(best, Number(process.hrtime.bigint() - started) / 1e9);
  }
  return best;
}
const settings = (preset) => ({ engine: { preset }, frameRate: 60, generator: 'bench' });
const decodeOnly = await fastest(3, () => decodeFile(tenMinutes, () => undefined));
const analyseDefault = await fastest(3, () => analyzeFile(tenMinutes, settings('default')));
const analysePaper = await fastest(3, () => analyzeFile(tenMinutes, settings('paper')));
const { track } = await analyzeFile(tenMinutes, settings('default'));
const exportJson = await fastest(3, () => {
  let characters = 0;
  for (const chunk of EXPORTERS.json.export(track, { rigName: 'paper', rig: RIGS.paper })) characters += chunk.length;
  return characters;
});
const split = (label, seconds) =>
  console.log(
    `  in process, 10-min WAV: ${label.padEnd(22)} ${(seconds * 1000).toFixed(0).padStart(4)} ms = ${(600 / seconds).toFixed(0)}x real time`,
  );
split('read + parse only', decodeOnly);
split('+ analysis, default', analyseDefault);
split('+ analysis, paper', analysePaper);
split('JSON text (36000 frames)', exportJson);

const fuzzStart = process.hrtime.bigint();
const fuzz = fuzzWavParser(WavParser, WavFormatError, 100_000, 42);
const fuzzSeconds = Number(process.hrtime.bigint() - fuzzStart) / 1e9;
console.log(
  `  WAV parser fuzz: 100000 mutated files in ${fuzzSeconds.toFixed(2)} s, ${fuzz.accepted} decoded, ${fuzz.rejected} rejected, 0 unexpected exceptions`,
);
console.log(
  `  load average at the end:                     ${loadavg()
    .map((value) => value.toFixed(1))
    .join(' ')}`,
);
rmSync(work, { recursive: true, force: true });
