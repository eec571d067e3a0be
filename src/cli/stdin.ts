import type { Writable } from 'node:stream';
import { JsonlLines } from '../core/formats/index.js';
import { RIGS } from '../core/rigs.js';
import { analyzeStream, type RawPcmLayout } from './analyze.js';
import { InputError } from './decode.js';
import { writeTrack, type Job, type JobResult, type JobSettings } from './job.js';

/** How standard input is named in messages and progress. */
export const STDIN_NAME = 'standard input';

/**
 * Runs `lipsync analyze -`: analyses standard input as it arrives. With `-f jsonl` and no `-o`, each output frame's
 * line is written to `stdout` as soon as the frame is decided (one `write` per whole line, so a reader never sees
 * half a line, also when the stream fails later); every other format, and `-o`, is written once the stream has
 * ended, like a file's result. Never throws.
 *
 * @param input - The bytes of standard input.
 * @param output - `-o` path, or `null` for standard output.
 * @param raw - The `--raw` layout, or `null` for a WAV stream.
 * @param settings - Analysis and format settings.
 * @param stdout - Standard output.
 */
export async function runStdin(
  input: AsyncIterable<Uint8Array>,
  output: string | null,
  raw: RawPcmLayout | null,
  settings: JobSettings,
  stdout: Writable,
): Promise<JobResult> {
  const job: Job = { input: STDIN_NAME, output };
  const streamed = settings.format === 'jsonl' && output === null;
  let writeError: unknown = null;
  let onOutputFrame;
  if (streamed) {
    const lines = new JsonlLines(RIGS[settings.rig]);
    const frameRate = settings.frameRate;
    onOutputFrame = (index: number, weights: Parameters<JsonlLines['line']>[1]): void => {
      if (writeError === null) stdout.write(lines.line(index / frameRate, weights));
    };
    stdout.once('error', (error) => (writeError = error));
  }
  let track;
  try {
    track = await analyzeStream(input, settings, raw, onOutputFrame);
  } catch (error) {
    const problem = error instanceof InputError ? error.message : `cannot analyse: ${(error as Error).message}`;
    return { ok: false, message: `lipsync-live: ${STDIN_NAME}: ${problem}` };
  }
  if (!streamed) return writeTrack(job, settings, track, stdout);
  if (writeError !== null) {
    const code = (writeError as { code?: string }).code ?? (writeError as Error).message;
    return { ok: false, message: `lipsync-live: ${STDIN_NAME}: cannot write to standard output (${code})` };
  }
  return { ok: true, output: null, duration: track.metadata.duration };
}
