// The demo page: audio from a microphone, the bundled speech sample, a file or a URL goes into the
// live web node (lipsync-live/web), which analyses it in an AudioWorklet (or, on request, through
// the paper's AnalyserNode path); its weights drive the built-in head (or a dropped avatar) through
// the three.js appliers.
import { Box3, Color, PerspectiveCamera, Scene, Timer, Vector3, WebGLRenderer, type Object3D } from 'three';
import { GLTFLoader } from 'three/examples/jsm/loaders/GLTFLoader.js';
import { LipSyncError, PRESETS, PRESET_NAMES, VOWEL_NAMES, type PresetName } from '../src/core/index.js';
import { DEFAULT_MODEL_TUNING } from '../src/core/default-model.js';
import {
  DEFAULT_VISUAL_LEAD_MS,
  LipSyncWebError,
  connectMicrophone,
  createLipSync,
  createPcmStream,
  listMicrophones,
  playAudioBuffer,
  playUrl,
  resumeOnUserGesture,
  type BufferSource,
  type LipSyncBackend,
  type LipSyncNode,
  type LipSyncSource,
  type PcmStream,
  type WebErrorCode,
  type WebLipSyncFrame,
} from '../src/web/index.js';
import {
  createApplier,
  createHead,
  createHeadLights,
  HEAD_VOWEL_RIG,
  type LipSyncApplier,
  type LipSyncHead,
} from '../src/three/index.js';
// Vite bundles the processor self-contained (fft.js included) and serves it from the page's origin,
// in the dev server and in the static build alike.
import workletUrl from '../src/web/lipsync.worklet.ts?worker&url';

/** The badge of the built-in head: the paper's three targets and the five vowel targets (HEAD_VOWEL_RIG). */
const BUILT_IN_RIG_LABEL = 'built-in head · rig paper + vowels aa ih ou ee oh';
const TIMELINE_SECONDS = 6;
const TIMELINE_POINTS = 360;
const SPECTRUM_MAX_HZ = 8000;

function element<T extends HTMLElement>(id: string): T {
  const found = document.getElementById(id);
  if (!found) throw new Error(`lipsync-live demo: missing #${id}`);
  return found as T;
}

// ---- State -------------------------------------------------------------------------------
// Every variable the page's functions read is declared here, before any of them can run: the sections below
// build the scene and the controls and attach listeners, and only the Start section at the end calls code that
// reads this state, once everything is initialised.
// (A `let` read before its line throws in the dev server, which runs this module as written, while the
// production build rewrites top-level `let` to `var` and hid the fault; the lint rule below keeps the order.)
/* eslint @typescript-eslint/no-use-before-define: ["error", { "functions": false, "classes": true, "variables": true }] */

/** What is playing, so that a backend switch can reconnect it to the new node. */
type Current =
  | { kind: 'microphone'; source: LipSyncSource }
  | { kind: 'buffer'; source: BufferSource; label: string; startedAt: number; offset: number }
  | { kind: 'stream'; source: PcmStream; socket: WebSocket };

let context: AudioContext | null = null;
let lipsync: LipSyncNode | null = null;
let current: Current | null = null;
let level: AnalyserNode | null = null;
const levelSamples = new Float32Array(2048);
let levelSum = 0;
let levelCount = 0;
/** Context time minus the frame's audio end time when the frame reached the page, in s (worklet backend). */
let frameDelay = 0;
let creating: Promise<LipSyncNode> | null = null;

/** Sums of the weights over the frames since the last reset, for the browser tests' hook. */
const totals = { kiss: 0, lipsClosed: 0, mouthOpen: 0, frames: 0, maxMouthOpen: 0 };
/** The lowest and highest `mouthOpen` influence the head showed in rendered frames since the last reset. */
const shown = { min: Infinity, max: -Infinity };

/** The γ last shown while it is estimated, to touch the page only when it moves. */
let shownEstimate = '';

const timeline = new Float32Array(TIMELINE_POINTS * 3);
let timelineHead = 0;
let lastTimelineTime = -1;

// ---- Scene -------------------------------------------------------------------------------

const canvas = element<HTMLCanvasElement>('scene');
/**
 * The renderer, or null where the browser has no WebGL (switched off, or a GPU or driver it refuses): the page
 * then analyses, plots and moves the head's influences without drawing it, and says so.
 */
const renderer = createRenderer();
renderer?.setPixelRatio(Math.min(2, window.devicePixelRatio));
const scene = new Scene();
scene.background = new Color('#e9e4dc');
scene.add(createHeadLights());
const camera = new PerspectiveCamera(22, 1, 0.05, 100);

const head: LipSyncHead = createHead({ detail: 0.75 });
let model: Object3D = head.root;
let applier: LipSyncApplier = createApplier(head.root, { rig: HEAD_VOWEL_RIG });
let vrmUpdate: ((delta: number) => void) | null = null;
scene.add(head.root);

function createRenderer(): WebGLRenderer | null {
  try {
    return new WebGLRenderer({ canvas, antialias: true });
  } catch {
    return null;
  }
}

/** The built-in head's portrait framing, as in the Fig. 2 images, widened on narrow screens. */
function frameHead(): void {
  const distance = 7.4 * Math.max(1, 0.85 / camera.aspect);
  camera.position.set(0, -0.05, distance);
  camera.lookAt(0, -0.12, 0);
}

/** Puts the camera in front of `object`, filling `fill` of the view height with it. */
function frameObject(object: Object3D, fill: number): void {
  const box = new Box3().setFromObject(object);
  const size = box.getSize(new Vector3());
  const centre = box.getCenter(new Vector3());
  const distance = size.y / fill / (2 * Math.tan((camera.fov * Math.PI) / 360));
  camera.position.set(centre.x, centre.y, centre.z + size.z / 2 + distance);
  camera.lookAt(centre);
}

function resize(): void {
  const { clientWidth, clientHeight } = canvas;
  if (canvas.width !== clientWidth || canvas.height !== clientHeight) {
    renderer?.setSize(clientWidth, clientHeight, false);
    camera.aspect = clientWidth / Math.max(1, clientHeight);
    camera.updateProjectionMatrix();
    if (model === head.root) frameHead();
  }
}

// ---- Parameters --------------------------------------------------------------------------

const presetSelect = element<HTMLSelectElement>('preset');
for (const name of PRESET_NAMES) presetSelect.add(new Option(name, name));
const backendSelect = element<HTMLSelectElement>('backend');
const leadCheck = element<HTMLInputElement>('lead');
const leadInput = element<HTMLInputElement>('lead-ms');
leadInput.value = String(DEFAULT_VISUAL_LEAD_MS);
const sliders = {
  sensitivity: element<HTMLInputElement>('sensitivity'),
  smoothing: element<HTMLInputElement>('smoothing'),
  vocalTract: element<HTMLInputElement>('vocalTract'),
};
const vocalTractAuto = element<HTMLInputElement>('vocalTract-auto');

/** Whether γ is estimated: the box is ticked and the preset's model is the one that can estimate it. */
function gammaIsAuto(): boolean {
  return vocalTractAuto.checked && PRESETS[presetSelect.value as PresetName].model === 'default';
}
/** The γ in use: the live estimate (the frame's `features.vocalTract`) when automatic, else the slider's. */
function gammaInUse(): number {
  if (!gammaIsAuto()) return Number(sliders.vocalTract.value);
  const estimate = lipsync?.weights.features?.vocalTract;
  return typeof estimate === 'number' && Number.isFinite(estimate) ? estimate : 1;
}

function showPreset(name: PresetName): void {
  const preset = PRESETS[name];
  sliders.sensitivity.value = String(preset.sensitivity);
  sliders.smoothing.value = String(preset.smoothing);
  const auto = preset.vocalTract === 'auto';
  vocalTractAuto.checked = auto;
  vocalTractAuto.disabled = preset.model !== 'default';
  sliders.vocalTract.value = auto ? '1' : String(preset.vocalTract);
  sliders.vocalTract.disabled = auto;
  showSliderValues();
}
function showSliderValues(): void {
  const preset = PRESETS[presetSelect.value as PresetName];
  element('sensitivity-value').textContent =
    `${Number(sliders.sensitivity.value).toFixed(2)} (dimensionless; preset ${preset.sensitivity})`;
  element('smoothing-value').textContent =
    `${Number(sliders.smoothing.value).toFixed(2)} per analysis frame (preset ${preset.smoothing})`;
  shownEstimate = gammaIsAuto() ? gammaInUse().toFixed(2) : '';
  element('vocalTract-value').textContent = gammaIsAuto()
    ? `${shownEstimate} × band edges, estimated from the voice (preset ${preset.vocalTract})`
    : `${Number(sliders.vocalTract.value).toFixed(2)} × band edges (preset ${preset.vocalTract})`;
}
function currentOptions() {
  return {
    preset: presetSelect.value as PresetName,
    sensitivity: Number(sliders.sensitivity.value),
    smoothing: Number(sliders.smoothing.value),
    vocalTract: gammaIsAuto() ? ('auto' as const) : Number(sliders.vocalTract.value),
  };
}
/** The visual lead for playback in ms: the chosen value while the toggle is on, else none. */
function leadMs(): number {
  const value = Number(leadInput.value);
  return leadCheck.checked && Number.isFinite(value) ? Math.min(1000, Math.max(0, value)) : 0;
}

/** The analyser backend computes only the paper's spectrum, so it offers only presets of the paper model. */
function restrictPresets(backend: LipSyncBackend): void {
  for (const option of presetSelect.options) {
    option.disabled = backend === 'analyser' && PRESETS[option.value as PresetName].model !== 'paper';
  }
  if (presetSelect.selectedOptions[0]?.disabled) {
    presetSelect.value = 'paper';
    showPreset('paper');
  }
}

presetSelect.addEventListener('change', () => {
  showPreset(presetSelect.value as PresetName);
  applyOptions();
});
for (const slider of Object.values(sliders))
  slider.addEventListener('input', () => (showSliderValues(), applyOptions()));
vocalTractAuto.addEventListener('change', () => {
  sliders.vocalTract.disabled = gammaIsAuto();
  showSliderValues();
  applyOptions();
});

function applyOptions(): void {
  if (!lipsync) return;
  try {
    lipsync.setOptions(currentOptions());
  } catch (error) {
    reportError(error);
  }
}

/** The band edges a preset's model analyses, in Hz at γ = 1 (the default model has bands of its own). */
function bandEdgesOf(name: PresetName): readonly number[] {
  if (PRESETS[name].model !== 'default') return PRESETS[name].bandEdges;
  const { openBand, lowBand, highBand, fricativeBand } = DEFAULT_MODEL_TUNING;
  return [...new Set([...openBand, ...lowBand, ...highBand, ...fricativeBand])].sort((a, b) => a - b);
}

// ---- Errors ------------------------------------------------------------------------------

/** What each of the web node's error codes means for the person at the page, and what to do. */
const ERROR_ADVICE: Record<WebErrorCode, string> = {
  'insecure-context': 'This page is not a secure context: open it over https or from localhost.',
  'permission-denied': 'The microphone is blocked: allow it in the address bar, then press Use microphone again.',
  'no-input-device': 'No microphone found: connect one or pick another in the list.',
  'device-in-use': 'The microphone is busy: close the other application that uses it.',
  'track-ended': 'The input ended (device unplugged or stopped): choose a source again.',
  'context-suspended': 'The browser paused audio until you interact: click or press a key anywhere.',
  'context-closed': 'The audio context closed: reload the page.',
  'worklet-unavailable': 'AudioWorklet is unavailable: running the paper analyser backend instead.',
  'silent-input': 'The input is digital silence.',
  'not-supported': 'This browser cannot do that.',
  'load-failed': 'The audio could not be loaded.',
  'bad-chunk': 'The stream sent something that is not PCM audio.',
  'stream-ended': 'The stream had already ended: start it again.',
  disposed: 'The lip-sync node was disposed: start again.',
};

const status = element<HTMLParagraphElement>('status');
function report(message: string, isError = false): void {
  status.textContent = message;
  status.classList.toggle('error', isError);
}
function reportError(error: unknown): void {
  if (error instanceof LipSyncWebError) {
    report(`${ERROR_ADVICE[error.code]} [${error.code}] ${error.message}`, true);
    return;
  }
  const text = error instanceof Error ? error.message : String(error);
  report(text.startsWith('lipsync-live') ? text : `lipsync-live: ${text}`, true);
}

// ---- Audio -------------------------------------------------------------------------------

function onFrame(frame: WebLipSyncFrame): void {
  if (!current || !context) return;
  frameDelay = context.currentTime - frame.contextTime;
  totals.kiss += frame.kiss;
  totals.lipsClosed += frame.lipsClosed;
  totals.mouthOpen += frame.mouthOpen;
  totals.maxMouthOpen = Math.max(totals.maxMouthOpen, frame.mouthOpen);
  totals.frames++;
  pushTimeline(frame.time, frame.kiss, frame.lipsClosed, frame.mouthOpen);
}

/** The node for the chosen backend, created (with its context) on the first source and after a backend switch. */
async function node(): Promise<LipSyncNode> {
  if (!context) {
    context = new AudioContext({ latencyHint: 'interactive' });
    level = context.createAnalyser();
    level.fftSize = levelSamples.length;
  }
  if (context.state !== 'running') await context.resume();
  if (lipsync) return lipsync;
  creating ??= createNode(context, level as AnalyserNode).finally(() => (creating = null));
  return creating;
}

async function createNode(ctx: AudioContext, levelMeter: AnalyserNode): Promise<LipSyncNode> {
  const created = await createLipSync(ctx, {
    ...currentOptions(),
    backend: backendSelect.value as LipSyncBackend,
    workletUrl,
    includeSpectrum: true,
    includeEnergies: true,
    listeners: {
      frame: onFrame,
      error: (error) => {
        // Silence after Stop is what was asked for, not a fault.
        if (error.code === 'silent-input' && !current) return;
        if (error.code === 'context-suspended') resumeOnUserGesture(ctx);
        // The node has already let go of an ended source and rests the mouth.
        if (error.code === 'track-ended') current = null;
        reportError(error);
      },
      state: () => showBackend(),
    },
  });
  created.input.connect(levelMeter);
  lipsync = created;
  lastTimelineTime = -1;
  showBackend();
  return created;
}

function showBackend(): void {
  if (!lipsync) return;
  backendSelect.value = lipsync.backend;
  restrictPresets(lipsync.backend);
  element('backend-readout').textContent =
    lipsync.backend === 'worklet'
      ? `AudioWorklet, hop ${lipsync.options.hopSize} samples, frames by ${lipsync.transport === 'shared' ? 'shared memory' : 'message'} · ${lipsync.state}`
      : `AnalyserNode read per display frame · ${lipsync.state}`;
}

function stop(): void {
  const playing = current;
  current = null;
  if (playing?.kind === 'stream') playing.socket.close();
  playing?.source.dispose();
  // With no audio there is nothing to say: the mouth rests.
  lipsync?.reset();
}

async function useMicrophone(): Promise<void> {
  stop();
  const target = await node();
  const deviceId = element<HTMLSelectElement>('device').value;
  const microphone = await connectMicrophone(target, deviceId ? { deviceId } : {});
  current = { kind: 'microphone', source: microphone };
  await listDevices();
  report(`Listening to ${microphone.track.label || 'the microphone'}.`);
}

async function listDevices(): Promise<void> {
  const select = element<HTMLSelectElement>('device');
  const chosen = select.value;
  select.length = 1;
  for (const device of await listMicrophones())
    select.add(new Option(device.label || device.deviceId, device.deviceId));
  select.value = chosen;
}

/** Plays `buffer` from `offset` seconds into the node and, through the visual lead, to the speakers. */
function playBuffer(target: LipSyncNode, buffer: AudioBuffer, label: string, offset: number): void {
  follow(playAudioBuffer(target, buffer, { offset, leadMs: leadMs() }), label, offset);
}

/** Makes a playing buffer the current source and reports its end. */
function follow(source: BufferSource, label: string, offset: number): void {
  const playing: Current = { kind: 'buffer', source, label, startedAt: source.player.context.currentTime, offset };
  current = playing;
  void source.ended.then(() => {
    if (current !== playing) return;
    current = null;
    report(`Finished ${label}.`);
  });
  const duration = source.player.buffer?.duration ?? 0;
  report(`Playing ${label} (${duration.toFixed(1)} s, sound delayed ${source.leadMs} ms).`);
}

async function playBytes(bytes: ArrayBuffer, label: string): Promise<void> {
  stop();
  const target = await node();
  let buffer: AudioBuffer;
  try {
    buffer = await target.context.decodeAudioData(bytes);
  } catch (error) {
    throw new LipSyncWebError(`${label} is not audio this browser can decode`, 'load-failed', error);
  }
  playBuffer(target, buffer, label, 0);
}

async function playLink(url: string, label = url): Promise<void> {
  stop();
  follow(await playUrl(await node(), url, { leadMs: leadMs() }), label, 0);
}

/**
 * The speech sample as a voice agent would send it: the dev server (vite.config.ts) reads it and sends it over a
 * WebSocket on this page's origin as 24 kHz PCM16 in 40 ms chunks, base64 in JSON events, 20–200 ms late each.
 */
async function useStream(): Promise<void> {
  stop();
  const target = await node();
  const stream = await createPcmStream(target, { sampleRate: 24000, leadMs: leadMs() });
  const socket = new WebSocket(new URL('pcm-stream', location.href.replace(/^http/, 'ws')));
  const playing: Current = { kind: 'stream', source: stream, socket };
  current = playing;
  socket.onmessage = (event: MessageEvent<string>) => {
    const message = JSON.parse(event.data) as { type: string; delta?: string };
    if (message.type === 'audio' && message.delta) stream.pushBase64(message.delta);
    else if (message.type === 'done') stream.end();
  };
  socket.onerror = () => reportError(new LipSyncWebError('the stream WebSocket failed', 'load-failed'));
  stream.on('underrun', ({ playedSeconds }) =>
    report(`Stream starved after ${playedSeconds.toFixed(2)} s: waiting for audio, the mouth at rest.`),
  );
  stream.on('playing', () => report('Streaming the speech sample over a WebSocket (24 kHz PCM16, jittered).'));
  stream.on('interrupted', ({ heardSeconds, droppedSeconds }) =>
    report(`Interrupted after ${heardSeconds.toFixed(2)} s heard; ${droppedSeconds.toFixed(2)} s dropped.`),
  );
  stream.on('ended', () => {
    if (current !== playing) return;
    current = null;
    socket.close();
    if (!status.textContent?.startsWith('Interrupted')) report('Finished the stream.');
  });
  report('Connecting the stream…');
}

/** Barge-in: tells the "agent" to stop sending and silences the stream at once. */
function interruptStream(): void {
  if (current?.kind !== 'stream') return;
  // What the server sent before it heard the cancel is dropped here: the stream takes no audio after end().
  current.socket.onmessage = null;
  if (current.socket.readyState === WebSocket.OPEN) current.socket.send(JSON.stringify({ type: 'cancel' }));
  current.source.interrupt();
  current.source.end();
}

/** Replaces the node with one of the chosen backend and reconnects what was playing, from where it was. */
async function switchBackend(): Promise<void> {
  restrictPresets(backendSelect.value as LipSyncBackend);
  if (!lipsync) return;
  const playing = current;
  let resumeAt = 0;
  if (playing?.kind === 'buffer') {
    resumeAt = playing.offset + (lipsync.context.currentTime - playing.startedAt);
  }
  current = null;
  const old = lipsync;
  lipsync = null;
  await old.dispose();
  const target = await node();
  if (playing?.kind === 'microphone') await useMicrophone();
  else if (playing?.kind === 'buffer') {
    const buffer = playing.source.player.buffer as AudioBuffer;
    if (resumeAt < buffer.duration) playBuffer(target, buffer, playing.label, resumeAt);
  } else if (playing?.kind === 'stream') playing.socket.close(); // a stream's audio is gone once played
  if (!target.lastError) report(`Analysing with the ${target.backend} backend.`);
}

const run = (task: () => Promise<void>) => () => void task().catch(reportError);
element('mic').addEventListener('click', run(useMicrophone));
element('device').addEventListener(
  'change',
  run(async () => (current?.kind === 'microphone' ? useMicrophone() : undefined)),
);
backendSelect.addEventListener('change', run(switchBackend));
const retuneLead = () => {
  if (current?.kind === 'buffer' || current?.kind === 'stream') current.source.leadMs = leadMs();
};
leadCheck.addEventListener('change', retuneLead);
leadInput.addEventListener('input', retuneLead);
element('sample').addEventListener(
  'click',
  run(() => playLink(new URL('../test/fixtures/speech-48000.wav', import.meta.url).href, 'the speech sample')),
);
element('stream').addEventListener('click', run(useStream));
element('interrupt').addEventListener('click', () => interruptStream());
element('stop').addEventListener('click', () => (stop(), report('Stopped.')));
element<HTMLInputElement>('file').addEventListener(
  'change',
  run(async () => {
    const file = element<HTMLInputElement>('file').files?.[0];
    if (file) await playBytes(await file.arrayBuffer(), file.name);
  }),
);
element<HTMLFormElement>('url-form').addEventListener('submit', (event) => {
  event.preventDefault();
  const value = element<HTMLInputElement>('url').value.trim();
  if (value) void playLink(value).catch(reportError);
});

// ---- Avatars -----------------------------------------------------------------------------

async function loadAvatar(file: File): Promise<void> {
  const loader = new GLTFLoader();
  const isVrm = file.name.toLowerCase().endsWith('.vrm');
  if (isVrm) {
    const { VRMLoaderPlugin } = (await import('@pixiv/three-vrm')) as unknown as {
      VRMLoaderPlugin: new (parser: unknown) => never;
    };
    loader.register((parser) => new VRMLoaderPlugin(parser));
  }
  let gltf: { scene: Object3D; userData: Record<string, unknown> };
  try {
    gltf = (await loader.parseAsync(await file.arrayBuffer(), '')) as typeof gltf;
  } catch (error) {
    throw new LipSyncError(`${file.name} is not a readable glTF/GLB/VRM (${String(error)})`, 'avatar');
  }
  const vrm = gltf.userData['vrm'] as
    { scene: Object3D; expressionManager?: unknown; update(delta: number): void } | undefined;
  const root = vrm ? vrm.scene : gltf.scene;
  const next = createApplier((vrm ?? root) as Object3D);
  applier.reset();
  scene.remove(model);
  model = root;
  applier = next;
  vrmUpdate = vrm ? (delta) => vrm.update(delta) : null;
  scene.add(root);
  frameObject(root, 0.9);
  const rigName = 'rigName' in next ? String((next as { rigName: string }).rigName) : 'vrm';
  element('rig').textContent = `${file.name} · rig ${rigName} · ${next.boundChannels.length} channels`;
  report(
    next.missingChannels.length
      ? `Loaded ${file.name}; it lacks ${next.missingChannels.join(', ')}.`
      : `Loaded ${file.name}; every ${rigName} channel is driven.`,
  );
}

element<HTMLInputElement>('avatar').addEventListener(
  'change',
  run(async () => {
    const file = element<HTMLInputElement>('avatar').files?.[0];
    if (file) await loadAvatar(file);
  }),
);
element('builtin').addEventListener('click', () => {
  applier.reset();
  scene.remove(model);
  model = head.root;
  applier = createApplier(head.root, { rig: HEAD_VOWEL_RIG });
  vrmUpdate = null;
  scene.add(head.root);
  frameHead();
  element('rig').textContent = BUILT_IN_RIG_LABEL;
});
document.addEventListener('dragover', (event) => event.preventDefault());
document.addEventListener('drop', (event) => {
  event.preventDefault();
  const file = event.dataTransfer?.files[0];
  if (!file) return;
  const task = /\.(glb|gltf|vrm)$/i.test(file.name)
    ? loadAvatar(file)
    : file.arrayBuffer().then((bytes) => playBytes(bytes, file.name));
  task.catch(reportError);
});

// ---- Plots (drawn at display rate into fixed buffers: nothing allocated per frame) ------------

function pushTimeline(time: number, kiss: number, lipsClosed: number, mouthOpen: number): void {
  if (time - lastTimelineTime < TIMELINE_SECONDS / TIMELINE_POINTS) return;
  lastTimelineTime = time;
  timeline[timelineHead * 3] = kiss;
  timeline[timelineHead * 3 + 1] = lipsClosed;
  timeline[timelineHead * 3 + 2] = mouthOpen;
  timelineHead = (timelineHead + 1) % TIMELINE_POINTS;
}

const spectrumCanvas = element<HTMLCanvasElement>('spectrum');
const spectrumContext = spectrumCanvas.getContext('2d') as CanvasRenderingContext2D;
const timelineCanvas = element<HTMLCanvasElement>('timeline');
const timelineContext = timelineCanvas.getContext('2d') as CanvasRenderingContext2D;
const colours = ['#d0457a', '#2f8fd0', '#e09a1f'];

function drawSpectrum(): void {
  const { width, height } = spectrumCanvas;
  const c = spectrumContext;
  c.fillStyle = '#111';
  c.fillRect(0, 0, width, height);
  const spectrum = current && lipsync ? lipsync.weights.spectrum : undefined;
  if (lipsync && spectrum && spectrum.length > 0) {
    const binHz = lipsync.context.sampleRate / 2 / spectrum.length;
    const bins = Math.min(spectrum.length, Math.floor(SPECTRUM_MAX_HZ / binHz));
    c.fillStyle = '#7fc8a9';
    // The paper's model gives Ŷ[k] in [0, 1]; the default model a power spectrum in dB, drawn over −100…0 dB.
    const inDecibels = lipsync.options.model === 'default';
    for (let k = 0; k < bins; k++) {
      const raw = spectrum[k] as number;
      const value = Math.min(1, Math.max(0, inDecibels ? (raw + 100) / 100 : raw));
      const x = (k / bins) * width;
      c.fillRect(x, height * (1 - value), Math.max(1, width / bins), height * value);
    }
  }
  c.strokeStyle = '#f0f0f0';
  c.setLineDash([4, 3]);
  const gamma = gammaInUse();
  if (gammaIsAuto() && gamma.toFixed(2) !== shownEstimate) showSliderValues();
  c.beginPath();
  for (const edge of bandEdgesOf(presetSelect.value as PresetName)) {
    const x = ((edge * gamma) / SPECTRUM_MAX_HZ) * width;
    c.moveTo(x, 0);
    c.lineTo(x, height);
  }
  c.stroke();
  c.setLineDash([]);
}

const vowelCanvas = element<HTMLCanvasElement>('vowels');
const vowelContext = vowelCanvas.getContext('2d') as CanvasRenderingContext2D;
const VOWEL_COLOURS = ['#e05a47', '#4fb0c6', '#8e6bd1', '#7dbb45', '#e0a030'];

/** The five vowel weights of the latest frame as bars (empty under a model without vowels). */
function drawVowels(): void {
  const { width, height } = vowelCanvas;
  const c = vowelContext;
  c.fillStyle = '#111';
  c.fillRect(0, 0, width, height);
  const vowels = lipsync?.weights.vowels;
  const slot = width / VOWEL_NAMES.length;
  c.font = '12px sans-serif';
  c.textAlign = 'center';
  VOWEL_NAMES.forEach((name, index) => {
    const value = vowels ? vowels[name] : 0;
    const bar = value * (height - 22);
    c.fillStyle = VOWEL_COLOURS[index] as string;
    c.fillRect(index * slot + 4, height - 18 - bar, slot - 8, bar);
    c.fillStyle = '#f0f0f0';
    c.fillText(name, index * slot + slot / 2, height - 5);
  });
}

function drawTimeline(): void {
  const { width, height } = timelineCanvas;
  const c = timelineContext;
  c.fillStyle = '#111';
  c.fillRect(0, 0, width, height);
  for (let channel = 0; channel < 3; channel++) {
    c.strokeStyle = colours[channel] as string;
    c.lineWidth = 2;
    c.beginPath();
    for (let i = 0; i < TIMELINE_POINTS; i++) {
      const index = (timelineHead + i) % TIMELINE_POINTS;
      const x = (i / (TIMELINE_POINTS - 1)) * width;
      const y = height - 4 - (timeline[index * 3 + channel] as number) * (height - 8);
      if (i === 0) c.moveTo(x, y);
      else c.lineTo(x, y);
    }
    c.stroke();
  }
}

// ---- Loop ---------------------------------------------------------------------------------

const REST = { kiss: 0, lipsClosed: 0, mouthOpen: 0 };

/** Adds the mean square of the input's latest 2048 samples to the level readout's average. */
function measureLevel(): void {
  if (!level || !current) return;
  level.getFloatTimeDomainData(levelSamples);
  let sum = 0;
  for (const sample of levelSamples) sum += sample * sample;
  levelSum += sum / levelSamples.length;
  levelCount++;
}

// Timer, not the Clock deprecated since three r183 (which warns on the console when created).
const timer = new Timer();
let framesThisSecond = 0;
let secondStart = performance.now();
/** One displayed frame: the weights onto the model, the render, the plots and the readouts. */
function renderFrame(): void {
  timer.update();
  const delta = timer.getDelta();
  resize();
  applier.apply(lipsync?.weights ?? REST);
  if (model === head.root) {
    head.update(delta);
    const shownOpen = hookInfluence('mouthOpen');
    shown.min = Math.min(shown.min, shownOpen);
    shown.max = Math.max(shown.max, shownOpen);
  }
  vrmUpdate?.(delta);
  renderer?.render(scene, camera);
  drawSpectrum();
  drawTimeline();
  drawVowels();
  measureLevel();
  framesThisSecond++;
  const now = performance.now();
  if (now - secondStart >= 1000) {
    element('fps').textContent = `${((framesThisSecond * 1000) / (now - secondStart)).toFixed(0)} frames/s`;
    framesThisSecond = 0;
    secondStart = now;
    if (lipsync) {
      const options = lipsync.options;
      const windowMs =
        options.model === 'default'
          ? DEFAULT_MODEL_TUNING.windowMs / 2
          : (options.fftSize / lipsync.context.sampleRate / 2) * 1000;
      // The analyser backend reads at the current context time: its wait is the display frame, not a message.
      const delayMs = lipsync.backend === 'worklet' ? Math.max(0, frameDelay * 1000) : 0;
      element('latency').textContent =
        lipsync.backend === 'worklet'
          ? `${(delayMs + windowMs).toFixed(0)} ms (audio→page ${delayMs.toFixed(0)} ms + half window ${windowMs.toFixed(0)} ms)`
          : `${windowMs.toFixed(0)} ms half window + up to one display frame`;
      const rms = levelCount > 0 ? Math.sqrt(levelSum / levelCount) : 0;
      element('level').textContent = rms > 0 ? `${(20 * Math.log10(rms)).toFixed(0)} dBFS` : 'silence';
      levelSum = 0;
      levelCount = 0;
    }
  }
}

function hookInfluence(name: string): number {
  const mesh = head.morphMeshes[0];
  const index = mesh?.morphTargetDictionary?.[name];
  return index === undefined ? Number.NaN : (mesh?.morphTargetInfluences?.[index] ?? Number.NaN);
}

/** A hook for the browser tests: the live weights and the head's influences. */
const testHook = {
  weights: () => {
    const { kiss, lipsClosed, mouthOpen } = lipsync?.weights ?? REST;
    return { kiss, lipsClosed, mouthOpen };
  },
  /** The live vowel weights, or null when the model gives none. */
  vowels: () => (lipsync?.weights.vowels ? { ...lipsync.weights.vowels } : null),
  /** The backend of the node in use, or null before the first source. */
  backend: () => lipsync?.backend ?? null,
  /** The code of the node's latest error, or null. */
  lastError: () => lipsync?.lastError?.code ?? null,
  influence: hookInfluence,
  /** The range of the head's `mouthOpen` influence over the frames rendered since the last call. */
  takeShown() {
    const range = { min: shown.min, max: shown.max };
    shown.min = Infinity;
    shown.max = -Infinity;
    return range;
  },
  rig: () => element('rig').textContent,
  /** Mean weights over every analysis frame since the last call (audio time, not display frames). */
  takeMeans() {
    const frames = Math.max(1, totals.frames);
    const means = {
      kiss: totals.kiss / frames,
      lipsClosed: totals.lipsClosed / frames,
      mouthOpen: totals.mouthOpen / frames,
      maxMouthOpen: totals.maxMouthOpen,
      frames: totals.frames,
    };
    totals.kiss = totals.lipsClosed = totals.mouthOpen = totals.frames = totals.maxMouthOpen = 0;
    return means;
  },
};

// ---- Start ------------------------------------------------------------------------------

presetSelect.value = PRESET_NAMES[0] as string;
showPreset(presetSelect.value as PresetName);
frameHead();
timer.connect(document);
Object.assign(globalThis, { lipsyncDemo: testHook });
if (renderer) renderer.setAnimationLoop(renderFrame);
else {
  element('rig').textContent = `${BUILT_IN_RIG_LABEL} · not drawn: this browser has no WebGL`;
  report(
    'WebGL is unavailable in this browser, so the head is not drawn; the analysis, plots and readouts still run.',
    true,
  );
  const loop = () => (renderFrame(), requestAnimationFrame(loop));
  requestAnimationFrame(loop);
}
