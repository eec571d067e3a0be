import { Color, PerspectiveCamera, Scene, Timer, WebGLRenderer } from 'three';
import { createLipSync, createPcmStream } from 'lipsync-live/web';
import { createApplier, createHead, createHeadLights } from 'lipsync-live/three';

const startButton = document.querySelector('#start');
const interruptButton = document.querySelector('#interrupt');
const status = document.querySelector('#status');
// The voice agent's WebSocket: server.mjs next to this file, or yours (?socket=wss://…).
const socketUrl = new URLSearchParams(location.search).get('socket') ?? `ws://${location.hostname}:8787/`;

// three.js: the built-in head and its lights.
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
const applier = createApplier(head.root);

const context = new AudioContext();
const lipsync = await createLipSync(context);
window.lipsync = lipsync; // for the console (the project's tests read it too)
let stream = null;
let socket = null;

startButton.onclick = async () => {
  await context.resume(); // audio starts only inside a user gesture
  stream?.dispose();
  socket?.close();
  // One stream per reply: 24 kHz 16-bit mono, played gaplessly, heard 50 ms after the mouth moves;
  // 250 ms buffered first absorbs the agent's 20–200 ms of network jitter.
  stream = await createPcmStream(lipsync, { sampleRate: 24000, startThresholdMs: 250 });
  stream.on('playing', () => (status.textContent = 'Speaking.'));
  stream.on('underrun', () => (status.textContent = 'Waiting for audio (the mouth rests)…'));
  stream.on(
    'interrupted',
    ({ heardSeconds }) => (status.textContent = `Interrupted after ${heardSeconds.toFixed(2)} s.`),
  );
  stream.on('ended', () => status.textContent.startsWith('Interrupted') || (status.textContent = 'Done.'));
  socket = new WebSocket(socketUrl);
  socket.onmessage = (event) => {
    const message = JSON.parse(event.data);
    if (message.type === 'audio')
      stream.pushBase64(message.delta); // base64 PCM16 inside JSON events
    else if (message.type === 'done') stream.end();
  };
  socket.onerror = () => (status.textContent = `No voice agent at ${socketUrl}: start server.mjs.`);
};

// Barge-in: the user talks over the agent. Stop the agent, silence what is buffered, rest the mouth.
interruptButton.onclick = () => {
  if (!stream) return;
  socket.onmessage = null; // chunks already on their way are dropped
  if (socket.readyState === WebSocket.OPEN) socket.send(JSON.stringify({ type: 'cancel' }));
  stream.interrupt();
  stream.end();
};

function resize() {
  renderer.setSize(innerWidth, innerHeight);
  camera.aspect = innerWidth / innerHeight;
  camera.updateProjectionMatrix();
}
addEventListener('resize', resize);
resize();

const timer = new Timer();
timer.connect(document);
renderer.setAnimationLoop((time) => {
  timer.update(time);
  head.update(timer.getDelta());
  applier.apply(lipsync.weights); // the latest frame: kiss, lipsClosed, mouthOpen
  renderer.render(scene, camera);
});
