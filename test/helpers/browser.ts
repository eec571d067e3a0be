import { createServer, type Server } from 'node:http';
import { readFile } from 'node:fs/promises';
import { extname, join, normalize } from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium, type Browser, type LaunchOptions } from 'playwright-core';
import { build } from 'esbuild';

/** The Debian Chromium binary; no test tool downloads a browser of its own here. */
export const CHROMIUM_PATH = process.env['CHROMIUM_PATH'] ?? '/usr/bin/chromium';

/** Flags for headless audio in a closed network. */
export const CHROMIUM_ARGS = [
  '--no-sandbox',
  '--disable-gpu',
  '--disable-background-networking',
  '--disable-component-update',
  '--disable-sync',
  '--no-first-run',
  '--autoplay-policy=no-user-gesture-required',
  '--use-fake-ui-for-media-stream',
  '--use-fake-device-for-media-stream',
];

/** Launches headless Chromium with the audio flags plus `extraArgs`. */
export async function launchChromium(extraArgs: string[] = [], options: LaunchOptions = {}): Promise<Browser> {
  return chromium.launch({
    executablePath: CHROMIUM_PATH,
    headless: true,
    args: [...CHROMIUM_ARGS, ...extraArgs],
    ...options,
  });
}

/** Repository root on disk. */
export const REPO_ROOT = fileURLToPath(new URL('../../', import.meta.url));

const MIME: Record<string, string> = {
  '.html': 'text/html; charset=utf-8',
  '.js': 'text/javascript; charset=utf-8',
  '.mjs': 'text/javascript; charset=utf-8',
  '.json': 'application/json',
  '.wav': 'audio/wav',
  '.glb': 'model/gltf-binary',
  '.svg': 'image/svg+xml',
  '.png': 'image/png',
};

/** A static server on 127.0.0.1 for test pages. */
export interface TestServer {
  /** Origin such as `http://127.0.0.1:40123`. */
  origin: string;
  /** Serves `body` at `path` (e.g. `/page.html`). */
  route(path: string, body: string | Buffer, type?: string): void;
  close(): Promise<void>;
}

/**
 * Starts a server that answers routed paths first, then files under the repository root.
 * Bound to the loopback address only.
 */
export async function startServer(headers: Record<string, string> = {}): Promise<TestServer> {
  const routes = new Map<string, { body: string | Buffer; type: string }>();
  const server: Server = createServer((request, response) => {
    const path = decodeURIComponent(new URL(request.url ?? '/', 'http://x').pathname);
    const send = (status: number, body: string | Buffer, type: string) => {
      response.writeHead(status, { 'content-type': type, 'cache-control': 'no-store', ...headers });
      response.end(body);
    };
    const routed = routes.get(path);
    if (routed) return send(200, routed.body, routed.type);
    const file = normalize(join(REPO_ROOT, path));
    if (!file.startsWith(REPO_ROOT)) return send(403, 'forbidden', 'text/plain');
    readFile(file).then(
      (body) => send(200, body, MIME[extname(file)] ?? 'application/octet-stream'),
      () => send(404, 'not found', 'text/plain'),
    );
  });
  await new Promise<void>((resolve) => server.listen(0, '127.0.0.1', resolve));
  const address = server.address();
  const port = typeof address === 'object' && address ? address.port : 0;
  return {
    origin: `http://127.0.0.1:${port}`,
    route(path, body, type) {
      routes.set(path, { body, type: type ?? MIME[extname(path)] ?? 'text/plain' });
    },
    close: () => new Promise<void>((resolve) => server.close(() => resolve())),
  };
}

/** Bundles a TypeScript/JavaScript entry (from the repository) into one browser ESM file. */
export async function bundle(entry: string): Promise<string> {
  const result = await build({
    entryPoints: [join(REPO_ROOT, entry)],
    bundle: true,
    format: 'esm',
    platform: 'browser',
    target: 'es2022',
    write: false,
    logLevel: 'silent',
  });
  return result.outputFiles[0]?.text ?? '';
}
