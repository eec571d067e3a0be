import { LipSyncWebError } from './errors.js';

const loaded = new WeakMap<BaseAudioContext, Map<string, Promise<void>>>();

/**
 * The URL of the bundled processor next to this module (`dist/web/lipsync.worklet.js`). Bundlers
 * that understand `new URL(…, import.meta.url)` (Vite, webpack 5, esbuild with a loader, Parcel)
 * copy the file; otherwise pass `workletUrl` to {@link createLipSync}.
 */
export function defaultWorkletUrl(): URL {
  return new URL('./lipsync.worklet.js', import.meta.url);
}

/**
 * Adds the lip-sync processor module to a context, once per context and URL: later calls
 * return the same promise. A failed load is forgotten so that a later call can retry.
 *
 * @param context - Any BaseAudioContext (AudioContext or OfflineAudioContext).
 * @param url - The module URL; default {@link defaultWorkletUrl}.
 * @throws {@link LipSyncWebError} `worklet-unavailable` when the context has no AudioWorklet or the module fails to load.
 */
export function loadLipSyncWorklet(context: BaseAudioContext, url: string | URL = defaultWorkletUrl()): Promise<void> {
  const worklet = (context as { audioWorklet?: AudioWorklet }).audioWorklet;
  if (!worklet || typeof worklet.addModule !== 'function') {
    const secure = (globalThis as { isSecureContext?: boolean }).isSecureContext !== false;
    return Promise.reject(
      new LipSyncWebError(
        secure
          ? 'this browser has no AudioWorklet'
          : 'AudioWorklet needs a secure context (https or localhost); this page is not one',
        'worklet-unavailable',
      ),
    );
  }
  const href = String(url);
  let byUrl = loaded.get(context);
  if (!byUrl) {
    byUrl = new Map();
    loaded.set(context, byUrl);
  }
  const cached = byUrl.get(href);
  if (cached) return cached;
  const loading = worklet.addModule(href).catch((error: unknown) => {
    byUrl.delete(href);
    throw new LipSyncWebError(
      `the AudioWorklet module ${href} failed to load (${String(error)}); serve dist/web/lipsync.worklet.js and pass its URL as workletUrl`,
      'worklet-unavailable',
      error,
    );
  });
  byUrl.set(href, loading);
  return loading;
}

/**
 * @internal The module for a context that needs its processors but has no URL of its own to offer: the load already
 * made for this context (by `createLipSync`, under whatever URL), else a load of `url`. Loading a second URL into a
 * context that has the module would register its processors twice, which the browser refuses.
 */
export function ensureLipSyncWorklet(context: BaseAudioContext, url?: string | URL): Promise<void> {
  const first = loaded.get(context)?.values().next();
  if (url === undefined && first && !first.done) return first.value;
  return loadLipSyncWorklet(context, url);
}
