// The demo's dev server started as the README starts it, `npm start`, for the tests and the screenshot script:
// on a free port instead of 5173 (a user's demo may be running there), in its own process group, ended whole.
// Node only; not part of the page.
import { spawn, type ChildProcess } from 'node:child_process';
import { createServer } from 'node:net';
import { fileURLToPath } from 'node:url';

/** A running `npm start`. */
export interface DemoDevServer {
  /** `http://127.0.0.1:<port>`; the page is at `${origin}/`. */
  origin: string;
  /** What npm and Vite printed so far. */
  output(): string;
  /** Ends npm, its shell and Vite (SIGTERM, then SIGKILL); throws if a process of the group survives. */
  close(): Promise<void>;
}

const sleep = (ms: number) => new Promise((resolve) => setTimeout(resolve, ms));

/** A free TCP port on the loopback address, from the ephemeral range (so never 5173). */
async function freePort(): Promise<number> {
  const probe = createServer();
  await new Promise<void>((resolve) => probe.listen(0, '127.0.0.1', resolve));
  const address = probe.address();
  await new Promise<void>((resolve) => probe.close(() => resolve()));
  if (typeof address !== 'object' || !address) throw new Error('lipsync-live demo: no free port');
  return address.port;
}

/** Whether any process of the group led by `pid` is alive. */
function groupAlive(pid: number): boolean {
  try {
    process.kill(-pid, 0);
    return true;
  } catch {
    return false;
  }
}

async function killGroup(child: ChildProcess): Promise<void> {
  const pid = child.pid;
  if (pid === undefined) return;
  for (const signal of ['SIGTERM', 'SIGKILL'] as const) {
    if (!groupAlive(pid)) return;
    try {
      process.kill(-pid, signal);
    } catch {
      return;
    }
    for (let waited = 0; waited < 5000 && groupAlive(pid); waited += 100) await sleep(100);
  }
  if (groupAlive(pid)) throw new Error(`lipsync-live demo: the dev server's process group ${pid} survived SIGKILL`);
}

/**
 * Runs `npm start -- --port <free port> --strictPort` in `root` and resolves once the demo page is served.
 * `--strictPort` makes Vite fail rather than move to another port, so the page at `origin` is this server's;
 * a port taken in between is retried twice with another one.
 *
 * @param options.watch - false sets `LIPSYNC_DEMO_WATCH=0` (no file watching: an edit elsewhere in the working
 *   tree does not reload the page); default true, as a user runs it.
 * @param options.root - the repository; default the one this file is in.
 */
export async function startDemoDevServer(options: { watch?: boolean; root?: string } = {}): Promise<DemoDevServer> {
  const root = options.root ?? fileURLToPath(new URL('..', import.meta.url));
  let failure = '';
  for (let attempt = 0; attempt < 3; attempt++) {
    const port = await freePort();
    const origin = `http://127.0.0.1:${port}`;
    const child = spawn('npm', ['start', '--', '--port', String(port), '--strictPort'], {
      cwd: root,
      env: options.watch === false ? { ...process.env, LIPSYNC_DEMO_WATCH: '0' } : process.env,
      detached: true,
      stdio: ['ignore', 'pipe', 'pipe'],
    });
    let output = '';
    child.stdout?.on('data', (chunk: Buffer) => (output += chunk.toString()));
    child.stderr?.on('data', (chunk: Buffer) => (output += chunk.toString()));
    let exited = false;
    child.on('exit', () => (exited = true));
    const started = Date.now();
    while (!exited && Date.now() - started < 60_000) {
      try {
        const response = await fetch(`${origin}/`);
        if (response.ok && (await response.text()).includes('<title>lipsync-live demo</title>')) {
          return { origin, output: () => output, close: () => killGroup(child) };
        }
      } catch {
        // Not listening yet.
      }
      await sleep(200);
    }
    await killGroup(child);
    failure = `npm start on port ${port} ${exited ? 'exited' : 'did not serve the demo within 60 s'}:\n${output}`;
  }
  throw new Error(`lipsync-live demo: ${failure}`);
}
