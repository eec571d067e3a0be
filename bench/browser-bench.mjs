// What the two browser benchmarks (web.mjs, stream.mjs) share: the built worklet, seconds from the environment, a
// one-page static server and the headless Chromium they run in.
import { existsSync, readFileSync } from 'node:fs';
import { createServer } from 'node:http';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';

/** The repository's root folder, with a trailing slash. */
export const root = fileURLToPath(new URL('../', import.meta.url));

/** The built worklet module (dist/web/lipsync.worklet.js); exits with a message when there is no build. */
export function readBuiltWorklet() {
  const path = `${root}dist/web/lipsync.worklet.js`;
  if (!existsSync(path)) {
    console.error('lipsync-live: dist/web/lipsync.worklet.js is missing; run `npm run build` first');
    process.exit(1);
  }
  return readFileSync(path);
}

/** A positive number of seconds from the environment variable `name`, else `fallback`; exits on a bad value. */
export function envSeconds(name, fallback) {
  const value = Number(process.env[name] ?? fallback);
  if (!(value > 0)) {
    console.error(`lipsync-live: ${name} must be a positive number of seconds (got ${process.env[name]})`);
    process.exit(1);
  }
  return value;
}

/**
 * Serves a page that runs `script` as a module at `/bench.js`, and the worklet at its default URL, on a free port of
 * 127.0.0.1, every response with `headers`.
 *
 * @returns The listening server and its origin.
 */
export async function servePage({ title, script, worklet, headers = {} }) {
  const html = `<!doctype html><meta charset="utf-8"><title>${title}</title><script type="module" src="/bench.js"></script>`;
  const routes = {
    '/': [html, 'text/html'],
    '/bench.js': [script, 'text/javascript'],
    '/dist/web/lipsync.worklet.js': [worklet, 'text/javascript'],
  };
  const server = createServer((request, response) => {
    const route = routes[new URL(request.url ?? '/', 'http://x').pathname];
    if (!route) return void response.writeHead(404, { ...headers, 'cache-control': 'no-store' }).end();
    response.writeHead(200, { ...headers, 'cache-control': 'no-store', 'content-type': route[1] });
    response.end(route[0]);
  });
  await new Promise((resolve) => server.listen(0, '127.0.0.1', resolve));
  return { server, origin: `http://127.0.0.1:${server.address().port}` };
}

/** Headless Debian Chromium (or `CHROMIUM_PATH`) with autoplay allowed and no background networking. */
export function launchChromium(options = {}) {
  return chromium.launch({
    executablePath: process.env.CHROMIUM_PATH ?? '/usr/bin/chromium',
    headless: true,
    args: [
      '--no-sandbox',
      '--disable-gpu',
      '--disable-background-networking',
      '--disable-component-update',
      '--disable-sync',
      '--no-first-run',
      '--autoplay-policy=no-user-gesture-required',
    ],
    ...options,
  });
}
