/**
 * The prefix of every message this library throws or logs, so that a user can tell
 * our errors from the application's own.
 */
export const ERROR_PREFIX = 'lipsync-live: ';

/**
 * An error raised for invalid options or input. Its message starts with
 * {@link ERROR_PREFIX} and says what was expected and what was received.
 */
export class LipSyncError extends Error {
  /** A stable machine-readable code, e.g. `invalid-option`. */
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
