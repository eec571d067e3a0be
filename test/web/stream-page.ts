/**
 * Page drivers of the PCM stream tests (stream.test.ts), bundled with the other drivers (see page.ts): they run
 * `createPcmStream` of the built package against a WebSocket served by the test process, or in an
 * OfflineAudioContext with chunks pushed at chosen render times, and return what the node and the stream did.
 */
import * as LipSync from '../../src/web/index.js';
import type { PcmStreamMoment } from '../../src/web/index.js';
import { plain, sleep, type PlainFrame } from './page.js';

/** A frame and when the page received it (performance.now(), ms). */
export interface StreamFrame extends PlainFrame {
  receivedAt: number;
}

/** A stream event as plain data. */
export interface StreamEvent {
  type: 'playing' | 'underrun' | 'drained' | 'ended' | 'interrupted';
  contextTime: number;
  playedSeconds: number;
  heardSeconds?: number;
  droppedSeconds?: number;
  /** When the page heard it (performance.now(), ms). */
  receivedAt: number;
}

/** One chunk as it reached the page. */
export interface Arrival {
  /** performance.now() at arrival, ms. */
  wall: number;
  /** context.currentTime at arrival, s. */
  contextTime: number;
  /** Input frames pushed before this chunk. */
  before: number;
  frames: number;
  /** stream.bufferedSeconds right after the push. */
  buffered: number;
}

function recordEvents(stream: LipSync.PcmStream, events: StreamEvent[]): void {
  const add = (type: StreamEvent['type']) => (moment: PcmStreamMoment | { playedSeconds: number }) =>
    events.push({
      type,
      contextTime: 'contextTime' in moment ? moment.contextTime : NaN,
      receivedAt: performance.now(),
      ...moment,
    });
  for (const type of ['playing', 'underrun', 'drained', 'ended', 'interrupted'] as const) stream.on(type, add(type));
}

/** How {@link streamSocketRun} runs. */
export interface SocketRunConfig {
  socketUrl: string;
  contextRate: number;
  inputRate: number;
  startThresholdMs: number;
  leadMs?: number;
  /** Interrupt once this many seconds have played (and tell the server to stop). */
  interruptAfterSeconds?: number;
  /** The stream's `capacitySeconds`; default the library's. */
  capacitySeconds?: number;
}

/**
 * A realtime context at `contextRate`, the default node, and a PCM stream fed by the WebSocket at `socketUrl`
 * (JSON events with base64 → `pushBase64`, binary messages → `push`, `done` → `end()`). Runs until the stream has
 * ended (or, with an interrupt, 600 ms of audio after it) and returns every frame, event and arrival.
 */
export async function streamSocketRun(config: SocketRunConfig) {
  const context = new AudioContext({ sampleRate: config.contextRate, latencyHint: 'interactive' });
  await context.resume();
  const node = await LipSync.createLipSync(context, { fallback: false });
  const frames: StreamFrame[] = [];
  node.on('frame', (frame) => frames.push({ ...plain(frame), receivedAt: performance.now() }));
  // What reaches the speakers passes this analyser (the stream's `destination`), for the interrupt's check.
  const heardProbe = context.createAnalyser();
  heardProbe.fftSize = 512;
  heardProbe.connect(context.destination);
  const stream = await LipSync.createPcmStream(node, {
    sampleRate: config.inputRate,
    startThresholdMs: config.startThresholdMs,
    leadMs: config.leadMs ?? LipSync.DEFAULT_VISUAL_LEAD_MS,
    destination: heardProbe,
    ...(config.capacitySeconds === undefined ? {} : { capacitySeconds: config.capacitySeconds }),
  });
  const events: StreamEvent[] = [];
  recordEvents(stream, events);
  const arrivals: Arrival[] = [];
  const heard: { contextTime: number; peak: number }[] = [];
  const probe = new Float32Array(heardProbe.fftSize);
  let pushed = 0;
  const socket = new WebSocket(config.socketUrl);
  socket.binaryType = 'arraybuffer';
  const opened = new Promise<void>((resolve, reject) => {
    socket.onopen = () => resolve();
    socket.onerror = () => reject(new Error(`WebSocket ${config.socketUrl} failed`));
  });
  const interruptedAt = new Promise<void>((resolve) => {
    socket.onmessage = (event: MessageEvent<string | ArrayBuffer>) => {
      const wall = performance.now();
      const contextTime = context.currentTime;
      let frames: number;
      if (typeof event.data === 'string') {
        const message = JSON.parse(event.data) as { type: string; delta?: string };
        if (message.type === 'done') {
          stream.end();
          return;
        }
        frames = LipSync.decodeBase64Pcm16(message.delta as string).length;
        stream.pushBase64(message.delta as string);
      } else {
        frames = event.data.byteLength / 2;
        stream.push(event.data);
      }
      arrivals.push({ wall, contextTime, before: pushed, frames, buffered: stream.bufferedSeconds });
      pushed += frames;
      if (config.interruptAfterSeconds !== undefined && stream.playedSeconds >= config.interruptAfterSeconds) {
        socket.send(JSON.stringify({ type: 'cancel' }));
        stream.interrupt();
        resolve();
      }
    };
  });
  await opened;
  const ended = new Promise<void>((resolve) => stream.on('ended', () => resolve()));
  const watch = setInterval(() => {
    heardProbe.getFloatTimeDomainData(probe);
    let peak = 0;
    for (const value of probe) peak = Math.max(peak, Math.abs(value));
    heard.push({ contextTime: context.currentTime, peak });
  }, 10);
  if (config.interruptAfterSeconds !== undefined) {
    await interruptedAt;
    const cutAt = context.currentTime;
    while (context.currentTime < cutAt + 0.6) await sleep(20);
  } else {
    await ended;
  }
  await sleep(200);
  clearInterval(watch);
  socket.close();
  const result = {
    frames,
    events,
    arrivals,
    heard,
    contextRate: context.sampleRate,
    leadSeconds: stream.leadNode?.delayTime.value ?? null,
    stateAtEnd: stream.state,
    playedSeconds: stream.playedSeconds,
    weightsAtEnd: { ...node.weights },
  };
  stream.dispose();
  await node.dispose();
  await context.close();
  return result;
}

/** One push of {@link streamOfflineRun}: input frames `[from, to)` of the samples, pushed at render time `at` (s). */
export interface OfflinePush {
  at: number;
  from: number;
  to: number;
}

/**
 * Renders an OfflineAudioContext (Chromium: it needs `suspend()`) through a node and a PCM stream whose chunks are
 * pushed at chosen render times, each as an Int16Array, then `end()` at `endAt`. Returns the frames, the stream's
 * events and the rendered output (what is heard, after the lead) as base64 float32.
 */
export async function streamOfflineRun(config: {
  samplesUrl: string;
  inputRate: number;
  contextRate: number;
  seconds: number;
  startThresholdMs: number;
  leadMs: number;
  pushes: OfflinePush[];
  endAt: number;
  interruptAt?: number;
}) {
  const pcm = new Int16Array(await (await fetch(config.samplesUrl)).arrayBuffer());
  const context = new OfflineAudioContext(1, Math.round(config.seconds * config.contextRate), config.contextRate);
  const node = await LipSync.createLipSync(context, { fallback: false });
  const frames: PlainFrame[] = [];
  node.on('frame', (frame) => frames.push(plain(frame)));
  const stream = await LipSync.createPcmStream(node, {
    sampleRate: config.inputRate,
    startThresholdMs: config.startThresholdMs,
    leadMs: config.leadMs,
  });
  const events: StreamEvent[] = [];
  recordEvents(stream, events);
  // Actions by render quantum (an index, so that two times in one quantum share one suspend).
  const byQuantum = new Map<number, (() => void)[]>();
  const at = (time: number, action: () => void) => {
    const key = Math.ceil((time * config.contextRate) / 128);
    byQuantum.set(key, [...(byQuantum.get(key) ?? []), action]);
  };
  for (const push of config.pushes) at(push.at, () => stream.push(pcm.slice(push.from, push.to)));
  at(config.endAt, () => stream.end());
  if (config.interruptAt !== undefined) at(config.interruptAt, () => stream.interrupt());
  for (const [quantum, actions] of byQuantum) {
    void context.suspend((quantum * 128) / config.contextRate).then(async () => {
      for (const action of actions) action();
      // Let the messages reach the render thread before rendering goes on.
      await sleep(5);
      await context.resume();
    });
  }
  const rendered = await context.startRendering();
  await sleep(300);
  const heard = rendered.getChannelData(0);
  let binary = '';
  const bytes = new Uint8Array(heard.buffer, heard.byteOffset, heard.byteLength);
  for (let i = 0; i < bytes.length; i += 0x8000) binary += String.fromCharCode(...bytes.subarray(i, i + 0x8000));
  const result = { frames, events, heard: btoa(binary), weightsAtEnd: { ...node.weights } };
  await node.dispose();
  return result;
}

/** What each kind of bad input makes `createPcmStream` and `push` throw: `code: message`. */
export async function streamErrorsRun() {
  const context = new AudioContext({ sampleRate: 24000 });
  await context.resume();
  const node = await LipSync.createLipSync(context);
  const outcome = async (action: () => unknown) => {
    try {
      await action();
      return 'ok';
    } catch (error) {
      return `${(error as LipSync.LipSyncWebError).code}: ${(error as Error).message}`;
    }
  };
  const stream = await LipSync.createPcmStream(node, { sampleRate: 24000, output: false });
  const stereo = await LipSync.createPcmStream(node, { sampleRate: 24000, channels: 2, format: 'f32', output: false });
  const result = {
    noRate: await outcome(() => LipSync.createPcmStream(node, {} as LipSync.PcmStreamOptions)),
    badRate: await outcome(() => LipSync.createPcmStream(node, { sampleRate: 24000.5 })),
    badFormat: await outcome(() =>
      LipSync.createPcmStream(node, { sampleRate: 24000, format: 's24' as LipSync.PcmFormat }),
    ),
    badThreshold: await outcome(() => LipSync.createPcmStream(node, { sampleRate: 24000, startThresholdMs: -1 })),
    badChannels: await outcome(() => LipSync.createPcmStream(node, { sampleRate: 24000, channels: 9 })),
    string: await outcome(() => stream.push('hello' as unknown as ArrayBuffer)),
    array: await outcome(() => stream.push([1, 2, 3] as unknown as ArrayBuffer)),
    float64: await outcome(() => stream.push(new Float64Array(4))),
    oddBytes: await outcome(() => stream.push(new Uint8Array(3))),
    unalignedBytes: await outcome(() => stream.push(new Uint8Array(new ArrayBuffer(9), 1, 8))),
    nan: await outcome(() => stream.push(new Float32Array([0, NaN]))),
    notBase64: await outcome(() => stream.pushBase64('not base64!')),
    oddBase64: await outcome(() => stream.pushBase64(btoa('abc'))),
    decodeOdd: await outcome(() => LipSync.decodeBase64Pcm16(btoa('abc'))),
    decoded: [...LipSync.decodeBase64Pcm16(btoa(String.fromCharCode(0x01, 0x00, 0xff, 0xff)))],
    partialFrame: await outcome(() => stereo.push(new Float32Array(3))),
    stereoBytesOk: await outcome(() => stereo.push(new Uint8Array(16))),
    afterEnd: await outcome(() => {
      stream.end();
      stream.push(new Int16Array(2));
    }),
    afterDispose: await outcome(() => {
      stereo.dispose();
      stereo.push(new Float32Array(2));
    }),
    codes: [...LipSync.WEB_ERROR_CODES],
  };
  await node.dispose();
  await context.close();
  return result;
}

declare global {
  interface Window {
    S: typeof import('./stream-page.js');
  }
}
