/**
 * The prefix of every message this library throws or logs, so that a user can tell
 * our errors from the application's own.
 */
export const ERROR_PREFIX = 'lipsync-live: ';

/**
 * The codes of the {@link LipSyncError}s the core and `lipsync-live/three` throw (the live node's codes, which
 * include these, are `WEB_ERROR_CODES` in `lipsync-live/web`):
 *
 * - `invalid-option`: an option or an argument is out of range or of the wrong type (the default code).
 * - `invalid-rig`: a rig name or a custom rig mapping is not valid.
 * - `no-rig`: the model has none of the morph targets or expressions the rig names (`lipsync-live/three`).
 */
export const CORE_ERROR_CODES = ['invalid-option', 'invalid-rig', 'no-rig'] as const;

/** One of {@link CORE_ERROR_CODES}. */
export type CoreErrorCode = (typeof CORE_ERROR_CODES)[number];

/**
 * An error raised for invalid options or input. Its message starts with
 * {@link ERROR_PREFIX} and says what was expected and what was received.
 */
export class LipSyncError extends Error {
  /** A stable machine-readable code: one of {@link CORE_ERROR_CODES}, or of `WEB_ERROR_CODES` on the web path. */
  readonly code: string;

  /**
   * @param message - What went wrong, without the prefix (it is added here).
   * @param code - A stable machine-readable code; default `invalid-option`.
   */
  constructor(message: string, code = 'invalid-option') {
    super(ERROR_PREFIX + message);
    this.name = 'LipSyncError';
    this.code = code;
  }
}
