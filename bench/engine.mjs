// Engine benchmark: cost per analysis frame relative to one bare 1024-point real FFT (fft.js), offline throughput
// (one cold pass each, and the default model warmed up at 44.1 and 22.05 kHz), and heap growth over 10⁵ frames.
// Run with `npm run bench` (node --expose-gc).
import FFT from 'fft.js';
import { readFileSync } from 'node:fs';
import { LipSyncEngine } from '../dist/core/index.js';

const now = () => process.hrtime.bigint();
const ms = (a, b) => Number(b - a) / 1e6;

function speech(seconds, sampleRate = 44100) {
  const bytes = readFileSync(new URL(`../test/fixtures/speech-${sampleRate}.wav`, import.meta.url));
  const dataAt = bytes.indexOf('data') + 8;
  const clip = new Float32Array((bytes.length - dataAt) >> 1);
  for (let i = 0; i < clip.length; i++) clip[i] = bytes.readInt16LE(dataAt + 2 * i) / 32768;
  const out = new Float32Array(Math.round(sampleRate * seconds));
  for (let i = 0; i < out.length; i++) out[i] = clip[i % clip.length];
  return out;
}

function median(values) {
  const sorted = [...values].sort((a, b) => a - b);
  return sorted[sorted.length >> 1];
}

function fftCost(rounds, perRound) {
  const fft = new FFT(1024);
  const input = new Float64Array(1024).map((_, i) => Math.sin(i * 0.1) + Math.cos(i * 0.37));
  const out = new Float64Array(2048);
  const results = [];
  for (let r = 0; r < rounds; r++) {
    const t0 = now();
    for (let i = 0; i < perRound; i++) fft.realTransform(out, input);
    results.push(ms(t0, now()) / perRound);
  }
  return median(results);
}

function engineCost(samples, rounds, options) {
  const results = [];
  for (let r = 0; r < rounds; r++) {
    const engine = new LipSyncEngine(44100, options);
    let frames = 0;
    const t0 = now();
    for (let offset = 0; offset < samples.length; offset += 128)
      engine.push(samples.subarray(offset, offset + 128), () => frames++);
    results.push(ms(t0, now()) / frames);
  }
  return median(results);
}

const audio = speech(60);
const hopOptions = { preset: 'paper', hopSize: 441 };
// Warm up the JIT on both sides before measuring.
fftCost(3, 2000);
engineCost(audio.subarray(0, 441000), 2, hopOptions);

// Interleave the two measurements so that machine noise hits both alike.
const ratios = [];
let fftMs = 0;
let frameMs = 0;
for (let round = 0; round < 5; round++) {
  const f = fftCost(3, 3000);
  const e = engineCost(audio.subarray(0, 44100 * 20), 1, hopOptions);
  ratios.push(e / f);
  fftMs += f / 5;
  frameMs += e / 5;
}

const t0 = now();
const engine = new LipSyncEngine(44100, { preset: 'paper' });
let frames = 0;
for (let offset = 0; offset < audio.length; offset += 4096)
  engine.push(audio.subarray(offset, offset + 4096), () => frames++);
const offlineMs = ms(t0, now());
const realTime = audio.length / 44100 / (offlineMs / 1000);

const t1 = now();
const defaultEngine = new LipSyncEngine(44100, { preset: 'default' });
let defaultFrames = 0;
for (let offset = 0; offset < audio.length; offset += 4096)
  defaultEngine.push(audio.subarray(offset, offset + 4096), () => defaultFrames++);
const defaultMs = ms(t1, now());
const defaultRealTime = audio.length / 44100 / (defaultMs / 1000);

// The default model warmed up: the cold pass above includes V8's optimisation of the hot functions, which moves
// with the machine's load; here the best of five passes after one more, at 44.1 and 22.05 kHz (the CLI bench's rate).
function warmDefault(sampleRate) {
  const samples = speech(60, sampleRate);
  let best = Infinity;
  let count = 0;
  for (let pass = 0; pass < 6; pass++) {
    const warm = new LipSyncEngine(sampleRate, { preset: 'default' });
    count = 0;
    const started = now();
    for (let offset = 0; offset < samples.length; offset += 4096)
      warm.push(samples.subarray(offset, offset + 4096), () => count++);
    if (pass > 0) best = Math.min(best, ms(started, now()));
  }
  return { microseconds: (best * 1000) / count, timesRealTime: 60 / (best / 1000) };
}
const warm44 = warmDefault(44100);
const warm22 = warmDefault(22050);

const gc = globalThis.gc;
const heapEngine = new LipSyncEngine(44100, {
  preset: 'paper',
  hopSize: 128,
  includeEnergies: true,
  includeSpectrum: true,
});
const block = audio.subarray(0, 128);
let heapFrames = 0;
const sink = (frame) => {
  heapFrames++;
  if (frame.mouthOpen > 2) throw new Error('unreachable');
};
for (let i = 0; i < 2000; i++) heapEngine.push(audio.subarray((i * 128) % 400000, ((i * 128) % 400000) + 128), sink);
gc?.();
const before = process.memoryUsage().heapUsed;
for (let i = 0; heapFrames < 102000; i++) heapEngine.push(block, sink);
gc?.();
const after = process.memoryUsage().heapUsed;

const result = {
  fftMicroseconds: fftMs * 1000,
  frameMicroseconds: frameMs * 1000,
  frameOverFft: median(ratios),
  frameOverFftGoal: 1.5,
  offlineTimesRealTime: realTime,
  defaultOfflineTimesRealTime: defaultRealTime,
  defaultFrameMicroseconds: (defaultMs * 1000) / defaultFrames,
  defaultWarmFrameMicroseconds44100: warm44.microseconds,
  defaultWarmFrameMicroseconds22050: warm22.microseconds,
  heapGrowthBytesOver1e5Frames: gc ? after - before : null,
  heapGrowthGoal: 0,
};
console.log(`engine: one analysis frame (paper, fftSize 1024)  ${result.frameMicroseconds.toFixed(2)} µs`);
console.log(`engine: one bare fft.js 1024-point realTransform   ${result.fftMicroseconds.toFixed(2)} µs`);
console.log(`engine: frame / FFT                                 ${result.frameOverFft.toFixed(2)}  (goal ≤ 1.5)`);
console.log(`engine: offline throughput (paper, 60 fps, 60 s)    ${result.offlineTimesRealTime.toFixed(0)}× real time`);
console.log(
  `engine: offline throughput (default, 100 fps, 60 s)  ${result.defaultOfflineTimesRealTime.toFixed(0)}× real time (${result.defaultFrameMicroseconds.toFixed(2)} µs per frame)`,
);
for (const [rate, warm] of [
  [44.1, warm44],
  [22.05, warm22],
]) {
  console.log(
    `engine: default, ${rate} kHz, warm (best of 5 passes) ${warm.timesRealTime.toFixed(0)}× real time (${warm.microseconds.toFixed(2)} µs per frame)`,
  );
}
console.log(
  `engine: heap growth over 1e5 frames                 ${gc ? `${result.heapGrowthBytesOver1e5Frames} bytes` : 'n/a (run node with --expose-gc)'}  (goal 0)`,
);
if (process.env.BENCH_JSON) console.log(JSON.stringify(result));
