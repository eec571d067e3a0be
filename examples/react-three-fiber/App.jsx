import { useEffect, useMemo, useState } from 'react';
import { Canvas, useFrame } from '@react-three/fiber';
import { createApplier, createHead, createHeadLights } from 'lipsync-live/three';
import { useLipSync } from './useLipSync.js';

/** The built-in head, driven by `lipsync.weights` every rendered frame. */
function Head({ lipsync }) {
  const [rig, setRig] = useState(null);
  useEffect(() => {
    const head = createHead();
    setRig({ head, applier: createApplier(head.root) }); // rig detected from the morph-target names
    return () => head.dispose();
  }, []);
  const lights = useMemo(() => createHeadLights(), []);
  useFrame((_, delta) => {
    if (!rig) return;
    rig.head.update(delta); // blinks, gaze, sway; never touches the mouth
    if (lipsync) rig.applier.apply(lipsync.weights); // the latest frame: kiss, lipsClosed, mouthOpen
  });
  return (
    <>
      <primitive object={lights} />
      {rig && <primitive object={rig.head.root} />}
    </>
  );
}

export function App() {
  const { lipsync, error, listening, start } = useLipSync();
  useEffect(() => void (window.lipsync = lipsync), [lipsync]); // for debugging (the project's tests read it too)
  return (
    <>
      <Canvas
        flat
        camera={{ fov: 22, near: 0.1, far: 50, position: [0, -0.05, 6.6] }}
        onCreated={({ camera }) => camera.lookAt(0, -0.12, 0)}
        style={{ position: 'fixed', inset: 0 }}
      >
        <color attach="background" args={['#e9e4dc']} />
        <Head lipsync={lipsync} />
      </Canvas>
      <p>
        <button id="start" disabled={!lipsync || listening} onClick={start}>
          {listening ? 'Listening' : 'Start'}
        </button>{' '}
        <output id="status">
          {error?.message ?? (listening ? '' : 'Press Start, allow the microphone and speak.')}
        </output>
      </p>
    </>
  );
}
