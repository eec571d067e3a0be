/**
 * Code that runs inside the test pages: small drivers the tests call through `page.evaluate(() => window.T.…)`.
 * Bundled by the harness with esbuild, without the library: the import of src/web below only gives the drivers
 * src's types (so type-checking needs no build); the bundle imports `lipsync-live/web` in its place, which the
 * page's import map resolves to the built dist/web/index.js (see `bundle(…, { shipped: true })`).
 */
import * as LipSync from '../../src/web/index.js';
import type { CreateLipSyncOptions, LipSyncNode, WebLipSyncFrame } from '../../src/web/index.js';

/** A frame as plain data (typed arrays become arrays) so that it crosses `page.evaluate`. */
export interface PlainFrame {
  time: number;
  contextTime: number;
  kiss: number;
  lipsClosed: number;
  mouthOpen: number;
  energies?: number[];
  /** Length and sum of the finite values of the spectrum, a checksum that keeps the payload small. */
  spectrum?: { length: number; sum: number };
  /** The five vowel weights a i u e o, when the frame has them. */
  vowels?: { a: number; i: number; u: number; e: number; o: number };
}

function spectrumChecksum(spectrum: ArrayLike<number>): { length: number; sum: number } {
  let sum = 0;
  for (let i = 0; i < spectrum.length; i++) if (Number.isFinite(spectrum[i])) sum += spectrum[i] as number;
  return { length: spectrum.length, sum };
}

export { spectrumChecksum };

export function plain(frame: WebLipSyncFrame): PlainFrame {
  const out: PlainFrame = {
    time: frame.time,
    contextTime: frame.contextTime,
    kiss: frame.kiss,
    lipsClosed: frame.lipsClosed,
    mouthOpen: frame.mouthOpen,
  };
  if (frame.energies) out.energies = [...frame.energies];
  if (frame.spectrum) out.spectrum = spectrumChecksum(frame.spectrum);
  if (frame.vowels) out.vowels = { ...frame.vowels };
  return out;
}

export const sleep = (ms: number) => new Promise<void>((resolve) => setTimeout(resolve, ms));

/** Fetches raw little-endian float32 samples served by the test. */
export async function fetchSamples(url: string): Promise<Float32Array> {
  const response = await fetch(url);
  return new Float32Array(await response.arrayBuffer());
}

function bufferOf(context: BaseAudioContext, samples: Float32Array): AudioBuffer {
  const buffer = context.createBuffer(1, samples.length, context.sampleRate);
  buffer.copyToChannel(samples as Float32Array<ArrayBuffer>, 0);
  return buffer;
}

/** Waits until `count()` stops changing for `quietMs` (messages from the worklet drained). */
export async function settle(count: () => number, quietMs = 150, limitMs = 10000): Promise<void> {
  const start = performance.now();
  let last = -1;
  let since = performance.now();
  while (performance.now() - start < limitMs) {
    const now = count();
    if (now !== last) {
      last = now;
      since = performance.now();
    } else if (performance.now() - since >= quietMs) {
      return;
    }
    await sleep(10);
  }
}

/** A scheduled live option change for {@link renderWorkletOffline}. */
export interface OptionChange {
  /** Context time in seconds (a multiple of 128 samples) at which to change. */
  at: number;
  options: LipSync.CreateLipSyncOptions;
}

/**
 * Renders samples through the worklet backend in an OfflineAudioContext and returns every frame.
 */
export async function renderWorkletOffline(
  samplesUrl: string,
  sampleRate: number,
  options: CreateLipSyncOptions,
  change?: OptionChange,
): Promise<{ frames: PlainFrame[]; backend: string; transport: string | null; errors: string[] }> {
  const samples = await fetchSamples(samplesUrl);
  const context = new OfflineAudioContext(1, samples.length, sampleRate);
  const node = await LipSync.createLipSync(context, { fallback: false, ...options });
  const frames: PlainFrame[] = [];
  const errors: string[] = [];
  node.on('frame', (frame) => frames.push(plain(frame)));
  node.on('error', (error) => errors.push(`${error.code}: ${error.message}`));
  LipSync.playAudioBuffer(node, bufferOf(context, samples), { output: false });
  if (change) {
    void context.suspend(change.at).then(async () => {
      node.setOptions(change.options);
      // Let the message reach the render thread before rendering continues.
      await sleep(200);
      await context.resume();
    });
  }
  await context.startRendering();
  await settle(() => frames.length);
  const result = { frames, backend: node.backend, transport: node.transport, errors };
  await node.dispose();
  return result;
}

/**
 * Renders samples through the analyser backend in an OfflineAudioContext, reading the
 * AnalyserNode once every `hopSamples` (a multiple of 128), as a page reads it once per animation frame.
 */
export async function renderAnalyserOffline(
  samplesUrl: string,
  sampleRate: number,
  options: CreateLipSyncOptions,
  hopSamples: number,
): Promise<PlainFrame[]> {
  const samples = await fetchSamples(samplesUrl);
  const context = new OfflineAudioContext(1, samples.length, sampleRate);
  const node = await LipSync.createLipSync(context, { ...options, backend: 'analyser', readMode: 'manual' });
  const frames: PlainFrame[] = [];
  node.on('frame', (frame) => frames.push(plain(frame)));
  LipSync.playAudioBuffer(node, bufferOf(context, samples), { output: false });
  for (let end = hopSamples; end <= samples.length - 128; end += hopSamples) {
    void context.suspend(end / sampleRate).then(() => {
      node.update();
      return context.resume();
    });
  }
  await context.startRendering();
  await node.dispose();
  return frames;
}

/**
 * Collects frames from a live node for `ms` milliseconds of audio: until its context's clock has advanced that
 * far, or for three times as long on the wall clock. On a loaded machine the audio clock falls behind (Firefox's
 * audio thread through a PulseAudio null sink most), and what a node delivers follows the audio, not the wall.
 */
export async function collect(node: LipSyncNode, ms: number): Promise<PlainFrame[]> {
  const frames: PlainFrame[] = [];
  const off = node.on('frame', (frame) => frames.push(plain(frame)));
  const context = node.context;
  const until = context.currentTime + ms / 1000;
  const start = performance.now();
  await sleep(ms);
  while (context.state === 'running' && context.currentTime < until && performance.now() - start < 3 * ms) {
    await sleep(10);
  }
  off();
  return frames;
}

/** A realtime context at `sampleRate` (the tests' own, never the library's). */
export function realtimeContext(sampleRate = 48000): AudioContext {
  return new AudioContext({ sampleRate, latencyHint: 'interactive' });
}

/** Loads an AudioBuffer from a URL in `context`. */
export async function loadBuffer(context: BaseAudioContext, url: string): Promise<AudioBuffer> {
  const response = await fetch(url);
  return context.decodeAudioData(await response.arrayBuffer());
}

/** A sawtooth "vowel" source at 150 Hz through a 700 Hz band-pass: voiced, energy in the 500–3000 Hz bands. */
export function vowel(context: BaseAudioContext): { output: AudioNode; stop(): void } {
  const oscillator = context.createOscillator();
  oscillator.type = 'sawtooth';
  oscillator.frequency.value = 150;
  const formant = context.createBiquadFilter();
  formant.type = 'bandpass';
  formant.frequency.value = 700;
  formant.Q.value = 1;
  const level = context.createGain();
  level.gain.value = 0.5;
  oscillator.connect(formant).connect(level);
  oscillator.start();
  return {
    output: level,
    stop: () => {
      oscillator.stop();
      level.disconnect();
    },
  };
}

/** Live listeners, animation frames and timers of the page, counted by wrapping the DOM methods. */
export interface Leaks {
  listeners: number;
  animationFrames: number;
  timers: number;
  detail: string[];
}

const liveListeners = new Map<EventTarget, Map<string, Set<unknown>>>();
const liveFrames = new Set<number>();
const liveTimers = new Set<number>();

/** Starts counting; call once before the library is used. */
export function instrument(): void {
  const add = EventTarget.prototype.addEventListener;
  const remove = EventTarget.prototype.removeEventListener;
  EventTarget.prototype.addEventListener = function (type, listener, options) {
    if (listener) {
      const byType = liveListeners.get(this) ?? new Map<string, Set<unknown>>();
      liveListeners.set(this, byType);
      const set = byType.get(type) ?? new Set();
      byType.set(type, set);
      set.add(listener);
    }
    return add.call(this, type, listener, options);
  };
  EventTarget.prototype.removeEventListener = function (type, listener, options) {
    liveListeners.get(this)?.get(type)?.delete(listener);
    return remove.call(this, type, listener, options);
  };
  const request = window.requestAnimationFrame.bind(window);
  const cancel = window.cancelAnimationFrame.bind(window);
  window.requestAnimationFrame = (callback) => {
    const handle = request((time) => {
      liveFrames.delete(handle);
      callback(time);
    });
    liveFrames.add(handle);
    return handle;
  };
  window.cancelAnimationFrame = (handle) => {
    liveFrames.delete(handle);
    cancel(handle);
  };
  const setTimer = window.setTimeout.bind(window);
  const clearTimer = window.clearTimeout.bind(window);
  window.setTimeout = ((callback: () => void, delay?: number) => {
    const handle = setTimer(() => {
      liveTimers.delete(handle);
      callback();
    }, delay);
    liveTimers.add(handle);
    return handle;
  }) as typeof window.setTimeout;
  window.clearTimeout = ((handle?: number) => {
    if (handle !== undefined) liveTimers.delete(handle);
    clearTimer(handle);
  }) as typeof window.clearTimeout;
  const setRepeat = window.setInterval.bind(window);
  window.setInterval = ((callback: () => void, delay?: number) => {
    const handle = setRepeat(callback, delay);
    liveTimers.add(handle);
    return handle;
  }) as typeof window.setInterval;
  const clearRepeat = window.clearInterval.bind(window);
  window.clearInterval = ((handle?: number) => {
    if (handle !== undefined) liveTimers.delete(handle);
    clearRepeat(handle);
  }) as typeof window.clearInterval;
}

/** What is live now (listeners per target type and event, rAF handles, timers). */
export function leaks(): Leaks {
  let listeners = 0;
  const detail: string[] = [];
  for (const [target, byType] of liveListeners) {
    for (const [type, set] of byType) {
      if (set.size > 0) {
        listeners += set.size;
        detail.push(`${target.constructor.name}:${type}×${set.size}`);
      }
    }
  }
  return { listeners, animationFrames: liveFrames.size, timers: liveTimers.size, detail };
}

declare global {
  interface Window {
    LipSync: typeof LipSync;
    T: typeof import('./page.js');
  }
}

/** Opens the microphone chosen by its deviceId from the device list and reports which device was opened. */
export async function chosenMicrophoneRun() {
  const context = realtimeContext();
  await context.resume();
  const node = await LipSync.createLipSync(context);
  const devices = await LipSync.listMicrophones();
  const wanted = devices[devices.length - 1] as LipSync.MicrophoneInfo;
  const microphone = await LipSync.connectMicrophone(node, { deviceId: wanted.deviceId });
  const opened = microphone.track.getSettings().deviceId;
  const frames = await collect(node, 300);
  await node.dispose();
  await context.close();
  return { wanted: wanted.deviceId, opened, devices: devices.length, frames: frames.length };
}

/** Runs the fake microphone and the same file as a buffer source side by side for `ms`. */
export async function microphoneAndFile(fileUrl: string, ms: number, microphoneLabel?: string) {
  const context = realtimeContext(48000);
  await context.resume();
  const micNode = await LipSync.createLipSync(context);
  const fileNode = await LipSync.createLipSync(context);
  const heardNode = await LipSync.createLipSync(context);
  let deviceId: string | undefined;
  if (microphoneLabel !== undefined) {
    // Labels are listed only once the page may use a microphone: ask once, then pick the device by its label.
    const probe = await navigator.mediaDevices.getUserMedia({ audio: true });
    for (const track of probe.getTracks()) track.stop();
    const labels = await LipSync.listMicrophones();
    deviceId = labels.find((device) => device.label === microphoneLabel)?.deviceId;
    if (deviceId === undefined) {
      throw new Error(
        `no microphone labelled ${microphoneLabel} in ${labels.map((device) => device.label).join(', ')}`,
      );
    }
  }
  const microphone = await LipSync.connectMicrophone(micNode, deviceId === undefined ? {} : { deviceId });
  const buffer = await loadBuffer(context, fileUrl);
  LipSync.playAudioBuffer(fileNode, buffer, { output: false, loop: true });
  const heard = LipSync.playAudioBuffer(heardNode, buffer, { loop: true, leadMs: 30 });
  heard.output.disconnect(heardNode.input);
  heard.volume = 0.5;
  // Chromium's fake capture device drops audio while it starts; let it settle before comparing.
  await sleep(1000);
  const [mic, file] = await Promise.all([collect(micNode, ms), collect(fileNode, ms)]);
  const settings = microphone.track.getSettings();
  const devices = await LipSync.listMicrophones();
  const result = {
    mic,
    file,
    settings: {
      echoCancellation: settings.echoCancellation,
      noiseSuppression: settings.noiseSuppression,
      autoGainControl: settings.autoGainControl,
    },
    devices: devices.length,
    deviceLabelled: devices.some((device) => device.label !== ''),
    microphoneLabel: microphone.track.label,
    leadSeconds: heard.leadNode?.delayTime.value ?? null,
    heardGain: heard.volumeNode?.gain.value ?? null,
    sampleRate: context.sampleRate,
  };
  await Promise.all([micNode.dispose(), fileNode.dispose(), heardNode.dispose()]);
  await context.close();
  return result;
}

/** Summary of a live run, as plain data. */
export interface RunSummary {
  frames: number;
  maxMouthOpen: number;
  maxKiss: number;
  errors: { code: string; message: string }[];
  states: string[];
  backend: string;
  transport: string | null;
  hops: number[];
}

function summarise(
  node: LipSyncNode,
  frames: PlainFrame[],
  errors: RunSummary['errors'],
  states: string[],
): RunSummary {
  const hops: number[] = [];
  for (let i = 1; i < frames.length; i++)
    hops.push((frames[i] as PlainFrame).time - (frames[i - 1] as PlainFrame).time);
  return {
    frames: frames.length,
    maxMouthOpen: Math.max(0, ...frames.map((frame) => frame.mouthOpen)),
    maxKiss: Math.max(0, ...frames.map((frame) => frame.kiss)),
    errors,
    states,
    backend: node.backend,
    transport: node.transport,
    hops,
  };
}

/** Records a node's errors and states from creation on. */
function recorder() {
  const errors: RunSummary['errors'] = [];
  const states: string[] = [];
  return {
    errors,
    states,
    listeners: {
      error: (error: LipSync.LipSyncWebError) => errors.push({ code: error.code, message: error.message }),
      state: (state: LipSync.LipSyncState) => states.push(state),
    },
  };
}

/** Plays an `<audio>` element (muted, at volume 0, or cross-origin) into a node for `ms`. */
export async function mediaElementRun(
  url: string,
  setup: { muted?: boolean; volume?: number; crossOrigin?: 'anonymous' },
  ms: number,
): Promise<RunSummary & { tap: string; elementPlaying: boolean }> {
  const context = realtimeContext();
  await context.resume();
  const record = recorder();
  const node = await LipSync.createLipSync(context, { silenceTimeout: 0.5, listeners: record.listeners });
  const element = document.createElement('audio');
  if (setup.crossOrigin) element.crossOrigin = setup.crossOrigin;
  element.loop = true;
  element.src = url;
  element.muted = setup.muted ?? false;
  element.volume = setup.volume ?? 1;
  document.body.append(element);
  const source = LipSync.connectMediaElement(node, element, { leadMs: 40 });
  await element.play();
  const frames = await collect(node, ms);
  const result = {
    ...summarise(node, frames, record.errors, record.states),
    tap: source.tap,
    elementPlaying: !element.paused,
  };
  element.pause();
  await node.dispose();
  element.remove();
  await context.close();
  return result;
}

/** How a {@link streamEndRun} ends its track. */
export type EndBy = 'stop' | 'event';

/**
 * Feeds a vowel through a MediaStream (or the fake microphone) into a node, then ends the
 * track and reports what the node did.
 */
export async function streamEndRun(input: 'stream' | 'microphone', endBy: EndBy) {
  const context = realtimeContext();
  await context.resume();
  const record = recorder();
  const node = await LipSync.createLipSync(context, { preset: 'paper', listeners: record.listeners });
  let track: MediaStreamTrack;
  let stopVowel = () => undefined as void;
  if (input === 'stream') {
    const destination = context.createMediaStreamDestination();
    const source = vowel(context);
    source.output.connect(destination);
    stopVowel = source.stop;
    track = LipSync.connectMediaStream(node, destination.stream).track;
  } else {
    track = (await LipSync.connectMicrophone(node)).track;
  }
  const before = await collect(node, 600);
  const frames: PlainFrame[] = [];
  node.on('frame', (frame) => frames.push(plain(frame)));
  if (endBy === 'stop') track.stop();
  else track.dispatchEvent(new Event('ended'));
  await sleep(300);
  const afterEnd = frames.length;
  await sleep(400);
  const result = {
    before: summarise(node, before, [], []),
    errors: record.errors,
    states: record.states,
    state: node.state,
    framesAfterEndSettled: frames.length - afterEnd,
    weights: { ...node.weights },
  };
  stopVowel();
  await node.dispose();
  await context.close();
  return result;
}

/**
 * A track that really ends: an element playing `url` to its end, captured with `captureStream()` and connected with
 * `connectMediaStream` (the track's `ended` event is the browser's own, not a dispatched one).
 */
export async function capturedStreamEndRun(url: string) {
  const context = realtimeContext();
  await context.resume();
  const record = recorder();
  const node = await LipSync.createLipSync(context, { listeners: record.listeners });
  const element = document.createElement('audio');
  element.src = url;
  document.body.append(element);
  const ended = new Promise<void>((resolve) => element.addEventListener('ended', () => resolve(), { once: true }));
  await element.play();
  const stream = (element as HTMLMediaElement & { captureStream(): MediaStream }).captureStream();
  // Chromium adds the captured track a moment after play() (an addtrack event); Firefox has it at once.
  const start = performance.now();
  while (stream.getAudioTracks().length === 0 && performance.now() - start < 3000) await sleep(10);
  const track = LipSync.connectMediaStream(node, stream).track;
  const frames: PlainFrame[] = [];
  node.on('frame', (frame) => frames.push(plain(frame)));
  await Promise.race([ended, sleep(10_000)]);
  await sleep(500);
  const result = {
    elementEnded: element.ended,
    trackState: track.readyState,
    maxMouthOpen: Math.max(0, ...frames.map((frame) => frame.mouthOpen)),
    errors: record.errors,
    states: record.states,
    state: node.state,
    weights: { ...node.weights },
  };
  element.remove();
  await node.dispose();
  await context.close();
  return result;
}

/** A vowel through the application's own AnalyserNode, connected as a source. */
export async function analyserSourceRun(ms: number) {
  const context = realtimeContext();
  await context.resume();
  const node = await LipSync.createLipSync(context, { preset: 'paper' });
  const analyser = context.createAnalyser();
  analyser.fftSize = 4096;
  analyser.smoothingTimeConstant = 0.1;
  const source = vowel(context);
  source.output.connect(analyser);
  LipSync.connectAnalyserNode(node, analyser);
  const frames = await collect(node, ms);
  const result = {
    ...summarise(node, frames, [], []),
    fftSize: analyser.fftSize,
    smoothing: analyser.smoothingTimeConstant,
  };
  source.stop();
  await node.dispose();
  await context.close();
  return result;
}

/** A vowel into a node with the given options for `ms`. */
export async function vowelRun(options: CreateLipSyncOptions, ms: number) {
  const context = realtimeContext();
  await context.resume();
  const record = recorder();
  // The synthetic vowel is a steady tone: the paper rules respond to it, the default model's speech gate rightly does not.
  const node = await LipSync.createLipSync(context, { preset: 'paper', ...options, listeners: record.listeners });
  const source = vowel(context);
  LipSync.connectNode(node, source.output);
  const frames = await collect(node, ms);
  const weightsAtEnd = { ...node.weights };
  const result = {
    ...summarise(node, frames, record.errors, record.states),
    weightsAtEnd,
    hopSize: node.options.hopSize,
  };
  source.stop();
  await node.dispose();
  await context.close();
  return result;
}

/** Live option changes on a running node: δ down, a preset switch, an invalid value. */
export async function liveOptionsRun() {
  const context = realtimeContext();
  await context.resume();
  const node = await LipSync.createLipSync(context, { preset: 'paper' });
  const source = vowel(context);
  LipSync.connectNode(node, source.output);
  const normal = await collect(node, 400);
  node.setOptions({ sensitivity: -1 });
  await sleep(150);
  const muted = await collect(node, 300);
  node.setOptions({ preset: 'paper-male' });
  const afterPreset = {
    preset: node.options.preset,
    hopSize: node.options.hopSize,
    vocalTract: node.options.vocalTract,
  };
  await sleep(150);
  const restored = await collect(node, 300);
  let invalid = '';
  try {
    node.setOptions({ smoothing: 2 });
  } catch (error) {
    invalid = (error as Error).message;
  }
  const result = {
    normal: summarise(node, normal, [], []),
    muted: summarise(node, muted, [], []),
    restored: summarise(node, restored, [], []),
    afterPreset,
    invalid,
    smoothingAfterInvalid: node.options.smoothing,
  };
  source.stop();
  await node.dispose();
  await context.close();
  return result;
}

/** Creation with a worklet URL that does not load, with and without fallback. */
export async function fallbackRun() {
  const context = realtimeContext();
  await context.resume();
  const node = await LipSync.createLipSync(context, { workletUrl: '/missing-worklet.js' });
  const source = vowel(context);
  LipSync.connectNode(node, source.output);
  const frames = await collect(node, 400);
  const fellBack = {
    backend: node.backend,
    code: node.lastError?.code,
    message: node.lastError?.message,
    frames: frames.length,
    preset: node.options.preset,
  };
  let strict = '';
  try {
    await LipSync.createLipSync(context, { workletUrl: '/missing-worklet.js', fallback: false });
  } catch (error) {
    strict = (error as LipSync.LipSyncWebError).code;
  }
  let analyserDefault = '';
  try {
    await LipSync.createLipSync(context, { backend: 'analyser', preset: 'default' });
  } catch (error) {
    analyserDefault = `${(error as LipSync.LipSyncWebError).code}: ${(error as Error).message}`;
  }
  const analyser = await LipSync.createLipSync(context, { backend: 'analyser' });
  const analyserPreset = analyser.options.preset;
  await analyser.dispose();
  source.stop();
  await node.dispose();
  await context.close();
  return { fellBack, strict, analyserDefault, analyserPreset, fellBackPreset: fellBack.preset };
}

/** What {@link startAutoplayScenario} saw before any gesture. */
export interface AutoplayBefore {
  contextState: string;
  nodeState: string;
  code: string | undefined;
  message: string | undefined;
  blockedByAutoplay: boolean;
  frames: number;
}

/**
 * Runs at page load, with no user gesture: creates a context and a node fed by a vowel, and
 * arms `resumeOnUserGesture`. Results land in `window.autoplay`.
 */
export async function startAutoplayScenario(): Promise<void> {
  const context = new AudioContext({ sampleRate: 48000 });
  const record = recorder();
  const node = await LipSync.createLipSync(context, { preset: 'paper', listeners: record.listeners });
  const source = vowel(context);
  LipSync.connectNode(node, source.output);
  const frames: PlainFrame[] = [];
  node.on('frame', (frame) => frames.push(plain(frame)));
  await sleep(300);
  const status = LipSync.describeAutoplay(context);
  const before: AutoplayBefore = {
    contextState: context.state,
    nodeState: node.state,
    code: node.lastError?.code,
    message: node.lastError?.message,
    blockedByAutoplay: status.blockedByAutoplay,
    frames: frames.length,
  };
  const state = {
    before,
    resumed: false,
    after: null as null | {
      contextState: string;
      nodeState: string;
      frames: number;
      maxMouthOpen: number;
      states: string[];
    },
  };
  (window as unknown as { autoplay: typeof state }).autoplay = state;
  // Tell the test without it polling the page: DevTools evaluations count as user activation in Chromium.
  console.log('autoplay-before-ready');
  await LipSync.resumeOnUserGesture(context).resumed;
  state.resumed = true;
  const start = frames.length;
  await sleep(500);
  const after = frames.slice(start);
  state.after = {
    contextState: context.state,
    nodeState: node.state,
    frames: after.length,
    maxMouthOpen: Math.max(0, ...after.map((frame) => frame.mouthOpen)),
    states: record.states,
  };
}

/** What an insecure page (plain http, not localhost) gets. */
export async function insecureRun() {
  const context = realtimeContext();
  const node = await LipSync.createLipSync(context);
  let microphone = '';
  try {
    await LipSync.connectMicrophone(node);
  } catch (error) {
    microphone = (error as LipSync.LipSyncWebError).code + ': ' + (error as Error).message;
  }
  const result = {
    secure: isSecureContext,
    hasWorklet: 'audioWorklet' in context,
    backend: node.backend,
    code: node.lastError?.code,
    message: node.lastError?.message,
    microphone,
  };
  await node.dispose();
  await context.close();
  return result;
}

/** Tries to open the microphone (optionally a given device) and returns the error code and message. */
export async function microphoneErrorRun(deviceId?: string) {
  const context = realtimeContext();
  const node = await LipSync.createLipSync(context);
  try {
    await LipSync.connectMicrophone(node, deviceId === undefined ? {} : { deviceId });
    return { code: 'none', message: '' };
  } catch (error) {
    return { code: (error as LipSync.LipSyncWebError).code, message: (error as Error).message };
  } finally {
    await node.dispose();
    await context.close();
  }
}

/**
 * Builds a node with every kind of source and listener, disposes it, and reports what was
 * live before, during and after.
 */
export async function disposeRun(backend: LipSync.LipSyncBackend, fileUrl: string) {
  const context = realtimeContext();
  await context.resume();
  const baseline = leaks();
  const node = await LipSync.createLipSync(context, { backend });
  const tone = vowel(context);
  LipSync.connectNode(node, tone.output);
  const buffer = await loadBuffer(context, fileUrl);
  LipSync.playAudioBuffer(node, buffer, { loop: true, output: false });
  const destination = context.createMediaStreamDestination();
  tone.output.connect(destination);
  const stream = LipSync.connectMediaStream(node, destination.stream);
  const microphone = await LipSync.connectMicrophone(node);
  const element = document.createElement('audio');
  element.src = fileUrl;
  element.loop = true;
  element.muted = true;
  LipSync.connectMediaElement(node, element, { output: false });
  await element.play();
  let frames = 0;
  node.on('frame', () => frames++);
  node.on('state', () => undefined);
  node.on('error', () => undefined);
  await sleep(400);
  const during = leaks();
  const framesDuring = frames;
  await node.dispose();
  const framesAtDispose = frames;
  await sleep(300);
  const after = leaks();
  const result = {
    baseline,
    during,
    after,
    framesDuring,
    framesAfterDispose: frames - framesAtDispose,
    state: node.state,
    worklet: node.workletNode !== null,
    analyser: node.analyserNode !== null,
    microphoneTrack: microphone.track.readyState,
    streamTrack: stream.track.readyState,
    onAfterDispose: typeof node.on('frame', () => undefined),
  };
  element.pause();
  tone.stop();
  await context.close();
  return result;
}

/** Creates, runs until the first frame, and disposes a node `count` times in one context. */
export async function createDisposeCycles(count: number, backend: LipSync.LipSyncBackend) {
  const shared = window as unknown as { cycleContext?: AudioContext; cycleTone?: { output: AudioNode } };
  if (!shared.cycleContext) {
    shared.cycleContext = realtimeContext();
    shared.cycleTone = vowel(shared.cycleContext);
  }
  const context = shared.cycleContext;
  await context.resume();
  let framesSeen = 0;
  for (let i = 0; i < count; i++) {
    const node = await LipSync.createLipSync(context, { backend });
    LipSync.connectNode(node, (shared.cycleTone as { output: AudioNode }).output);
    await new Promise<void>((resolve) => {
      const off = node.on('frame', () => {
        off();
        resolve();
      });
    });
    framesSeen++;
    await node.dispose();
  }
  return framesSeen;
}

/** Disposes a node while its context is suspended; reports whether dispose() settled within 2 s. */
export async function disposeWhileSuspended(): Promise<string> {
  const context = realtimeContext();
  await context.suspend();
  const node = await LipSync.createLipSync(context);
  const outcome = await Promise.race([node.dispose().then(() => 'resolved'), sleep(2000).then(() => 'timeout')]);
  await context.close();
  return outcome;
}

/** Errors and `cleared` events as plain data, recorded by listeners attached the way the README attaches them. */
interface HeardEvents {
  errors: { code: string; message: string }[];
  cleared: string[];
}

function listenAsReadme(node: LipSyncNode): HeardEvents {
  const heard: HeardEvents = { errors: [], cleared: [] };
  node.on('error', (error) => heard.errors.push({ code: error.code, message: error.message }));
  node.on('cleared', (error) => heard.cleared.push(error.code));
  return heard;
}

/**
 * The README flow with a worklet that does not load: `await createLipSync()` first, `on('error')` after it.
 * With `listen` false nobody listens, and the fallback must still reach the console.
 */
export async function readmeFallbackRun(listen: boolean) {
  const context = realtimeContext();
  await context.resume();
  const node = await LipSync.createLipSync(context, { workletUrl: '/missing-worklet.js' });
  const heard = listen ? listenAsReadme(node) : null;
  await sleep(100);
  const result = {
    heard,
    backend: node.backend,
    preset: node.options.preset,
    lastError: node.lastError ? { code: node.lastError.code, message: node.lastError.message } : null,
  };
  await node.dispose();
  await context.close();
  return result;
}

/**
 * The README flow: a node created, nothing attached for longer than `silenceTimeout` (the user has not clicked
 * Start yet), then a media element whose track is `leadingZeros` s of exact zeros before speech.
 */
export async function silenceBeforeAndAfterSourceRun(url: string) {
  const context = realtimeContext();
  await context.resume();
  const node = await LipSync.createLipSync(context, { silenceTimeout: 0.5 });
  const heard = listenAsReadme(node);
  await sleep(1200);
  const beforeSource = { errors: heard.errors.length, lastError: node.lastError?.code ?? null };
  const element = document.createElement('audio');
  element.src = url;
  document.body.append(element);
  LipSync.connectMediaElement(node, element, { output: false });
  await element.play();
  let mouthAfterCleared = 0;
  const off = node.on('frame', (frame) => {
    if (heard.cleared.length > 0) mouthAfterCleared = Math.max(mouthAfterCleared, frame.mouthOpen);
  });
  await sleep(2600);
  off();
  const result = {
    beforeSource,
    heard,
    lastError: node.lastError?.code ?? null,
    mouthAfterCleared,
    elementTime: element.currentTime,
  };
  element.pause();
  element.remove();
  await node.dispose();
  await context.close();
  return result;
}

/** React StrictMode's first mount: the effect creates a node and its cleanup closes the context before it resolves. */
export async function closedDuringCreateRun() {
  const context = realtimeContext();
  const creating = LipSync.createLipSync(context);
  await context.close();
  try {
    const node = await creating;
    return { resolved: true, code: null as string | null, state: node.state };
  } catch (error) {
    return { resolved: false, code: (error as LipSync.LipSyncWebError).code, state: null };
  }
}
