import { readdir, stat } from 'node:fs/promises';
import { basename, extname, join, relative } from 'node:path';
import { AUDIO_EXTENSIONS, describeFsError } from './decode.js';
import type { Job } from './job.js';

/** The jobs of a command line, and the inputs that were bad before any analysis. */
export interface Plan {
  /** One job per audio file, in the order given (folders sorted by path). */
  readonly jobs: Job[];
  /** One `lipsync-live: <input>: <problem>` line per unusable input (missing, folder without audio, output clash). */
  readonly failures: string[];
}

/** Where outputs go: standard output, one file, one folder, or beside each input. */
export interface OutputChoice {
  /** `-o` path or `null`. */
  readonly output: string | null;
  /** `--out-dir` path or `null`. */
  readonly outDir: string | null;
  /** The format's file suffix, e.g. `.csv`. */
  readonly extension: string;
}

function isAudioName(name: string): boolean {
  return (AUDIO_EXTENSIONS as readonly string[]).includes(extname(name).toLowerCase());
}

function withoutExtension(path: string): string {
  const extension = extname(path);
  return extension ? path.slice(0, -extension.length) : path;
}

async function audioFilesUnder(folder: string): Promise<string[]> {
  const found: string[] = [];
  const entries = await readdir(folder, { withFileTypes: true, recursive: true });
  for (const entry of entries) {
    if (entry.isFile() && isAudioName(entry.name)) found.push(join(entry.parentPath ?? entry.path, entry.name));
  }
  return found.sort();
}

/**
 * Expands files and folders into jobs and decides each output path. An input that is missing, or a
 * folder with no audio file, becomes a failure line; the rest still run.
 * A usage problem (`-o` with several inputs) comes back in `usage` rather than as an exception.
 */
export async function planJobs(
  inputs: readonly string[],
  choice: OutputChoice,
): Promise<Plan & { usage: string | null }> {
  const failures: string[] = [];
  const found: { input: string; relativeBase: string; fromFolder: boolean }[] = [];
  for (const input of inputs) {
    let info;
    try {
      info = await stat(input);
    } catch (error) {
      failures.push(`lipsync-live: ${input}: ${describeFsError(error)}`);
      continue;
    }
    if (info.isDirectory()) {
      let files: string[];
      try {
        files = await audioFilesUnder(input);
      } catch (error) {
        failures.push(`lipsync-live: ${input}: ${describeFsError(error)}`);
        continue;
      }
      if (files.length === 0) {
        failures.push(`lipsync-live: ${input}: no audio files (${AUDIO_EXTENSIONS.join(' ')}) in this folder`);
      }
      for (const file of files)
        found.push({ input: file, relativeBase: withoutExtension(relative(input, file)), fromFolder: true });
    } else {
      found.push({ input, relativeBase: withoutExtension(basename(input)), fromFolder: false });
    }
  }
  const single = inputs.length === 1 && found.length === 1 && !(found[0] as { fromFolder: boolean }).fromFolder;
  // One input named (a file, even a missing one, or a folder holding one file) may go to -o; a missing file is then
  // reported as not found like any other, not as a usage error.
  if (choice.output !== null && (inputs.length > 1 || found.length > 1)) {
    return { jobs: [], failures, usage: '-o/--output takes a single input file; use --out-dir for several' };
  }
  const jobs: Job[] = [];
  const owners = new Map<string, string>();
  for (const file of found) {
    let output: string | null;
    if (choice.output !== null) output = choice.output;
    else if (choice.outDir !== null) output = join(choice.outDir, file.relativeBase + choice.extension);
    else if (single && failures.length === 0) output = null;
    else output = withoutExtension(file.input) + choice.extension;
    if (output !== null) {
      const owner = owners.get(output);
      if (owner !== undefined) {
        failures.push(`lipsync-live: ${file.input}: its output ${output} would overwrite the output of ${owner}`);
        continue;
      }
      owners.set(output, file.input);
    }
    jobs.push({ input: file.input, output });
  }
  return { jobs, failures, usage: null };
}
