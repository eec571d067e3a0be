import { LipSyncWebError } from './errors.js';

/** What a context's state means for the user, from {@link describeAutoplay}. */
export interface AutoplayStatus {
  /** The context's state, or `offline` for an OfflineAudioContext (which runs when rendered, not by gesture). */
  state: AudioContextState | 'interrupted' | 'offline';
  /** True when the context is suspended and the page has had no user gesture yet: the autoplay policy holds it. */
  blockedByAutoplay: boolean;
  /** A sentence for the UI. */
  message: string;
}

/** True for an OfflineAudioContext. */
export function isOfflineContext(context: BaseAudioContext): boolean {
  return typeof OfflineAudioContext === 'function' && context instanceof OfflineAudioContext;
}

function hasBeenActive(): boolean | null {
  const activation = (globalThis as { navigator?: { userActivation?: { hasBeenActive: boolean } } }).navigator
    ?.userActivation;
  return activation ? activation.hasBeenActive : null;
}

/**
 * Explains a context's state in terms of the browser's autoplay policy: a context created
 * before any click, tap or key press starts `suspended` and only `resume()` called from
 * such a gesture starts it.
 *
 * @param context - The context to describe.
 */
export function describeAutoplay(context: BaseAudioContext): AutoplayStatus {
  if (isOfflineContext(context)) {
    return { state: 'offline', blockedByAutoplay: false, message: 'an OfflineAudioContext runs when it renders' };
  }
  const state = context.state as AudioContextState | 'interrupted';
  switch (state) {
    case 'running':
      return { state, blockedByAutoplay: false, message: 'audio is running' };
    case 'closed':
      return { state, blockedByAutoplay: false, message: 'the AudioContext is closed; create a new one' };
    case 'interrupted':
      return {
        state,
        blockedByAutoplay: false,
        message: 'audio was interrupted by the system (a call, another app); it resumes when the interruption ends',
      };
    default: {
      const active = hasBeenActive();
      const blocked = active !== true;
      return {
        state,
        blockedByAutoplay: blocked,
        message: blocked
          ? 'audio is paused until you click, tap or press a key: the browser allows sound only after a user gesture (autoplay policy); call context.resume() in that gesture, e.g. with resumeOnUserGesture(context)'
          : 'audio is suspended (context.suspend() was called or the tab lost audio focus); call context.resume() to continue',
      };
    }
  }
}

/** Returned by {@link resumeOnUserGesture}. */
export interface GestureResume {
  /** Resolves when the context is running; rejects with `context-closed` if it closes first. */
  readonly resumed: Promise<void>;
  /** Stops waiting and removes the gesture listeners (the promise then stays pending). */
  cancel(): void;
}

/** Events that count as a user activation for the autoplay policy. */
export const GESTURE_EVENTS = ['pointerdown', 'pointerup', 'click', 'keydown', 'touchend'] as const;

/**
 * Resumes a suspended AudioContext on the next user gesture (the only moment browsers allow
 * it), then removes its listeners. Resolves at once if the context is already running.
 *
 * @param context - The application's AudioContext.
 * @param target - Where to listen; default `document` (any click on the page).
 */
export function resumeOnUserGesture(context: AudioContext, target: EventTarget = document): GestureResume {
  let cancel = () => undefined as void;
  const resumed = new Promise<void>((resolve, reject) => {
    if (context.state === 'running') {
      resolve();
      return;
    }
    if (context.state === 'closed') {
      reject(new LipSyncWebError('the AudioContext is closed', 'context-closed'));
      return;
    }
    const onGesture = () => {
      context.resume().then(
        () => {
          if (context.state === 'running') {
            remove();
            resolve();
          }
        },
        (error: unknown) => {
          remove();
          reject(
            new LipSyncWebError(`the AudioContext could not resume (${String(error)})`, 'context-suspended', error),
          );
        },
      );
    };
    const onState = () => {
      if (context.state === 'running') {
        remove();
        resolve();
      } else if (context.state === 'closed') {
        remove();
        reject(new LipSyncWebError('the AudioContext is closed', 'context-closed'));
      }
    };
    const remove = () => {
      for (const type of GESTURE_EVENTS) target.removeEventListener(type, onGesture, true);
      context.removeEventListener('statechange', onState);
    };
    for (const type of GESTURE_EVENTS) target.addEventListener(type, onGesture, true);
    context.addEventListener('statechange', onState);
    cancel = remove;
  });
  return { resumed, cancel: () => cancel() };
}

/**
 * Creates an AudioContext for callers that have none: the one place the library makes a
 * context, and only when asked. Prefer passing your application's context to `createLipSync`.
 *
 * @param options - Passed to the AudioContext constructor; default `{ latencyHint: 'interactive' }`.
 * @throws {@link LipSyncWebError} `not-supported` where Web Audio is missing.
 */
export function createAudioContext(options: AudioContextOptions = {}): AudioContext {
  const Constructor =
    (globalThis as { AudioContext?: typeof AudioContext }).AudioContext ??
    (globalThis as { webkitAudioContext?: typeof AudioContext }).webkitAudioContext;
  if (!Constructor) throw new LipSyncWebError('this browser has no Web Audio API', 'not-supported');
  return new Constructor({ latencyHint: 'interactive', ...options });
}
