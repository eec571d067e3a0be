/**
 * Browser side of the streaming bench (bench/stream.mjs): a realtime context, the default node and a PCM stream fed
 * by the bench's WebSocket (24 kHz PCM16, base64 in JSON, 20–200 ms arrival jitter). Keeps no per-frame data, so
 * that what the page holds does not grow with the run; the latencies go into arrays allocated at the start.
 */
import { createLipSync, createPcmStream } from '../src/web/index.js';

const WORKLET_URL = '/dist/web/lipsync.worklet.js';
const sleep = (ms: number) => new Promise<void>((resolve) => setTimeout(resolve, ms));

/** Percentiles of the first `count` values of `values`. */
function percentiles(values: Float64Array, count: number) {
  const sorted = Array.from(values.subarray(0, count)).sort((a, b) => a - b);
  const at = (p: number) => sorted[Math.min(sorted.length - 1, Math.floor(p * sorted.length))] ?? NaN;
  return { p50: at(0.5), p95: at(0.95), max: sorted[sorted.length - 1] ?? NaN, count };
}

/**
 * Streams from `socketUrl` until it says `done`, with the given start threshold.
 *
 * @returns Chunk latencies (arrival → first frame that analysed the chunk's first sample, audio and wall time),
 *   underruns and the time spent starved, frames and the stream's final state.
 */
async function streamRun(socketUrl: string, startThresholdMs: number, maxChunks: number) {
  const context = new AudioContext({ sampleRate: 48000, latencyHint: 'interactive' });
  await context.resume();
  const node = await createLipSync(context, { workletUrl: WORKLET_URL, fallback: false });
  const stream = await createPcmStream(node, { sampleRate: 24000, startThresholdMs });
  const rate = context.sampleRate;
  // Chunks waiting for their first frame: input index of the first sample, arrival wall and context time.
  const pendingIndex = new Float64Array(maxChunks);
  const pendingWall = new Float64Array(maxChunks);
  const pendingContext = new Float64Array(maxChunks);
  let head = 0;
  let tail = 0;
  const audioLatency = new Float64Array(maxChunks);
  const wallLatency = new Float64Array(maxChunks);
  let measured = 0;
  let pushed = 0;
  let frames = 0;
  let segment: { frame: number; played: number } | null = null;
  let underruns = 0;
  let starvedSeconds = 0;
  let starvedSince = 0;
  let maxBuffered = 0;
  stream.on('playing', ({ contextTime, playedSeconds }) => {
    if (segment === null && underruns > 0) starvedSeconds += contextTime - starvedSince;
    segment = { frame: Math.round(contextTime * rate), played: Math.round(playedSeconds * 24000) };
  });
  stream.on('underrun', ({ contextTime }) => {
    underruns++;
    segment = null;
    starvedSince = contextTime;
  });
  node.on('frame', (frame) => {
    frames++;
    const now = performance.now();
    while (segment && head < tail) {
      const index = pendingIndex[head % maxChunks] as number;
      const playFrame = segment.frame + Math.ceil(((index - segment.played) * rate) / 24000);
      if (playFrame >= frame.contextTime * rate) break;
      audioLatency[measured] = (frame.contextTime - (pendingContext[head % maxChunks] as number)) * 1000;
      wallLatency[measured] = now - (pendingWall[head % maxChunks] as number);
      measured++;
      head++;
    }
  });
  const socket = new WebSocket(socketUrl);
  const ended = new Promise<void>((resolve) => stream.on('ended', () => resolve()));
  socket.onmessage = (event: MessageEvent<string>) => {
    const message = JSON.parse(event.data) as { type: string; delta?: string };
    if (message.type === 'done') {
      stream.end();
      return;
    }
    const slot = tail % maxChunks;
    pendingIndex[slot] = pushed;
    pendingWall[slot] = performance.now();
    pendingContext[slot] = context.currentTime;
    tail++;
    const delta = message.delta as string;
    stream.pushBase64(delta);
    const padding = delta.endsWith('==') ? 2 : delta.endsWith('=') ? 1 : 0;
    pushed += ((delta.length * 3) / 4 - padding) / 2;
    maxBuffered = Math.max(maxBuffered, stream.bufferedSeconds);
  };
  await ended;
  await sleep(200);
  socket.close();
  const result = {
    seconds: stream.playedSeconds,
    frames,
    underruns,
    starvedSeconds,
    maxBufferedSeconds: maxBuffered,
    audioLatencyMs: percentiles(audioLatency, measured),
    wallLatencyMs: percentiles(wallLatency, measured),
    chunks: tail,
  };
  await node.dispose();
  await context.close();
  return result;
}

Object.assign(globalThis, { Bench: { streamRun } });
document.documentElement.dataset['ready'] = 'true';
