// createPcmStream in real browsers, loading the built package: a WebSocket server in this process sends 24 kHz
// PCM16 with 20–200 ms of arrival jitter; the frames the node delivers must be analyzeBuffer() of exactly what the
// player fed it (the stream, resampled where the context runs at another rate, with silence only where the stream
// starved), starvation is reported and recovers, and interrupt() rests the mouth and silences the sound.
import { createServer, type Server } from 'node:http';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { analyzeBuffer, type LipSyncFrame } from '../../src/core/index.js';
import { resamplePcm } from '../../src/core/resampler.js';
import { attachPcmSocket, seededRandom, sendPcm, toPcm16, type PcmSendPlan } from '../../demo/pcm-socket.js';
import { BROWSERS, launchBrowser, type TestBrowser, type TestPage, type TestServer } from '../helpers/browser.js';
import { readWav } from '../helpers/wav.js';
import { openTestPage, serveWebPage } from './harness.js';
import type { StreamEvent, StreamFrame } from './stream-page.js';
import type { PlainFrame } from './page.js';

const INPUT_RATE = 24000;
const WEIGHTS = ['kiss', 'lipsClosed', 'mouthOpen'] as const;

// About 5.5 s of speech at 24 kHz: the 48 kHz fixture three times, 0.2 s apart, resampled as a TTS would send it.
const speech = readWav(new URL('../fixtures/speech-48000.wav', import.meta.url));
const gap = new Float32Array(9600);
const speech48 = Float32Array.from([...speech.samples, ...gap, ...speech.samples, ...gap, ...speech.samples]);
const pcm = toPcm16(resamplePcm(speech48, 48000, INPUT_RATE));
/** The stream as the player decodes it (s16 / 32768). */
const streamFloat = Float32Array.from(pcm, (value) => value / 32768);

let server: TestServer;
let socketServer: Server;
let socketOrigin = '';

beforeAll(async () => {
  server = await serveWebPage();
  server.route(
    '/speech-24000.s16',
    Buffer.from(pcm.buffer, pcm.byteOffset, pcm.byteLength),
    'application/octet-stream',
  );
  socketServer = createServer((_, response) => response.writeHead(404).end());
  attachPcmSocket(socketServer, '/tts', (socket, request) => {
    const query = new URL(request.url ?? '/', 'http://x').searchParams;
    const pause = query.get('pause')?.split(':').map(Number);
    const plan: PcmSendPlan = {
      sampleRate: INPUT_RATE,
      encoding: query.get('encoding') === 'binary' ? 'binary' : 'json',
      chunkMs: Number(query.get('chunkMs') ?? 40),
      seed: Number(query.get('seed') ?? 1),
      speed: Number(query.get('speed') ?? 1),
      ...(pause ? { pause: { afterSeconds: pause[0] as number, ms: pause[1] as number } } : {}),
    };
    void sendPcm(socket, pcm, plan);
  });
  await new Promise<void>((resolve) => socketServer.listen(0, '127.0.0.1', resolve));
  const address = socketServer.address();
  socketOrigin = `ws://127.0.0.1:${typeof address === 'object' && address ? address.port : 0}`;
}, 60_000);

afterAll(async () => {
  await server?.close();
  socketServer?.closeAllConnections();
  await new Promise<void>((resolve) => socketServer?.close(() => resolve()));
});

interface Segment {
  /** Context frame where playback (re)started and where it stopped (underrun or drained). */
  from: number;
  to: number;
}

/** The stretches the player played, from its events: each `playing` to the next `underrun` or `drained`. */
function segments(events: StreamEvent[], rate: number): Segment[] {
  const result: Segment[] = [];
  let from: number | null = null;
  for (const event of events) {
    const frame = Math.round(event.contextTime * rate);
    if (event.type === 'playing') from = frame;
    else if ((event.type === 'underrun' || event.type === 'drained') && from !== null) {
      result.push({ from, to: frame });
      from = null;
    }
  }
  return result;
}

/**
 * What the node heard from its first frame on: silence, then the player's output (the stream at the context's
 * rate) laid on the segments it played, silence between them. Fails unless the segments hold exactly every sample.
 */
function heardByNode(frames: PlainFrame[], events: StreamEvent[], rate: number): Float32Array {
  const played = rate === INPUT_RATE ? streamFloat : resamplePcm(streamFloat, INPUT_RATE, rate);
  const first = frames[0] as PlainFrame;
  const origin = Math.round((first.contextTime - first.time) * rate);
  const last = frames[frames.length - 1] as PlainFrame;
  const audio = new Float32Array(Math.round(last.time * rate));
  let offset = 0;
  for (const { from, to } of segments(events, rate)) {
    audio.set(played.subarray(offset, offset + to - from), from - origin);
    offset += to - from;
  }
  expect(offset, 'samples played over all segments').toBe(played.length);
  return audio;
}

function maxWeightDifference(actual: PlainFrame[], expected: LipSyncFrame[]): number {
  let worst = 0;
  const count = Math.min(actual.length, expected.length);
  for (let i = 0; i < count; i++) {
    for (const key of WEIGHTS) {
      worst = Math.max(worst, Math.abs((actual[i] as PlainFrame)[key] - (expected[i] as LipSyncFrame)[key]));
    }
  }
  return worst;
}

function expectFramesOf(frames: PlainFrame[], events: StreamEvent[], rate: number): void {
  const audio = heardByNode(frames, events, rate);
  const expected = analyzeBuffer(audio, rate, { causal: true, hopSize: 256 });
  expect(frames.length).toBeGreaterThanOrEqual(expected.length);
  expect(expected.length).toBeGreaterThan(300);
  for (let i = 0; i < expected.length; i++) {
    expect((frames[i] as PlainFrame).time).toBeCloseTo((expected[i] as LipSyncFrame).time, 9);
  }
  expect(maxWeightDifference(frames, expected)).toBeLessThanOrEqual(1e-4);
  expect(Math.max(...frames.map((frame) => frame.mouthOpen))).toBeGreaterThan(0.3);
}

/** Arrival → first frame that analysed the chunk's first sample, in audio time and in wall time (ms). */
function latencies(
  run: {
    frames: StreamFrame[];
    events: StreamEvent[];
    arrivals: { wall: number; contextTime: number; before: number }[];
  },
  rate: number,
): { audio: number[]; wall: number[] } {
  const audio: number[] = [];
  const wall: number[] = [];
  const parts = segments(run.events, rate);
  for (const arrival of run.arrivals) {
    const output = Math.ceil((arrival.before * rate) / INPUT_RATE);
    let offset = 0;
    for (const part of parts) {
      if (output < offset + part.to - part.from) {
        const frame = (part.from + output - offset) / rate;
        const analysed = run.frames.find((candidate) => candidate.contextTime > frame);
        if (analysed) {
          audio.push((analysed.contextTime - arrival.contextTime) * 1000);
          wall.push(analysed.receivedAt - arrival.wall);
        }
        break;
      }
      offset += part.to - part.from;
    }
  }
  return { audio, wall };
}

const percentile = (values: number[], p: number) =>
  [...values].sort((a, b) => a - b)[Math.min(values.length - 1, Math.floor(p * values.length))] ?? NaN;

describe.each(BROWSERS)('%s', (name) => {
  let browser: TestBrowser;
  let page: TestPage;

  beforeAll(async () => {
    browser = await launchBrowser(name);
    page = await openTestPage(browser, `${server.origin}/page.html`);
  }, 60_000);

  afterAll(async () => {
    await browser?.close();
  });

  for (const { contextRate, encoding } of [
    { contextRate: 24000, encoding: 'json' },
    { contextRate: 48000, encoding: 'binary' },
  ] as const) {
    it(`a jittered WebSocket stream (${encoding}) into a ${contextRate / 1000} kHz context: frames are analyzeBuffer of what was played`, async () => {
      const run = await page.evaluate((config) => window.S.streamSocketRun(config), {
        socketUrl: `${socketOrigin}/tts?encoding=${encoding}&seed=${contextRate}`,
        contextRate,
        inputRate: INPUT_RATE,
        startThresholdMs: 400,
      });
      expect(run.contextRate).toBe(contextRate);
      expect(run.stateAtEnd).toBe('ended');
      expect(run.events.map((event) => event.type).filter((type) => type !== 'underrun' && type !== 'playing')).toEqual(
        ['drained', 'ended'],
      );
      expect(run.playedSeconds).toBeCloseTo(pcm.length / INPUT_RATE, 9);
      expect(run.arrivals.reduce((sum, arrival) => sum + arrival.frames, 0)).toBe(pcm.length);
      expect(run.leadSeconds).toBeCloseTo(0.05, 6);
      // Before playback starts nothing is consumed: the chunk that reaches the threshold finds it buffered.
      expect(Math.max(...run.arrivals.map((arrival) => arrival.buffered))).toBeGreaterThanOrEqual(0.4);
      // Exact whatever the machine did: silence is inserted only where the player reported an underrun.
      expectFramesOf(run.frames, run.events, contextRate);
      const underruns = run.events.filter((event) => event.type === 'underrun').length;
      const { audio, wall } = latencies(run, contextRate);
      console.log(
        `${name} ${contextRate} Hz: ${run.arrivals.length} chunks, ${underruns} underruns; arrival → first frame ` +
          `of the chunk: audio time median ${percentile(audio, 0.5).toFixed(1)} ms (p95 ${percentile(audio, 0.95).toFixed(1)}), ` +
          `wall median ${percentile(wall, 0.5).toFixed(1)} ms (p95 ${percentile(wall, 0.95).toFixed(1)})`,
      );
      expect(audio.length).toBeGreaterThan(run.arrivals.length / 2);
    }, 60_000);
  }

  it('a reply sent 20× faster than real time into a 1 s ring: the rest waits on the main thread, nothing is lost', async () => {
    const run = await page.evaluate((config) => window.S.streamSocketRun(config), {
      socketUrl: `${socketOrigin}/tts?speed=20&seed=13`,
      contextRate: 48000,
      inputRate: INPUT_RATE,
      startThresholdMs: 100,
      capacitySeconds: 1,
    });
    // Far more was pushed ahead than the ring holds.
    expect(Math.max(...run.arrivals.map((arrival) => arrival.buffered))).toBeGreaterThan(2);
    expect(run.playedSeconds).toBeCloseTo(pcm.length / INPUT_RATE, 9);
    expectFramesOf(run.frames, run.events, 48000);
    console.log(
      `${name}: 20× real time into a 1 s ring: ${run.events.filter((e) => e.type === 'underrun').length} underruns`,
    );
  }, 60_000);

  it('a stalled stream is reported as an underrun, the mouth closes while starved, and playback resumes exactly', async () => {
    const run = await page.evaluate((config) => window.S.streamSocketRun(config), {
      socketUrl: `${socketOrigin}/tts?pause=1.2:900&seed=7`,
      contextRate: 24000,
      inputRate: INPUT_RATE,
      startThresholdMs: 200,
    });
    const starved = run.events.filter((event) => event.type === 'underrun');
    expect(starved.length).toBeGreaterThanOrEqual(1);
    const resumed = run.events.find(
      (event) => event.type === 'playing' && event.contextTime > (starved[0] as StreamEvent).contextTime,
    );
    expect(resumed).toBeDefined();
    // The underrun came after at least the first 1.2 s, less than what had been sent.
    expect((starved[0] as StreamEvent).playedSeconds).toBeGreaterThan(1.0);
    expectFramesOf(run.frames, run.events, 24000);
    // While starved the node hears silence and the mouth closes as at the end of a word: shut within 150 ms.
    const [from, to] = [(starved[0] as StreamEvent).contextTime + 0.15, (resumed as StreamEvent).contextTime];
    const during = run.frames.filter((frame) => frame.contextTime > from && frame.contextTime <= to);
    expect(during.length).toBeGreaterThan(10);
    expect(Math.max(...during.map((frame) => Math.max(frame.kiss, frame.lipsClosed, frame.mouthOpen)))).toBeLessThan(
      0.01,
    );
    expect(run.stateAtEnd).toBe('ended');
  }, 60_000);

  it('interrupt() (barge-in) silences the sound and rests the mouth within 100 ms of audio time', async () => {
    const run = await page.evaluate((config) => window.S.streamSocketRun(config), {
      socketUrl: `${socketOrigin}/tts?seed=11`,
      contextRate: 24000,
      inputRate: INPUT_RATE,
      startThresholdMs: 150,
      interruptAfterSeconds: 1.5,
    });
    const cut = run.events.find((event) => event.type === 'interrupted') as StreamEvent;
    expect(cut).toBeDefined();
    expect(cut.playedSeconds).toBeGreaterThan(1.4);
    expect(cut.droppedSeconds).toBeGreaterThan(0);
    expect(cut.heardSeconds).toBeCloseTo(cut.playedSeconds - 0.05, 6);
    const before = run.frames.filter((frame) => frame.contextTime < cut.contextTime);
    expect(Math.max(...before.map((frame) => frame.mouthOpen))).toBeGreaterThan(0.3);
    const after = run.frames.filter((frame) => frame.contextTime >= cut.contextTime + 0.1);
    expect(after.length).toBeGreaterThan(20);
    for (const frame of after) expect([frame.kiss, frame.lipsClosed, frame.mouthOpen]).toEqual([0, 0, 0]);
    const moving = run.frames.filter(
      (frame) => frame.contextTime >= cut.contextTime && (frame.kiss || frame.lipsClosed || frame.mouthOpen),
    );
    const restAfter = moving.length ? (moving[moving.length - 1] as StreamFrame).contextTime - cut.contextTime : 0;
    console.log(`${name}: interrupt → mouth at rest after ${(restAfter * 1000).toFixed(1)} ms of audio time`);
    // The sound is silenced too, the lead delay's contents included: nothing reaches the speakers after the cut
    // (the probe's window is 512 samples, 21 ms).
    const heardBefore = run.heard.filter((probe) => probe.contextTime < cut.contextTime);
    expect(Math.max(...heardBefore.map((probe) => probe.peak))).toBeGreaterThan(0.05);
    const heardAfter = run.heard.filter((probe) => probe.contextTime > cut.contextTime + 0.05);
    expect(heardAfter.length).toBeGreaterThan(10);
    expect(Math.max(...heardAfter.map((probe) => probe.peak))).toBe(0);
    expect(run.weightsAtEnd).toMatchObject({ kiss: 0, lipsClosed: 0, mouthOpen: 0 });
  }, 60_000);

  it('rejects bad chunks, bad options and pushes after end() with coded errors', async () => {
    const run = await page.evaluate(() => window.S.streamErrorsRun());
    expect(run.codes).toEqual(expect.arrayContaining(['bad-chunk', 'stream-ended']));
    expect(run.noRate).toMatch(/^invalid-option: lipsync-live: sampleRate must be an integer/);
    expect(run.badRate).toMatch(/^invalid-option: .*sampleRate must be an integer/);
    expect(run.badFormat).toMatch(/^invalid-option: .*format must be "s16" or "f32"/);
    expect(run.badThreshold).toMatch(/^invalid-option: .*startThresholdMs must be a number of milliseconds/);
    expect(run.badChannels).toMatch(/^invalid-option: .*channels must be an integer in \[1, 8\]/);
    for (const key of [
      'string',
      'array',
      'float64',
      'oddBytes',
      'nan',
      'notBase64',
      'oddBase64',
      'decodeOdd',
      'partialFrame',
    ] as const) {
      expect(run[key], key).toMatch(/^bad-chunk: lipsync-live: /);
    }
    expect(run.oddBytes).toMatch(/odd byte length/);
    expect(run.float64).toMatch(/Float64Array is not PCM/);
    expect(run.unalignedBytes).toBe('ok');
    expect(run.stereoBytesOk).toBe('ok');
    expect(run.decoded).toEqual([1, -1]);
    expect(run.afterEnd).toMatch(/^stream-ended: lipsync-live: push after end\(\)/);
    expect(run.afterDispose).toMatch(/^stream-ended: lipsync-live: push after the PCM stream was disposed/);
  }, 30_000);

  // Firefox has no OfflineAudioContext.suspend(), which places each push on a render quantum.
  it.runIf(name === 'chromium')(
    'offline, with jittered pushes inside the start threshold: no underrun, the frames of the concatenation, the sound delayed by the lead',
    async () => {
      const chunk = 960; // 40 ms
      const random = seededRandom(5);
      const pushes = [];
      let previous = 0;
      for (let from = 0, i = 0; from < pcm.length; from += chunk, i++) {
        // Each chunk 20–200 ms after its real-time moment, never before the one before it (a socket keeps order).
        previous = Math.max(previous, i * 0.04 + 0.02 + random() * 0.18);
        pushes.push({ at: previous, from, to: Math.min(pcm.length, from + chunk) });
      }
      const endAt = (pushes[pushes.length - 1]?.at as number) + 0.01;
      const seconds = pcm.length / INPUT_RATE + 1;
      const run = await page.evaluate((config) => window.S.streamOfflineRun(config), {
        samplesUrl: '/speech-24000.s16',
        inputRate: INPUT_RATE,
        contextRate: 24000,
        seconds,
        startThresholdMs: 300,
        leadMs: 50,
        pushes,
        endAt,
      });
      expect(run.events.map((event) => event.type).filter((type) => type !== 'ended')).toEqual(['playing', 'drained']);
      const start = Math.round((run.events[0] as StreamEvent).contextTime * 24000);
      // Playback starts on the first render quantum with 300 ms buffered beyond the first push.
      expect(start).toBeGreaterThan(0.3 * 24000);
      const expected = new Float32Array(Math.round(seconds * 24000));
      expected.set(streamFloat, start);
      expectFramesOf(run.frames, run.events, 24000);
      const analysed = analyzeBuffer(expected, 24000, { causal: true, hopSize: 256 });
      expect(maxWeightDifference(run.frames, analysed)).toBeLessThanOrEqual(1e-4);
      // What is heard is the stream, sample for sample, 50 ms (1200 samples) after the analysis.
      const heard = new Float32Array(Uint8Array.from(Buffer.from(run.heard, 'base64')).buffer);
      let worst = 0;
      for (let i = 0; i < heard.length; i++)
        worst = Math.max(worst, Math.abs((heard[i] as number) - (i >= 1200 ? (expected[i - 1200] as number) : 0)));
      expect(worst).toBe(0);
    },
    120_000,
  );
});
