import { useCallback, useEffect, useState } from 'react';
import { connectMicrophone, createLipSync } from 'lipsync-live/web';

/**
 * An AudioContext and a lip-sync node for as long as the component is mounted. `options` (createLipSync's) are read
 * at mount. Cancellable, so StrictMode-safe: the cleanup closes the context and disposes the node, also one still
 * being created (it arrives after the cleanup and is disposed at once, or `createLipSync` rejects `context-closed`).
 *
 * Returns `{ lipsync, error, listening, start }`: `lipsync` is null until the node exists; call `start()` from a
 * click (audio starts only in a user gesture); `error` is the latest `LipSyncWebError` (or what `start` threw).
 */
export function useLipSync(options) {
  const [lipsync, setLipSync] = useState(null);
  const [error, setError] = useState(null);
  const [listening, setListening] = useState(false);

  useEffect(() => {
    const context = new AudioContext();
    let node = null;
    let cancelled = false;
    createLipSync(context, options).then(
      (created) => {
        if (cancelled) return void created.dispose();
        node = created;
        created.on('error', (e) => e.code !== 'context-suspended' && setError(e)); // start() resumes the context
        created.on('cleared', () => setError(created.lastError));
        setLipSync(created);
      },
      (failure) => cancelled || setError(failure),
    );
    return () => {
      cancelled = true;
      setLipSync(null);
      setListening(false);
      void node?.dispose(); // frees the microphone stream too
      void context.close();
    };
  }, []); // options are read at mount

  const start = useCallback(async () => {
    if (!lipsync) return;
    try {
      await lipsync.context.resume();
      await connectMicrophone(lipsync); // never routed to the speakers
      setListening(true);
      setError(lipsync.lastError);
    } catch (failure) {
      setError(failure); // failure.code: permission-denied, no-input-device, …
    }
  }, [lipsync]);

  return { lipsync, error, listening, start };
}
