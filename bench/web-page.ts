/**
 * Browser side of `npm run bench:web`, bundled by bench/web.mjs. Every figure is measured
 * here, in Chromium, in one run; bench/web.mjs only drives the page and prints.
 */
import {
  createLipSync,
  connectNode,
  playAudioBuffer,
  type CreateLipSyncOptions,
  type LipSyncNode,
} from '../src/web/index.js';

const WORKLET_URL = '/dist/web/lipsync.worklet.js';
const SAMPLE_RATE = 48000;
const sleep = (ms: number) => new Promise<void>((resolve) => setTimeout(resolve, ms));

/**
 * A synthetic vowel /a/: harmonics of 120 Hz shaped by formants at 700 and 1220 Hz,
 * starting at `onset` seconds after silence and lasting `length` seconds.
 */
function vowelAfterSilence(onset: number, length: number): Float32Array {
  const samples = new Float32Array(Math.round((onset + length) * SAMPLE_RATE));
  const start = Math.round(onset * SAMPLE_RATE);
  const formants = [
    { frequency: 700, bandwidth: 130, gain: 1 },
    { frequency: 1220, bandwidth: 70, gain: 0.5 },
    { frequency: 2600, bandwidth: 160, gain: 0.15 },
  ];
  const harmonics: { frequency: number; amplitude: number }[] = [];
  for (let h = 1; 120 * h < 5000; h++) {
    const frequency = 120 * h;
    let amplitude = 0;
    for (const formant of formants) {
      amplitude += formant.gain / (1 + ((frequency - formant.frequency) / formant.bandwidth) ** 2);
    }
    harmonics.push({ frequency, amplitude });
  }
  const total = harmonics.reduce((sum, each) => sum + each.amplitude, 0);
  for (let i = start; i < samples.length; i++) {
    const t = (i - start) / SAMPLE_RATE;
    let value = 0;
    for (const { frequency, amplitude } of harmonics) value += amplitude * Math.sin(2 * Math.PI * frequency * t);
    samples[i] = (0.3 * value) / total;
  }
  return samples;
}

interface TimedWeight {
  contextTime: number;
  mouthOpen: number;
}

/** Audio time from onset until mouthOpen first reaches half its steady value (mean of the last 0.3 s). */
function onsetLatency(frames: TimedWeight[], onset: number, end: number): number {
  const steadyFrames = frames.filter((frame) => frame.contextTime > end - 0.3 && frame.contextTime <= end);
  const steady = steadyFrames.reduce((sum, frame) => sum + frame.mouthOpen, 0) / steadyFrames.length;
  const reached = frames.find((frame) => frame.contextTime >= onset && frame.mouthOpen >= 0.5 * steady);
  return reached ? reached.contextTime - onset : NaN;
}

async function renderFrames(
  samples: Float32Array,
  options: CreateLipSyncOptions,
  readEvery: number | null,
): Promise<TimedWeight[]> {
  const context = new OfflineAudioContext(1, samples.length, SAMPLE_RATE);
  const node = await createLipSync(context, { workletUrl: WORKLET_URL, fallback: false, ...options });
  const frames: TimedWeight[] = [];
  node.on('frame', (frame) => frames.push({ contextTime: frame.contextTime, mouthOpen: frame.mouthOpen }));
  const buffer = context.createBuffer(1, samples.length, SAMPLE_RATE);
  buffer.copyToChannel(samples as Float32Array<ArrayBuffer>, 0);
  playAudioBuffer(node, buffer, { output: false });
  if (readEvery !== null) {
    // A page reads the analyser once per animation frame; the data it sees is that of the last render quantum.
    for (let k = 1; k * readEvery < samples.length - 128; k++) {
      const at = Math.floor((k * readEvery) / 128) * 128;
      void context.suspend(at / SAMPLE_RATE).then(() => {
        node.update();
        return context.resume();
      });
    }
  }
  await context.startRendering();
  let last = -1;
  while (frames.length !== last) {
    last = frames.length;
    await sleep(100);
  }
  await node.dispose();
  return frames;
}

/** One onset-latency configuration, over 16 onset phases against the hop or the read grid. */
export interface LatencyResult {
  name: string;
  meanMs: number;
  minMs: number;
  maxMs: number;
}

export async function measureOnsetLatency(): Promise<LatencyResult[]> {
  const configs: { name: string; options: CreateLipSyncOptions; readEvery: number | null }[] = [
    {
      name: 'analyser backend, paper preset, one read per 60 Hz frame',
      options: { backend: 'analyser', preset: 'paper', readMode: 'manual' },
      readEvery: SAMPLE_RATE / 60,
    },
    {
      name: 'worklet, paper preset at 60 frames/s (paper timing in the worklet)',
      options: { preset: 'paper', frameRate: 60 },
      readEvery: null,
    },
    { name: 'worklet, paper preset, default hop 256', options: { preset: 'paper' }, readEvery: null },
    { name: 'worklet, paper preset, hop 128', options: { preset: 'paper', hopSize: 128 }, readEvery: null },
    { name: 'worklet, default preset (default model), default hop 256', options: {}, readEvery: null },
  ];
  const results: LatencyResult[] = [];
  for (const config of configs) {
    const latencies: number[] = [];
    for (let phase = 0; phase < 16; phase++) {
      const onset = 0.5 + (phase * 53) / SAMPLE_RATE;
      const samples = vowelAfterSilence(onset, 1);
      const frames = await renderFrames(samples, config.options, config.readEvery);
      latencies.push(onsetLatency(frames, onset, onset + 1));
    }
    results.push({
      name: config.name,
      meanMs: (1000 * latencies.reduce((sum, value) => sum + value, 0)) / latencies.length,
      minMs: 1000 * Math.min(...latencies),
      maxMs: 1000 * Math.max(...latencies),
    });
  }
  return results;
}

/** Result of the realtime run. */
export interface LiveResult {
  seconds: number;
  sampleRate: number;
  hop: number;
  framesExpected: number;
  framesReceived: number;
  framesMissing: number;
  discontinuities: number;
  underrunEvents: number | null;
  underrunSeconds: number | null;
  ageAtDeliveryMs: { p50: number; p99: number; max: number; p50ByTenth: number[] };
  arrivalBeforeHeardMs: { p1: number; p50: number; p99: number };
  outputLatencyMs: number;
  animationFrames: number;
  messages: number;
  perAnimationFrameUs: { messages: number; weightsRead: number };
  weightsReadNs: number;
  transport: string | null;
}

/** Playback underruns of a realtime context playing the vowel loop with no lip-sync node: the machine's own baseline. */
export async function baselineRun(
  seconds: number,
): Promise<{ underrunEvents: number | null; underrunSeconds: number | null }> {
  const context = new AudioContext({ latencyHint: 'interactive' });
  await context.resume();
  const vowel = vowelAfterSilence(0, 2);
  const buffer = context.createBuffer(1, vowel.length, context.sampleRate);
  buffer.copyToChannel(vowel as Float32Array<ArrayBuffer>, 0);
  const player = context.createBufferSource();
  player.buffer = buffer;
  player.loop = true;
  player.connect(context.createGain());
  player.start();
  await new Promise<void>((resolve) => {
    const stopAt = performance.now() + seconds * 1000;
    const tick = () => (performance.now() < stopAt ? requestAnimationFrame(tick) : resolve());
    requestAnimationFrame(tick);
  });
  const stats = (context as AudioContext & { playbackStats?: { underrunEvents: number; underrunDuration: number } })
    .playbackStats;
  player.stop();
  await context.close();
  return {
    underrunEvents: stats ? stats.underrunEvents : null,
    underrunSeconds: stats ? stats.underrunDuration : null,
  };
}

/** Runs a realtime context with the worklet at hop `hop` for `seconds`, measuring delivery and main-thread cost. */
export async function liveRun(seconds: number, hop: number, transport: 'message' | 'shared'): Promise<LiveResult> {
  const context = new AudioContext({ latencyHint: 'interactive' });
  await context.resume();
  const node: LipSyncNode = await createLipSync(context, {
    workletUrl: WORKLET_URL,
    fallback: false,
    hopSize: hop,
    transport,
  });
  const vowel = vowelAfterSilence(0, 2);
  const buffer = context.createBuffer(1, vowel.length, context.sampleRate);
  buffer.copyToChannel(vowel as Float32Array<ArrayBuffer>, 0);
  const player = context.createBufferSource();
  player.buffer = buffer;
  player.loop = true;
  player.start();
  connectNode(node, player);
  const port = (node.workletNode as AudioWorkletNode).port;
  const handler = port.onmessage as (this: MessagePort, event: MessageEvent) => void;
  let messageTime = 0;
  let messages = 0;
  port.onmessage = function (event) {
    const start = performance.now();
    handler.call(this, event);
    messageTime += performance.now() - start;
    messages++;
  };
  const ages: number[] = [];
  const beforeHeard: number[] = [];
  let framesReceived = 0;
  let discontinuities = 0;
  let firstTime = -1;
  let lastTime = -1;
  const hopSeconds = hop / context.sampleRate;
  node.on('frame', (frame) => {
    framesReceived++;
    if (firstTime < 0) firstTime = frame.time;
    if (lastTime >= 0 && Math.abs(frame.time - lastTime - hopSeconds) > 1e-9) discontinuities++;
    lastTime = frame.time;
    ages.push(context.currentTime - frame.contextTime);
    const stamp = context.getOutputTimestamp();
    if (stamp.contextTime !== undefined && stamp.performanceTime !== undefined) {
      const playingNow = stamp.contextTime + (performance.now() - stamp.performanceTime) / 1000;
      beforeHeard.push(frame.contextTime - playingNow);
    }
  });
  let animationFrames = 0;
  let readTime = 0;
  let sink = 0;
  const stopAt = performance.now() + seconds * 1000;
  await new Promise<void>((resolve) => {
    const tick = () => {
      const start = performance.now();
      const weights = node.weights;
      sink += weights.kiss + weights.lipsClosed + weights.mouthOpen;
      readTime += performance.now() - start;
      animationFrames++;
      if (performance.now() < stopAt) requestAnimationFrame(tick);
      else resolve();
    };
    requestAnimationFrame(tick);
  });
  const reads = 200000;
  const readStart = performance.now();
  for (let i = 0; i < reads; i++) sink += node.weights.mouthOpen;
  const weightsReadNs = ((performance.now() - readStart) * 1e6) / reads;
  const stats = (context as AudioContext & { playbackStats?: { underrunEvents: number; underrunDuration: number } })
    .playbackStats;
  const framesExpected = Math.round((lastTime - firstTime) / hopSeconds) + 1;
  const decile = Math.ceil(ages.length / 10);
  const ageByTenth: number[] = [];
  for (let at = 0; at < ages.length; at += decile) {
    const part = ages.slice(at, at + decile).sort((a, b) => a - b);
    ageByTenth.push(1000 * (part[Math.floor(part.length / 2)] ?? NaN));
  }
  ages.sort((a, b) => a - b);
  beforeHeard.sort((a, b) => a - b);
  const heardQuantile = (q: number) =>
    1000 * (beforeHeard[Math.min(beforeHeard.length - 1, Math.floor(q * beforeHeard.length))] ?? NaN);
  const quantile = (q: number) => 1000 * (ages[Math.min(ages.length - 1, Math.floor(q * ages.length))] ?? NaN);
  const result: LiveResult = {
    seconds,
    sampleRate: context.sampleRate,
    hop,
    framesExpected,
    framesReceived,
    framesMissing: framesExpected - framesReceived,
    discontinuities,
    underrunEvents: stats ? stats.underrunEvents : null,
    underrunSeconds: stats ? stats.underrunDuration : null,
    ageAtDeliveryMs: { p50: quantile(0.5), p99: quantile(0.99), max: quantile(1), p50ByTenth: ageByTenth },
    arrivalBeforeHeardMs: { p1: heardQuantile(0.01), p50: heardQuantile(0.5), p99: heardQuantile(0.99) },
    outputLatencyMs: 1000 * (context.outputLatency + context.baseLatency),
    animationFrames,
    perAnimationFrameUs: {
      messages: (1000 * messageTime) / animationFrames,
      weightsRead: (1000 * readTime) / animationFrames,
    },
    messages,
    weightsReadNs: sink === -1 ? 0 : weightsReadNs,
    transport: node.transport,
  };
  player.stop();
  await node.dispose();
  await context.close();
  return result;
}

declare global {
  interface Window {
    Bench: {
      measureOnsetLatency: typeof measureOnsetLatency;
      liveRun: typeof liveRun;
      baselineRun: typeof baselineRun;
    };
  }
}
window.Bench = { measureOnsetLatency, liveRun, baselineRun };
document.documentElement.dataset['ready'] = 'true';
