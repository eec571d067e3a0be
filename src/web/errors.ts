import { LipSyncError } from '../core/errors.js';

/**
 * The states a live session can fail or pause in, each a stable code the UI can switch on.
 *
 * - `insecure-context`: the page is not a secure context (https or localhost), so there is no microphone and no AudioWorklet.
 * - `permission-denied`: the user or a policy refused the microphone.
 * - `no-input-device`: no microphone matches (none plugged in, or the chosen deviceId is gone).
 * - `device-in-use`: the device exists but the system would not open it (another application holds it, OS privacy setting).
 * - `track-ended`: the input track ended mid-session (device unplugged, remote peer left, track stopped).
 * - `context-suspended`: the AudioContext is suspended, usually by the autoplay policy until a user gesture.
 * - `context-closed`: the AudioContext was closed; the node cannot run any more.
 * - `worklet-unavailable`: AudioWorklet is missing or its module failed to load; the node runs the `analyser` backend instead.
 * - `silent-input`: a source that should be sounding (a microphone, a playing media element) has delivered exact zeros
 *   for `silenceTimeout` seconds: a muted microphone, or a cross-origin media element without CORS. Never reported
 *   before a source is attached; the `cleared` event says when it no longer holds.
 * - `not-supported`: the browser lacks an API this call needs.
 * - `load-failed`: fetching or decoding audio failed.
 * - `bad-chunk`: a chunk pushed into a PCM stream is not audio it can take: not an ArrayBuffer, a typed array or a
 *   DataView, a byte length that is not a whole number of frames (an odd length for 16-bit samples), non-finite float
 *   samples, or base64 that does not decode. Thrown by `push`, never emitted.
 * - `stream-ended`: audio was pushed into a PCM stream after its `end()` or `dispose()`. Thrown, never emitted.
 * - `disposed`: a method was called on a node after `LipSyncNode.dispose()`; thrown (as a `LipSyncError`), never
 *   emitted as an `error` event.
 *
 * The core's codes (`invalid-option`, `invalid-rig`, `no-rig`) are `CORE_ERROR_CODES` of the main entry; the web path
 * throws `invalid-option` too.
 */
export const WEB_ERROR_CODES = [
  'insecure-context',
  'permission-denied',
  'no-input-device',
  'device-in-use',
  'track-ended',
  'context-suspended',
  'context-closed',
  'worklet-unavailable',
  'silent-input',
  'not-supported',
  'load-failed',
  'bad-chunk',
  'stream-ended',
  'disposed',
] as const;

/** One of {@link WEB_ERROR_CODES}. */
export type WebErrorCode = (typeof WEB_ERROR_CODES)[number];

/**
 * An error of the live browser path: a message for people (prefixed `lipsync-live: `) and a
 * {@link WebErrorCode} for code. The original browser error, if any, is in `cause`.
 */
export class LipSyncWebError extends LipSyncError {
  /** What went wrong, as a stable code. */
  declare readonly code: WebErrorCode;

  /**
   * @param message - What went wrong and what to do, without the prefix.
   * @param code - The state code.
   * @param cause - The underlying error, if any.
   */
  constructor(message: string, code: WebErrorCode, cause?: unknown) {
    super(message, code);
    this.name = 'LipSyncWebError';
    if (cause !== undefined) this.cause = cause;
  }
}

function errorName(error: unknown): string {
  return typeof error === 'object' && error !== null && 'name' in error ? String(error.name) : '';
}

/**
 * Translates a `getUserMedia` rejection into a {@link LipSyncWebError} with a message a person can act on.
 *
 * @param error - What `getUserMedia` rejected with.
 */
export function microphoneError(error: unknown): LipSyncWebError {
  switch (errorName(error)) {
    case 'NotAllowedError':
    case 'PermissionDeniedError':
      return new LipSyncWebError(
        'microphone permission was denied; allow the microphone for this site (address bar) and try again',
        'permission-denied',
        error,
      );
    case 'SecurityError':
      return new LipSyncWebError(
        'the microphone is blocked by the page security policy (secure context or Permissions-Policy "microphone")',
        'insecure-context',
        error,
      );
    case 'NotFoundError':
    case 'DevicesNotFoundError':
    case 'OverconstrainedError':
      return new LipSyncWebError(
        'no microphone was found (none connected, or the chosen device is gone); connect one or pick another device',
        'no-input-device',
        error,
      );
    case 'NotReadableError':
    case 'TrackStartError':
    case 'AbortError':
      return new LipSyncWebError(
        'the microphone could not be opened: another application may be using it, or the system blocks access',
        'device-in-use',
        error,
      );
    default:
      return new LipSyncWebError(`the microphone could not be opened (${String(error)})`, 'device-in-use', error);
  }
}
