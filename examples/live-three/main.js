import { Color, PerspectiveCamera, Scene, Timer, WebGLRenderer } from 'three';
import { connectMicrophone, createLipSync } from 'lipsync-live/web';
import { createApplier, createHead, createHeadLights } from 'lipsync-live/three';

const startButton = document.querySelector('#start');
const status = document.querySelector('#status');

// three.js: the built-in head (made by the library's code, no asset file) and its lights.
const renderer = new WebGLRenderer({ antialias: true });
renderer.setPixelRatio(devicePixelRatio);
document.body.append(renderer.domElement);
const scene = new Scene();
scene.background = new Color('#e9e4dc');
const camera = new PerspectiveCamera(22, 1, 0.1, 50);
camera.position.set(0, -0.05, 6.6);
camera.lookAt(0, -0.12, 0);
const head = createHead();
scene.add(head.root, createHeadLights());
const applier = createApplier(head.root); // rig detected from the morph-target names

// lipsync-live: the analysis runs in an AudioWorklet inside your AudioContext.
const context = new AudioContext();
const lipsync = await createLipSync(context); // preset 'default', a frame every 256 samples
lipsync.on('error', (error) => {
  if (error.code !== 'context-suspended') status.textContent = error.message; // Start resumes a suspended context
});
lipsync.on('cleared', () => (status.textContent = lipsync.lastError?.message ?? 'Listening.'));
window.lipsync = lipsync; // for debugging in the console (the project's tests read it too)

startButton.onclick = async () => {
  startButton.disabled = true;
  try {
    await context.resume(); // audio starts only inside a user gesture
    await connectMicrophone(lipsync); // never routed to the speakers
    status.textContent = lipsync.lastError?.message ?? 'Listening.';
  } catch (error) {
    status.textContent = error.message; // error.code: permission-denied, no-input-device, …
    startButton.disabled = false;
  }
};

function resize() {
  renderer.setSize(innerWidth, innerHeight);
  camera.aspect = innerWidth / innerHeight;
  camera.updateProjectionMatrix();
}
addEventListener('resize', resize);
resize();

const timer = new Timer();
timer.connect(document); // no jump in the idle animation after the tab was hidden
renderer.setAnimationLoop((time) => {
  timer.update(time);
  head.update(timer.getDelta()); // blinks, gaze, sway; never touches the mouth
  applier.apply(lipsync.weights); // the latest frame: kiss, lipsClosed, mouthOpen
  renderer.render(scene, camera);
});
