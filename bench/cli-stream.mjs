// Benchmark of `lipsync analyze -` streaming (run with `npm run build && node bench/cli-stream.mjs`): the speech
// fixture twice over (8.8 s, 22050 Hz s16le) is written to the command's stdin in 100 ms pieces, paced at real time
// and at twice real time, and in 20 ms pieces at real time, with `-f jsonl`, aligned (default) and `--causal`. For each run it prints:
// - time to the first line, in wall ms from the first byte written and in pieces written by then;
// - per line with time t: the audio already sent beyond t when the line arrived (ms of audio), and the wall time
//   from the moment the piece holding the audio at t was written to the line's arrival (ms): median, p95, max;
// - the largest deviation of any value from the same audio analysed as a WAV file with the same flags.
// Every figure is measured in this run; the machine is shared, so the wall figures vary from run to run.
import { Buffer } from 'node:buffer';
import { execFileSync, spawn } from 'node:child_process';
import { mkdtempSync, readFileSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { performance } from 'node:perf_hooks';
import { setTimeout } from 'node:timers';
import { fileURLToPath } from 'node:url';
import { decodeWavBuffer } from '../dist/cli/wav-parser.js';

const root = fileURLToPath(new URL('..', import.meta.url));
const cli = join(root, 'dist/cli/main.js');
const fixture = readFileSync(join(root, 'test/fixtures/speech-22050.wav'));
const { format, samples } = decodeWavBuffer(fixture);
const rate = format.sampleRate;
const pcm = Buffer.alloc(samples.length * 4);
for (let pass = 0; pass < 2; pass++) {
  for (let i = 0; i < samples.length; i++) {
    pcm.writeInt16LE(
      Math.max(-32768, Math.min(32767, Math.round(samples[i] * 32768))),
      (pass * samples.length + i) * 2,
    );
  }
}
const durationS = pcm.length / 2 / rate;

// The same audio as a WAV file, for the reference analysis.
const work = mkdtempSync(join(tmpdir(), 'bench-cli-stream-'));
const header = Buffer.alloc(44);
header.write('RIFF', 0);
header.writeUInt32LE(36 + pcm.length, 4);
header.write('WAVEfmt ', 8);
header.writeUInt32LE(16, 16);
header.writeUInt16LE(1, 20);
header.writeUInt16LE(1, 22);
header.writeUInt32LE(rate, 24);
header.writeUInt32LE(rate * 2, 28);
header.writeUInt16LE(2, 32);
header.writeUInt16LE(16, 34);
header.write('data', 36);
header.writeUInt32LE(pcm.length, 40);
const wavPath = join(work, 'speech-twice.wav');
writeFileSync(wavPath, Buffer.concat([header, pcm]));

function quantile(values, q) {
  const sorted = [...values].sort((a, b) => a - b);
  return sorted[Math.min(sorted.length - 1, Math.floor(q * sorted.length))];
}

function run(extra, speed, pieceMs) {
  const pieceSamples = Math.round((rate * pieceMs) / 1000);
  const pieceBytes = pieceSamples * 2;
  return new Promise((resolve, reject) => {
    const child = spawn(process.execPath, [
      cli,
      'analyze',
      '-',
      '--raw',
      's16le',
      '--sample-rate',
      String(rate),
      '-f',
      'jsonl',
      ...extra,
    ]);
    const sentAt = [];
    let start = 0;
    let pending = '';
    const lines = [];
    child.stdout.setEncoding('utf8').on('data', (chunk) => {
      const now = performance.now();
      pending += chunk;
      let newline;
      while ((newline = pending.indexOf('\n')) >= 0) {
        lines.push({ at: now, piecesSent: sentAt.length, value: JSON.parse(pending.slice(0, newline)) });
        pending = pending.slice(newline + 1);
      }
    });
    let stderr = '';
    child.stderr.setEncoding('utf8').on('data', (chunk) => (stderr += chunk));
    const pieces = Math.ceil(pcm.length / pieceBytes);
    const interval = pieceMs / speed;
    const send = () => {
      const index = sentAt.length;
      if (index === pieces) return void child.stdin.end();
      // Paced against the clock from the first piece, so that slow timers do not stretch the stream.
      if (index === 0) start = performance.now();
      child.stdin.write(pcm.subarray(index * pieceBytes, (index + 1) * pieceBytes));
      sentAt.push(performance.now());
      setTimeout(send, Math.max(0, start + (index + 1) * interval - performance.now()));
    };
    child.on('error', reject);
    child.on('close', (status) =>
      status === 0 ? resolve({ lines, sentAt, start, pieces, pieceSamples }) : reject(new Error(stderr)),
    );
    send();
  });
}

const file = (extra) =>
  execFileSync(process.execPath, [cli, 'analyze', wavPath, '-f', 'jsonl', ...extra], {
    encoding: 'utf8',
    maxBuffer: 1 << 28,
  })
    .trim()
    .split('\n')
    .map((line) => JSON.parse(line));

console.log(`stream: ${durationS.toFixed(2)} s of speech at ${rate} Hz s16le, -f jsonl`);
for (const [label, extra] of [
  ['aligned (default)', []],
  ['--causal', ['--causal']],
]) {
  const reference = file(extra);
  for (const [pieceMs, speed] of [
    [100, 2],
    [100, 1],
    [20, 1],
  ]) {
    const { lines, sentAt, start, pieces, pieceSamples } = await run(extra, speed, pieceMs);
    let deviation = 0;
    if (lines.length !== reference.length) throw new Error(`${lines.length} lines, the file gives ${reference.length}`);
    lines.forEach((line, k) => {
      for (const key of Object.keys(reference[k]))
        deviation = Math.max(deviation, Math.abs(line.value[key] - reference[k][key]));
    });
    const first = lines[0];
    // Lines whose audio had arrived before the end of the stream (the last ones wait for the end by design).
    const inStream = lines.filter((line) => line.piecesSent < pieces);
    const lead = inStream.map(
      (line) => (Math.min(line.piecesSent * pieceSamples, pcm.length / 2) / rate - line.value.time) * 1000,
    );
    const wall = inStream.map(
      (line) => line.at - sentAt[Math.min(sentAt.length - 1, Math.floor((line.value.time * rate) / pieceSamples))],
    );
    const f = (v) => v.toFixed(1);
    console.log(
      `${label}, ${pieceMs} ms pieces at ${speed}× real time: first line after ${f(first.at - start)} ms (${first.piecesSent} of ${pieces} pieces sent, stream lasts ${f((durationS * 1000) / speed)} ms); ` +
        `audio sent beyond a line's time at its arrival: median ${f(quantile(lead, 0.5))}, p95 ${f(quantile(lead, 0.95))}, max ${f(Math.max(...lead))} ms; ` +
        `wall from its audio's piece to the line: median ${f(quantile(wall, 0.5))}, p95 ${f(quantile(wall, 0.95))}, max ${f(Math.max(...wall))} ms; ` +
        `${lines.length} lines, max deviation from the file ${deviation.toExponential(1)}`,
    );
  }
}
