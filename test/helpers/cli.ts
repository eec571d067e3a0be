import { spawn, spawnSync, type ChildProcess } from 'node:child_process';
import { existsSync, mkdtempSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';

/** The built command; `npm test` builds before vitest runs. */
export const CLI = fileURLToPath(new URL('../../dist/cli/main.js', import.meta.url));

/** What a finished run of the command gave. */
export interface CliRun {
  status: number | null;
  stdout: string;
  stderr: string;
}

/** Longest a single run may take before the test calls it a hang, in ms. */
export const HANG_TIMEOUT_MS = 60_000;

function assertBuilt(): void {
  if (!existsSync(CLI)) throw new Error(`${CLI} is missing: run "npm run build" first (npm test does)`);
}

/** Runs `node dist/cli/main.js ...args` to completion. */
export function runCli(args: string[], options: { cwd?: string; input?: string | Buffer } = {}): CliRun {
  assertBuilt();
  const result = spawnSync(process.execPath, [CLI, ...args], {
    cwd: options.cwd,
    input: options.input,
    encoding: 'utf8',
    timeout: HANG_TIMEOUT_MS,
    // A process hung in native code does not answer SIGTERM; the test must fail, not hang the suite.
    killSignal: 'SIGKILL',
    maxBuffer: 256 * 1024 * 1024,
  });
  if (result.error) throw result.error;
  return { status: result.status, stdout: result.stdout, stderr: result.stderr };
}

/**
 * Runs the command and calls `onStderrLine` for each stderr line as it arrives (for tests that act
 * during a batch, e.g. delete a file or send a signal once the batch has started).
 */
export function runCliStreaming(
  args: string[],
  onStderrLine: (line: string, child: ChildProcess) => void,
): Promise<CliRun> {
  assertBuilt();
  return new Promise((resolve, reject) => {
    const child = spawn(process.execPath, [CLI, ...args], { stdio: ['ignore', 'pipe', 'pipe'] });
    let stdout = '';
    let stderr = '';
    let pending = '';
    const timer = setTimeout(() => child.kill('SIGKILL'), HANG_TIMEOUT_MS);
    child.stdout.setEncoding('utf8').on('data', (chunk: string) => (stdout += chunk));
    child.stderr.setEncoding('utf8').on('data', (chunk: string) => {
      stderr += chunk;
      pending += chunk;
      let newline;
      while ((newline = pending.indexOf('\n')) >= 0) {
        onStderrLine(pending.slice(0, newline), child);
        pending = pending.slice(newline + 1);
      }
    });
    child.on('error', reject);
    child.on('close', (status) => {
      clearTimeout(timer);
      resolve({ status, stdout, stderr });
    });
  });
}

/** A new empty folder under the system's temporary folder. */
export function scratchDir(): string {
  return mkdtempSync(join(tmpdir(), 'lipsync-cli-'));
}
