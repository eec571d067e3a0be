import { randomBytes } from 'node:crypto';
import { createWriteStream } from 'node:fs';
import { mkdir, rename, stat, unlink } from 'node:fs/promises';
import { basename, dirname, join } from 'node:path';
import type { Writable } from 'node:stream';
import { EXPORTERS, type FormatName, type LipTrack } from '../core/formats/index.js';
import { RIGS, type RigName } from '../core/rigs.js';
import { analyzeFile, type AnalyzeSettings } from './analyze.js';
import { InputError } from './decode.js';

/** Everything a job needs besides its paths; plain data, so it crosses into worker threads. */
export interface JobSettings extends AnalyzeSettings {
  /** Output format. */
  readonly format: FormatName;
  /** Rig whose channels are written. */
  readonly rig: RigName;
  /** Extended Rhubarb shapes to use, a subset of `GHX` (the Rhubarb formats only). */
  readonly extendedShapes: string;
}

/** One input and where its result goes (`null`: standard output). */
export interface Job {
  /** The input path as the user gave it (or as found in a folder). */
  readonly input: string;
  /** The output path, or `null` for standard output. */
  readonly output: string | null;
}

/** How a job ended. */
export type JobResult = { ok: true; output: string | null; duration: number } | { ok: false; message: string };

/** Maps a Node file-system error met while writing to a short human message. */
export function describeWriteError(error: unknown): string {
  const code = (error as { code?: string }).code;
  const known: Record<string, string> = {
    ENOTDIR: 'a part of the path is not a folder',
    EACCES: 'permission denied',
    EPERM: 'permission denied',
    EISDIR: 'the output path is a folder',
    ENOSPC: 'no space left on the device',
    EROFS: 'read-only file system',
    ENOENT: 'the folder does not exist',
  };
  return (code && known[code]) ?? (code ? `error ${code}` : String((error as Error).message ?? error));
}

async function writeChunks(stream: Writable, chunks: Iterable<string>): Promise<void> {
  for (const chunk of chunks) {
    if (!stream.write(chunk)) {
      await new Promise<void>((resolve, reject) => {
        const onError = (error: Error): void => {
          stream.off('drain', onDrain);
          reject(error);
        };
        const onDrain = (): void => {
          stream.off('error', onError);
          resolve();
        };
        stream.once('drain', onDrain);
        stream.once('error', onError);
      });
    }
  }
}

/**
 * The start of the name of every temporary file this process (any of its threads) writes for `path`,
 * so that an interrupted run can find and remove its own temporaries and nobody else's.
 */
export function temporaryPrefix(path: string): string {
  return `.${basename(path)}.${process.pid}-`;
}

/**
 * Writes the chunks to a temporary file beside `path` and renames it into place only when every
 * byte is written, so a failure never leaves a partial output under the real name. An existing
 * path that is not a regular file (a device such as `/dev/null`, a FIFO) is written in place.
 */
export async function writeAtomically(path: string, chunks: Iterable<string>): Promise<void> {
  const existing = await stat(path).catch(() => null);
  if (existing !== null && existing.isDirectory()) throw Object.assign(new Error('is a folder'), { code: 'EISDIR' });
  if (existing !== null && !existing.isFile()) {
    // A device or a pipe (`-o /dev/null`, a FIFO) is written in place: renaming over it would replace it.
    await writeInPlace(path, chunks);
    return;
  }
  const folder = dirname(path);
  try {
    await mkdir(folder, { recursive: true });
  } catch (error) {
    // mkdir -p over a file reports EEXIST: the same problem as ENOTDIR, said the same way.
    if ((error as { code?: string }).code === 'EEXIST')
      throw Object.assign(new Error('not a folder'), { code: 'ENOTDIR' });
    throw error;
  }
  const temporary = join(folder, `${temporaryPrefix(path)}${randomBytes(4).toString('hex')}.tmp`);
  const stream = createWriteStream(temporary, { flags: 'wx' });
  try {
    await new Promise<void>((resolve, reject) => {
      stream.once('open', () => resolve());
      stream.once('error', reject);
    });
    await writeChunks(stream, chunks);
    await new Promise<void>((resolve, reject) => {
      stream.once('error', reject);
      stream.end(() => resolve());
    });
    await rename(temporary, path);
  } catch (error) {
    stream.destroy();
    await unlink(temporary).catch(() => undefined);
    throw error;
  }
}

async function writeInPlace(path: string, chunks: Iterable<string>): Promise<void> {
  const stream = createWriteStream(path, { flags: 'w' });
  try {
    await new Promise<void>((resolve, reject) => {
      stream.once('open', () => resolve());
      stream.once('error', reject);
    });
    await writeChunks(stream, chunks);
    await new Promise<void>((resolve, reject) => {
      stream.once('error', reject);
      stream.end(() => resolve());
    });
  } finally {
    stream.destroy();
  }
}

/**
 * Analyses one input and writes its output. Never throws: every failure becomes a one-line message
 * `lipsync-live: <input>: <problem>`.
 *
 * @param job - Input and output paths.
 * @param settings - Analysis and format settings.
 * @param stdout - Where a `null` output goes.
 * @param onProgress - Fraction in [0, 1] of the input read.
 */
export async function runJob(
  job: Job,
  settings: JobSettings,
  stdout: Writable | null,
  onProgress?: (fraction: number) => void,
): Promise<JobResult> {
  const fail = (problem: string): JobResult => ({ ok: false, message: `lipsync-live: ${job.input}: ${problem}` });
  let analyzed;
  try {
    analyzed = await analyzeFile(job.input, settings, (read, total) =>
      onProgress?.(total > 0 ? Math.min(1, read / total) : 1),
    );
  } catch (error) {
    if (error instanceof InputError) return fail(error.message);
    return fail(`cannot analyse: ${(error as Error).message ?? String(error)}`);
  }
  return writeTrack(job, settings, analyzed.track, stdout);
}

/**
 * Writes a finished track where the job says: standard output, or its file (atomically). Never throws.
 *
 * @param job - Where the result goes (`input` names it in messages).
 * @param settings - Format and rig.
 * @param track - The analysed track.
 * @param stdout - Where a `null` output goes.
 */
export async function writeTrack(
  job: Job,
  settings: JobSettings,
  track: LipTrack,
  stdout: Writable | null,
): Promise<JobResult> {
  const fail = (problem: string): JobResult => ({ ok: false, message: `lipsync-live: ${job.input}: ${problem}` });
  const exporter = EXPORTERS[settings.format];
  const chunks = exporter.export(track, {
    rigName: settings.rig,
    rig: RIGS[settings.rig],
    mouthCues: { extendedShapes: settings.extendedShapes },
  });
  if (job.output === null) {
    if (stdout === null) return fail('no standard output in a worker');
    try {
      await writeChunks(stdout, chunks);
    } catch (error) {
      return fail(`cannot write to standard output (${(error as { code?: string }).code ?? (error as Error).message})`);
    }
    return { ok: true, output: null, duration: track.metadata.duration };
  }
  try {
    await writeAtomically(job.output, chunks);
  } catch (error) {
    return fail(`cannot write ${job.output}: ${describeWriteError(error)}`);
  }
  return { ok: true, output: job.output, duration: track.metadata.duration };
}
