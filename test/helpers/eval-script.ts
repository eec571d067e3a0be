import { spawnSync } from 'node:child_process';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';
import type { CliRun } from './cli.js';

/** The repository's root folder. */
export const ROOT = fileURLToPath(new URL('../..', import.meta.url));

/**
 * Runs one of the eval's TypeScript entry points (`eval/run.ts`, `eval/real-voices.ts`, …) the way its npm script
 * does, through `scripts/run-ts.mjs`, from the repository's root, to completion.
 *
 * @param entry - The entry point, relative to the root.
 * @param args - Its command-line arguments.
 */
export function runEvalScript(entry: string, args: string[]): CliRun {
  const result = spawnSync(process.execPath, [join(ROOT, 'scripts/run-ts.mjs'), entry, ...args], {
    cwd: ROOT,
    encoding: 'utf8',
    timeout: 120_000,
    // A hung run must fail the test, not hang the suite.
    killSignal: 'SIGKILL',
  });
  if (result.error) throw result.error;
  return { status: result.status, stdout: result.stdout, stderr: result.stderr };
}
