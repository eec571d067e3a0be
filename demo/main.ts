// The demo page: audio from a microphone, the bundled speech sample, a file or a URL goes through
// an AudioWorklet tap to the core engine on the page's thread; the weights drive the built-in
// head (or a dropped avatar) through the three.js appliers.
//
// The live web node (lipsync-live/web) is being written separately; until it lands this page runs
// the same core engine on the main thread, fed in blocks of 512 samples by demo/tap.worklet.js.
import { Box3, Clock, Color, PerspectiveCamera, Scene, Vector3, WebGLRenderer, type Object3D } from 'three';
import { GLTFLoader } from 'three/examples/jsm/loaders/GLTFLoader.js';
import {
  LipSyncEngine,
  LipSyncError,
  PRESETS,
  PRESET_NAMES,
  type LipSyncFrame,
  type PresetName,
} from '../src/core/index.js';
import { DEFAULT_MODEL_TUNING } from '../src/core/default-model.js';
import {
  createApplier,
  createHead,
  createHeadLights,
  type LipSyncApplier,
  type LipSyncHead,
} from '../src/three/index.js';

const TIMELINE_SECONDS = 6;
const TIMELINE_POINTS = 360;
const SPECTRUM_MAX_HZ = 8000;

function element<T extends HTMLElement>(id: string): T {
  const found = document.getElementById(id);
  if (!found) throw new Error(`lipsync-live demo: missing #${id}`);
  return found as T;
}

const status = element<HTMLParagraphElement>('status');
function report(message: string, isError = false): void {
  status.textContent = message;
  status.classList.toggle('error', isError);
}
function reportError(error: unknown): void {
  const text = error instanceof Error ? error.message : String(error);
  report(text.startsWith('lipsync-live') ? text : `lipsync-live: ${text}`, true);
}

// ---- Scene -------------------------------------------------------------------------------

const canvas = element<HTMLCanvasElement>('scene');
const renderer = new WebGLRenderer({ canvas, antialias: true });
renderer.setPixelRatio(Math.min(2, window.devicePixelRatio));
const scene = new Scene();
scene.background = new Color('#e9e4dc');
scene.add(createHeadLights());
const camera = new PerspectiveCamera(22, 1, 0.05, 100);

const head: LipSyncHead = createHead({ detail: 0.75 });
let model: Object3D = head.root;
let applier: LipSyncApplier = createApplier(head.root);
let vrmUpdate: ((delta: number) => void) | null = null;
scene.add(head.root);
frameHead();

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
    renderer.setSize(clientWidth, clientHeight, false);
    camera.aspect = clientWidth / Math.max(1, clientHeight);
    camera.updateProjectionMatrix();
    if (model === head.root) frameHead();
  }
}

// ---- Engine ------------------------------------------------------------------------------

const presetSelect = element<HTMLSelectElement>('preset');
for (const name of PRESET_NAMES) presetSelect.add(new Option(name, name));
const sliders = {
  sensitivity: element<HTMLInputElement>('sensitivity'),
  smoothing: element<HTMLInputElement>('smoothing'),
  vocalTract: element<HTMLInputElement>('vocalTract'),
};
const latest: LipSyncFrame = { time: 0, kiss: 0, lipsClosed: 0, mouthOpen: 0 };
const spectrum = new Float64Array(4096);
let spectrumLength = 0;
let engine: LipSyncEngine | null = null;
let bandEdges: readonly number[] = PRESETS.paper.bandEdges;
let messageDelay = 0;
let inputRms = 0;

function showPreset(name: PresetName): void {
  const preset = PRESETS[name];
  sliders.sensitivity.value = String(preset.sensitivity);
  sliders.smoothing.value = String(preset.smoothing);
  sliders.vocalTract.value = String(preset.vocalTract);
  showSliderValues();
}
function showSliderValues(): void {
  const preset = PRESETS[presetSelect.value as PresetName];
  element('sensitivity-value').textContent =
    `${Number(sliders.sensitivity.value).toFixed(2)} (dimensionless; preset ${preset.sensitivity})`;
  element('smoothing-value').textContent =
    `${Number(sliders.smoothing.value).toFixed(2)} per analysis frame (preset ${preset.smoothing})`;
  element('vocalTract-value').textContent =
    `${Number(sliders.vocalTract.value).toFixed(2)} × band edges (preset ${preset.vocalTract})`;
}
function currentOptions() {
  return {
    preset: presetSelect.value as PresetName,
    sensitivity: Number(sliders.sensitivity.value),
    smoothing: Number(sliders.smoothing.value),
    vocalTract: Number(sliders.vocalTract.value),
    includeSpectrum: true,
  };
}
presetSelect.value = PRESET_NAMES[0] as string;
showPreset(presetSelect.value as PresetName);
presetSelect.addEventListener('change', () => {
  showPreset(presetSelect.value as PresetName);
  applyOptions();
});
for (const slider of Object.values(sliders))
  slider.addEventListener('input', () => (showSliderValues(), applyOptions()));

function applyOptions(): void {
  if (!engine) return;
  try {
    engine.setOptions(currentOptions());
    bandEdges = bandEdgesOf(presetSelect.value as PresetName);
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
bandEdges = bandEdgesOf(presetSelect.value as PresetName);

/** Sums of the weights over the frames since the last reset, for the browser tests' hook. */
const totals = { kiss: 0, lipsClosed: 0, mouthOpen: 0, frames: 0, maxMouthOpen: 0 };
/** The lowest and highest `mouthOpen` influence the head showed in rendered frames since the last reset. */
const shown = { min: Infinity, max: -Infinity };

function onFrame(frame: Readonly<LipSyncFrame>): void {
  totals.kiss += frame.kiss;
  totals.lipsClosed += frame.lipsClosed;
  totals.mouthOpen += frame.mouthOpen;
  totals.maxMouthOpen = Math.max(totals.maxMouthOpen, frame.mouthOpen);
  totals.frames++;
  latest.time = frame.time;
  latest.kiss = frame.kiss;
  latest.lipsClosed = frame.lipsClosed;
  latest.mouthOpen = frame.mouthOpen;
  if (frame.spectrum) {
    spectrumLength = Math.min(spectrum.length, frame.spectrum.length);
    spectrum.set(frame.spectrum.subarray(0, spectrumLength));
  }
  pushTimeline(frame.kiss, frame.lipsClosed, frame.mouthOpen);
}

// ---- Audio -------------------------------------------------------------------------------

let context: AudioContext | null = null;
let tap: AudioWorkletNode | null = null;
let stopSource: (() => void) | null = null;

async function audio(): Promise<{ context: AudioContext; tap: AudioWorkletNode }> {
  if (!context || !tap) {
    context = new AudioContext({ latencyHint: 'interactive' });
    await context.audioWorklet.addModule(new URL('./tap.worklet.js', import.meta.url));
    tap = new AudioWorkletNode(context, 'lipsync-tap', { numberOfInputs: 1, numberOfOutputs: 0 });
    const node = context;
    tap.port.onmessage = (event: MessageEvent<{ samples: Float32Array; endTime: number }>) => {
      // Blocks still in flight from a source that was stopped are dropped.
      if (!stopSource) return;
      messageDelay = node.currentTime - event.data.endTime;
      let sum = 0;
      for (const sample of event.data.samples) sum += sample * sample;
      inputRms = Math.sqrt(sum / event.data.samples.length);
      engine?.push(event.data.samples, onFrame);
    };
    engine = new LipSyncEngine(context.sampleRate, currentOptions());
  }
  if (context.state !== 'running') await context.resume();
  return { context, tap };
}

function stop(): void {
  stopSource?.();
  stopSource = null;
  engine?.reset();
  // With no audio there is nothing to say: the mouth rests.
  latest.kiss = 0;
  latest.lipsClosed = 0;
  latest.mouthOpen = 0;
}

async function useMicrophone(): Promise<void> {
  stop();
  const { context: ctx, tap: node } = await audio();
  const deviceId = element<HTMLSelectElement>('device').value;
  let stream: MediaStream;
  try {
    stream = await navigator.mediaDevices.getUserMedia({
      audio: {
        ...(deviceId ? { deviceId: { exact: deviceId } } : {}),
        echoCancellation: false,
        noiseSuppression: false,
        autoGainControl: false,
      },
    });
  } catch (error) {
    const name = error instanceof DOMException ? error.name : '';
    throw new LipSyncError(
      name === 'NotAllowedError'
        ? 'microphone permission was denied; allow it in the browser and try again'
        : name === 'NotFoundError'
          ? 'no microphone was found'
          : `the microphone could not be opened (${error instanceof Error ? error.message : String(error)})`,
      'microphone',
    );
  }
  // The microphone goes to the analysis tap only, never to the speakers.
  const source = ctx.createMediaStreamSource(stream);
  source.connect(node);
  stopSource = () => {
    source.disconnect();
    for (const track of stream.getTracks()) track.stop();
  };
  await listDevices();
  report(`Listening to ${stream.getAudioTracks()[0]?.label || 'the microphone'}.`);
}

async function listDevices(): Promise<void> {
  const select = element<HTMLSelectElement>('device');
  const chosen = select.value;
  const devices = (await navigator.mediaDevices.enumerateDevices()).filter((device) => device.kind === 'audioinput');
  select.length = 1;
  for (const device of devices) select.add(new Option(device.label || device.deviceId, device.deviceId));
  select.value = chosen;
}

async function play(bytes: ArrayBuffer, label: string): Promise<void> {
  stop();
  const { context: ctx, tap: node } = await audio();
  let buffer: AudioBuffer;
  try {
    buffer = await ctx.decodeAudioData(bytes);
  } catch {
    throw new LipSyncError(`${label} is not audio this browser can decode`, 'decode');
  }
  const source = ctx.createBufferSource();
  source.buffer = buffer;
  source.connect(node);
  // Visual lead: the analysis sees each sample half a window plus the audio→page hop late, so the
  // sound is delayed by that much and the lips move with it rather than after it.
  const lead = ctx.createDelay(1);
  if (element<HTMLInputElement>('lead').checked && engine) {
    const halfWindow =
      engine.options.model === 'default'
        ? DEFAULT_MODEL_TUNING.windowMs / 2000
        : engine.options.fftSize / ctx.sampleRate / 2;
    lead.delayTime.value = Math.min(1, halfWindow + Math.max(0, messageDelay));
  }
  source.connect(lead).connect(ctx.destination);
  source.start();
  source.onended = () => report(`Finished ${label}.`);
  stopSource = () => {
    source.onended = null;
    source.stop();
    source.disconnect();
    lead.disconnect();
  };
  report(`Playing ${label} (${buffer.duration.toFixed(1)} s).`);
}

async function playUrl(url: string, label = url): Promise<void> {
  let response: Response;
  try {
    response = await fetch(url);
  } catch {
    throw new LipSyncError(`${label} could not be fetched (only this page's own origin is allowed)`, 'fetch');
  }
  if (!response.ok) throw new LipSyncError(`${label} answered HTTP ${response.status}`, 'fetch');
  await play(await response.arrayBuffer(), label);
}

const run = (task: () => Promise<void>) => () => void task().catch(reportError);
element('mic').addEventListener('click', run(useMicrophone));
element('device').addEventListener(
  'change',
  run(async () => (stopSource ? useMicrophone() : undefined)),
);
element('sample').addEventListener(
  'click',
  run(() => playUrl(new URL('../test/fixtures/speech-48000.wav', import.meta.url).href, 'the speech sample')),
);
element('stop').addEventListener('click', () => (stop(), report('Stopped.')));
element<HTMLInputElement>('file').addEventListener(
  'change',
  run(async () => {
    const file = element<HTMLInputElement>('file').files?.[0];
    if (file) await play(await file.arrayBuffer(), file.name);
  }),
);
element<HTMLFormElement>('url-form').addEventListener('submit', (event) => {
  event.preventDefault();
  const value = element<HTMLInputElement>('url').value.trim();
  if (value) void playUrl(value).catch(reportError);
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
  applier = createApplier(head.root);
  vrmUpdate = null;
  scene.add(head.root);
  frameHead();
  element('rig').textContent = 'built-in head · rig paper';
});
document.addEventListener('dragover', (event) => event.preventDefault());
document.addEventListener('drop', (event) => {
  event.preventDefault();
  const file = event.dataTransfer?.files[0];
  if (!file) return;
  const task = /\.(glb|gltf|vrm)$/i.test(file.name)
    ? loadAvatar(file)
    : file.arrayBuffer().then((bytes) => play(bytes, file.name));
  task.catch(reportError);
});

// ---- Plots (drawn at display rate into fixed buffers: nothing allocated per frame) ------------

const timeline = new Float32Array(TIMELINE_POINTS * 3);
let timelineHead = 0;
let lastTimelineTime = -1;
function pushTimeline(kiss: number, lipsClosed: number, mouthOpen: number): void {
  if (latest.time - lastTimelineTime < TIMELINE_SECONDS / TIMELINE_POINTS) return;
  lastTimelineTime = latest.time;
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
  if (engine && spectrumLength > 0) {
    const binHz = engine.sampleRate / 2 / spectrumLength;
    const bins = Math.min(spectrumLength, Math.floor(SPECTRUM_MAX_HZ / binHz));
    c.fillStyle = '#7fc8a9';
    // The paper's model gives Ŷ[k] in [0, 1]; the default model a power spectrum in dB, drawn over −100…0 dB.
    const inDecibels = PRESETS[presetSelect.value as PresetName].model === 'default';
    for (let k = 0; k < bins; k++) {
      const raw = spectrum[k] as number;
      const value = Math.min(1, Math.max(0, inDecibels ? (raw + 100) / 100 : raw));
      const x = (k / bins) * width;
      c.fillRect(x, height * (1 - value), Math.max(1, width / bins), height * value);
    }
  }
  c.strokeStyle = '#f0f0f0';
  c.setLineDash([4, 3]);
  const gamma = Number(sliders.vocalTract.value);
  c.beginPath();
  for (const edge of bandEdges) {
    const x = ((edge * gamma) / SPECTRUM_MAX_HZ) * width;
    c.moveTo(x, 0);
    c.lineTo(x, height);
  }
  c.stroke();
  c.setLineDash([]);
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

const clock = new Clock();
let framesThisSecond = 0;
let secondStart = performance.now();
renderer.setAnimationLoop(() => {
  const delta = clock.getDelta();
  resize();
  applier.apply(latest);
  if (model === head.root) {
    head.update(delta);
    const shownOpen = hookInfluence('mouthOpen');
    shown.min = Math.min(shown.min, shownOpen);
    shown.max = Math.max(shown.max, shownOpen);
  }
  vrmUpdate?.(delta);
  renderer.render(scene, camera);
  drawSpectrum();
  drawTimeline();
  framesThisSecond++;
  const now = performance.now();
  if (now - secondStart >= 1000) {
    element('fps').textContent = `${((framesThisSecond * 1000) / (now - secondStart)).toFixed(0)} frames/s`;
    framesThisSecond = 0;
    secondStart = now;
    if (engine) {
      const windowMs =
        engine.options.model === 'default'
          ? DEFAULT_MODEL_TUNING.windowMs / 2
          : (engine.options.fftSize / engine.sampleRate / 2) * 1000;
      element('latency').textContent =
        `${(messageDelay * 1000 + windowMs).toFixed(0)} ms (audio→page ${(messageDelay * 1000).toFixed(0)} ms + half window ${windowMs.toFixed(0)} ms)`;
      element('level').textContent = inputRms > 0 ? `${(20 * Math.log10(inputRms)).toFixed(0)} dBFS` : 'silence';
    }
  }
});

function hookInfluence(name: string): number {
  const mesh = head.morphMeshes[0];
  const index = mesh?.morphTargetDictionary?.[name];
  return index === undefined ? Number.NaN : (mesh?.morphTargetInfluences?.[index] ?? Number.NaN);
}

/** A hook for the browser tests: the live weights and the head's influences. */
Object.assign(globalThis, {
  lipsyncDemo: {
    weights: () => ({ kiss: latest.kiss, lipsClosed: latest.lipsClosed, mouthOpen: latest.mouthOpen }),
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
  },
});
