// Browser side of glb.test.ts: makes small GLB avatars with three's GLTFExporter, loads them
// back with GLTFLoader, drives them through the auto-detected applier, and renders the head.
import {
  BoxGeometry,
  BufferAttribute,
  Color,
  Group,
  Mesh,
  MeshStandardMaterial,
  PerspectiveCamera,
  Scene,
  WebGLRenderer,
} from 'three';
import { GLTFExporter } from 'three/examples/jsm/exporters/GLTFExporter.js';
import { GLTFLoader } from 'three/examples/jsm/loaders/GLTFLoader.js';
// The two imports below give src's types; the bundle imports lipsync-live and lipsync-live/three in their place,
// which the page's import map resolves to the built dist/ (see `bundle(…, { shipped: true })`).
import { rigChannels, type LipWeights } from '../../../src/core/index.js';
import { createApplier, createHead, createHeadLights, MorphTargetApplier } from '../../../src/three/index.js';

function meshWithTargets(name: string, targets: readonly string[]): Mesh {
  const geometry = new BoxGeometry(1, 1, 1);
  const count = geometry.getAttribute('position').count;
  geometry.morphAttributes['position'] = targets.map((target, index) => {
    const delta = new Float32Array(count * 3).fill(0.001 * (index + 1));
    const attribute = new BufferAttribute(delta, 3);
    attribute.name = target;
    return attribute;
  });
  geometry.morphTargetsRelative = true;
  const mesh = new Mesh(geometry, new MeshStandardMaterial());
  mesh.name = name;
  mesh.updateMorphTargets();
  return mesh;
}

async function roundTrip(model: Group): Promise<{ bytes: number; scene: Group }> {
  const glb = (await new GLTFExporter().parseAsync(model, { binary: true })) as ArrayBuffer;
  const gltf = await new GLTFLoader().parseAsync(glb, '');
  return { bytes: glb.byteLength, scene: gltf.scene };
}

/** Influences of every morph mesh in `scene`, by mesh name then target name. */
function influences(scene: Group): Record<string, Record<string, number>> {
  const out: Record<string, Record<string, number>> = {};
  scene.traverse((node) => {
    const mesh = node as Mesh;
    if (!mesh.morphTargetDictionary || !mesh.morphTargetInfluences) return;
    const values: Record<string, number> = {};
    for (const [name, index] of Object.entries(mesh.morphTargetDictionary))
      values[name] = mesh.morphTargetInfluences[index] ?? NaN;
    out[mesh.name] = values;
  });
  return out;
}

async function drive(model: Group, weights: LipWeights) {
  const { bytes, scene } = await roundTrip(model);
  const applier = createApplier(scene) as MorphTargetApplier;
  applier.apply(weights);
  return { bytes, rig: applier.rigName, missing: applier.missingChannels, influences: influences(scene) };
}

async function glbCase(weights: LipWeights) {
  const arkit = new Group().add(
    meshWithTargets('Face', [
      'eyeBlinkLeft',
      'eyeBlinkRight',
      'browInnerUp',
      'mouthSmileLeft',
      ...rigChannels('arkit'),
    ]),
    meshWithTargets('Teeth', ['jawOpen', 'mouthClose']),
  );
  const oculus = new Group().add(
    meshWithTargets('Wolf3D_Head', [...rigChannels('oculus'), 'eyeBlinkLeft']),
    meshWithTargets('Wolf3D_Teeth', ['viseme_aa', 'viseme_O']),
  );
  return { arkit: await drive(arkit, weights), oculus: await drive(oculus, weights) };
}

/** Renders the built-in head at 640×480 for each set of weights; returns the RGBA pixels of the mouth region. */
function renderHead(states: LipWeights[]): { pixels: number[][]; width: number; height: number; renderer: string } {
  const canvas = document.createElement('canvas');
  document.body.append(canvas);
  const renderer = new WebGLRenderer({ canvas, preserveDrawingBuffer: true });
  renderer.setSize(640, 480, false);
  const scene = new Scene();
  scene.background = new Color('#e9e4dc');
  scene.add(createHeadLights());
  const head = createHead({ detail: 0.6 });
  head.idle = false;
  scene.add(head.root);
  const camera = new PerspectiveCamera(22, 640 / 480, 0.1, 50);
  camera.position.set(0, -0.05, 6.6);
  camera.lookAt(0, -0.12, 0);
  const applier = new MorphTargetApplier(head.root);
  const gl = renderer.getContext();
  const width = 120;
  const height = 80;
  const pixels = states.map((weights) => {
    applier.apply(weights);
    renderer.render(scene, camera);
    const buffer = new Uint8Array(width * height * 4);
    // The mouth sits a little below the centre of the frame; WebGL rows count from the bottom.
    gl.readPixels(320 - width / 2, 240 - 75 - height / 2, width, height, gl.RGBA, gl.UNSIGNED_BYTE, buffer);
    return Array.from(buffer);
  });
  const info = gl.getExtension('WEBGL_debug_renderer_info');
  return {
    pixels,
    width,
    height,
    renderer: String(gl.getParameter(info ? info.UNMASKED_RENDERER_WEBGL : gl.RENDERER)),
  };
}

Object.assign(globalThis, { glbCase, renderHead });
