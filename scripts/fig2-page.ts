// Browser side of scripts/render-fig2.mjs: renders the built-in head in the four states of the
// paper's Fig. 2 (default face, kiss, lips pressed, mouth open) through the real applier.
import { PerspectiveCamera, Scene, Color, WebGLRenderer } from 'three';
import { HEAD_VOWEL_RIG, MorphTargetApplier, createHead, createHeadLights } from '../src/three/index.js';
import type { LipWeights, RigWeights } from '../src/core/index.js';

/** The four states of Fig. 2, with the weights that produce them. */
export const FIG2_STATES: Record<string, LipWeights> = {
  default: { kiss: 0, lipsClosed: 0, mouthOpen: 0 },
  kiss: { kiss: 1, lipsClosed: 0, mouthOpen: 0 },
  'lips-closed': { kiss: 0, lipsClosed: 1, mouthOpen: 0 },
  'mouth-open': { kiss: 0, lipsClosed: 0, mouthOpen: 1 },
};

const width = 400;
const height = 480;
const canvas = document.createElement('canvas');
document.body.append(canvas);
const renderer = new WebGLRenderer({
  canvas,
  antialias: new URLSearchParams(location.search).get('antialias') !== '0',
  preserveDrawingBuffer: true,
});
renderer.setPixelRatio(1);
renderer.setSize(width * 4, height, false);
// `rig=head-vowels`: the paper's three targets with the five vowel targets (what the demo drives).
const scene = new Scene();
scene.background = new Color('#e9e4dc');
scene.add(createHeadLights());
const head = createHead({ detail: Number(new URLSearchParams(location.search).get('detail') ?? '1') });
head.idle = false;
scene.add(head.root);
const hidden = new URLSearchParams(location.search).get('hide');
if (hidden) head.root.traverse((node) => (node.visible = node.visible && !hidden.split(',').includes(node.name)));
const rig = new URLSearchParams(location.search).get('rig') ?? 'paper';
const applier = new MorphTargetApplier(head.root, {
  rig: rig === 'head-vowels' ? HEAD_VOWEL_RIG : (rig as 'paper' | 'arkit' | 'vrm'),
});
const camera = new PerspectiveCamera(22, width / height, 0.1, 50);
const view = new URLSearchParams(location.search).get('view') ?? 'front';
if (view === 'side') camera.position.set(5.2, -0.1, 3.4);
else if (view === 'close') camera.position.set(0, -0.4, 3.2);
else if (view === 'eyes') camera.position.set(0, 0.15, 2.6);
else camera.position.set(0, -0.05, 6.6);
camera.lookAt(0, view === 'close' ? -0.45 : view === 'eyes' ? 0.15 : -0.12, 0);
const closed = new URLSearchParams(location.search).get('eyesClosed');
if (closed) head.setEyesClosed(Number(closed));

/**
 * Renders the states side by side (by default the four of Fig. 2; the vowel figure passes the engine's frames) and
 * returns the PNG data URLs: one per state and the strip.
 */
function render(states: Record<string, RigWeights> = FIG2_STATES): Record<string, string> {
  const out: Record<string, string> = {};
  const count = Object.keys(states).length;
  renderer.setSize(width * count, height, false);
  renderer.setScissorTest(true);
  Object.values(states).forEach((weights, column) => {
    applier.apply(weights);
    renderer.setViewport(column * width, 0, width, height);
    renderer.setScissor(column * width, 0, width, height);
    renderer.render(scene, camera);
  });
  out['strip'] = canvas.toDataURL('image/png');
  const crop = document.createElement('canvas');
  crop.width = width;
  crop.height = height;
  const context = crop.getContext('2d');
  Object.keys(states).forEach((name, column) => {
    context?.clearRect(0, 0, width, height);
    context?.drawImage(canvas, column * width, 0, width, height, 0, 0, width, height);
    out[name] = crop.toDataURL('image/png');
  });
  return out;
}

/**
 * Renders the idling, speaking head at 640×480 for `seconds` of wall time, as fast as the
 * browser's frame loop allows, and returns the frames per second it reached.
 */
async function measureFps(seconds: number): Promise<number> {
  renderer.setScissorTest(false);
  renderer.setSize(640, 480, false);
  renderer.setViewport(0, 0, 640, 480);
  camera.aspect = 640 / 480;
  camera.updateProjectionMatrix();
  head.idle = true;
  const weights: LipWeights = { kiss: 0, lipsClosed: 0, mouthOpen: 0 };
  let frames = 0;
  const start = performance.now();
  let last = start;
  await new Promise<void>((resolve) => {
    const frame = (now: number) => {
      const t = (now - start) / 1000;
      weights.mouthOpen = 0.5 + 0.5 * Math.sin(t * 9);
      weights.kiss = 0.5 + 0.5 * Math.sin(t * 3.1);
      applier.apply(weights);
      head.update((now - last) / 1000);
      last = now;
      renderer.render(scene, camera);
      frames++;
      if (now - start < seconds * 1000) requestAnimationFrame(frame);
      else resolve();
    };
    requestAnimationFrame(frame);
  });
  return frames / ((performance.now() - start) / 1000);
}

Object.assign(globalThis, { renderFig2: render, measureFps });
