#!/usr/bin/env node
/**
 * The `lipsync` command: bakes lip-sync tracks from audio files. Data goes to stdout (or files),
 * diagnostics and progress to stderr. Exit codes: 0 all inputs done, 1 some failed, 2 usage error.
 */
import { readFileSync, readdirSync, unlinkSync } from 'node:fs';
import { dirname, join } from 'node:path';
import { availableParallelism } from 'node:os';
import { EXPORTERS } from '../core/formats/index.js';
import { UsageError, helpText, parseCommandLine, type AnalyzeCommand } from './args.js';
import { runBatch } from './batch.js';
import { temporaryPrefix, type Job, type JobSettings } from './job.js';
import { STDIN_NAME, runStdin } from './stdin.js';
import { planJobs } from './inputs.js';
import { BarReporter, MachineReporter, PlainReporter, type Reporter } from './progress.js';

/** Exit code when every input was processed. */
const EXIT_OK = 0;
/** Exit code when at least one input failed (the others were still processed). */
const EXIT_SOME_FAILED = 1;
/** Exit code for a command line that cannot run. */
const EXIT_USAGE = 2;

function version(): string {
  const manifest = JSON.parse(readFileSync(new URL('../../package.json', import.meta.url), 'utf8')) as {
    version: string;
  };
  return manifest.version;
}

const writeErr = (text: string): void => {
  process.stderr.write(text);
};

/** Removes the temporary files this process was writing for the jobs' outputs (any thread). */
function removeTemporaries(jobs: readonly Job[]): void {
  const folders = new Map<string, Set<string>>();
  for (const job of jobs) {
    if (job.output === null) continue;
    const prefixes = folders.get(dirname(job.output)) ?? new Set<string>();
    prefixes.add(temporaryPrefix(job.output));
    folders.set(dirname(job.output), prefixes);
  }
  for (const [folder, prefixes] of folders) {
    let names: string[];
    try {
      names = readdirSync(folder);
    } catch {
      continue;
    }
    for (const name of names) {
      if (!name.endsWith('.tmp') || ![...prefixes].some((prefix) => name.startsWith(prefix))) continue;
      try {
        unlinkSync(join(folder, name));
      } catch {
        // Already renamed or removed by the thread that wrote it.
      }
    }
  }
}

/** On Ctrl-C or SIGTERM: no partial output stays behind; exit 128 + the signal number. */
function exitCleanlyOnSignals(jobs: readonly Job[]): void {
  const signals: [NodeJS.Signals, number][] = [
    ['SIGINT', 130],
    ['SIGTERM', 143],
  ];
  for (const [signal, code] of signals) {
    process.once(signal, () => {
      removeTemporaries(jobs);
      writeErr(`\nlipsync-live: interrupted (${signal}); unfinished outputs were not written\n`);
      process.exit(code);
    });
  }
}

function chooseReporter(command: AnalyzeCommand): Reporter {
  if (command.machineReadable) return new MachineReporter(writeErr);
  if (!command.quiet && process.stderr.isTTY) return new BarReporter(writeErr, process.stderr.columns || 80);
  return new PlainReporter(writeErr);
}

/** `lipsync analyze -`: one job, standard input, analysed as it arrives (see {@link runStdin}). */
async function analyzeStdin(
  output: string | null,
  raw: AnalyzeCommand['raw'],
  settings: JobSettings,
  reporter: Reporter,
): Promise<number> {
  const job: Job = { input: STDIN_NAME, output };
  exitCleanlyOnSignals([job]);
  reporter.start([job], 1);
  const result = await runStdin(process.stdin, output, raw, settings, process.stdout);
  reporter.done(0, result);
  reporter.finish(result.ok ? 1 : 0, result.ok ? 0 : 1);
  return result.ok ? EXIT_OK : EXIT_SOME_FAILED;
}

async function main(argv: readonly string[]): Promise<number> {
  const cores = availableParallelism();
  let command;
  try {
    command = parseCommandLine(argv, cores);
  } catch (error) {
    if (error instanceof UsageError) {
      writeErr(`lipsync-live: ${error.message}\nTry 'lipsync --help'.\n`);
      return EXIT_USAGE;
    }
    throw error;
  }
  if (command.command === 'help') {
    process.stdout.write(helpText(cores));
    return EXIT_OK;
  }
  if (command.command === 'version') {
    process.stdout.write(`lipsync-live ${version()}\n`);
    return EXIT_OK;
  }
  const settings = {
    engine: command.engine,
    frameRate: command.frameRate,
    causal: command.causal,
    generator: `lipsync-live ${version()}`,
    format: command.format,
    rig: command.rig,
    extendedShapes: command.extendedShapes,
  };
  if (command.stdin) return analyzeStdin(command.output, command.raw, settings, chooseReporter(command));
  const exporter = EXPORTERS[command.format];
  const plan = await planJobs(command.inputs, {
    output: command.output,
    outDir: command.outDir,
    extension: exporter.extension,
  });
  if (plan.usage !== null) {
    writeErr(`lipsync-live: ${plan.usage}\nTry 'lipsync --help'.\n`);
    return EXIT_USAGE;
  }
  const reporter = chooseReporter(command);
  exitCleanlyOnSignals(plan.jobs);
  for (const failure of plan.failures) reporter.failure(failure);
  const summary = await runBatch(plan.jobs, settings, command.jobs, reporter, process.stdout);
  const failed = summary.failed + plan.failures.length;
  reporter.finish(summary.succeeded, failed);
  return failed > 0 ? EXIT_SOME_FAILED : EXIT_OK;
}

process.stdout.on('error', (error: NodeJS.ErrnoException) => {
  // A closed pipe (`lipsync … | head`) is the reader's choice, not a failure worth a trace.
  if (error.code === 'EPIPE') process.exit(EXIT_OK);
  writeErr(`lipsync-live: cannot write to standard output (${error.code ?? error.message})\n`);
  process.exit(EXIT_SOME_FAILED);
});

/**
 * Exits as soon as standard output has taken the last bytes, rather than letting the event loop run dry: Node 20's
 * shutdown can deadlock in NodePlatform::DrainTasks after WebAssembly work (the MP3/Ogg/Opus/FLAC decoders) —
 * nodejs/node#54918 — and then hangs with SIGTERM unanswered (seen once in a fresh-clone test run on an MP3).
 */
function exitWhenFlushed(code: number): void {
  process.exitCode = code;
  process.stdout.write('', () => process.exit(code));
}

main(process.argv.slice(2)).then(exitWhenFlushed, (error: unknown) => {
  writeErr(`lipsync-live: internal error: ${(error as Error)?.message ?? String(error)}\n`);
  exitWhenFlushed(EXIT_SOME_FAILED);
});
