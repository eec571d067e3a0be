import {
  bundle,
  IMPORT_MAP_SCRIPT,
  requireDist,
  startServer,
  type TestBrowser,
  type TestPage,
  type TestServer,
} from '../helpers/browser.js';

/**
 * The test page: the import map of a page without a bundler, then the page drivers, which import the library as
 * `lipsync-live/web`. So the page runs the built package, `/dist/web/index.js` and the modules it imports
 * (`/dist/core/*`, `/dist/vendor/fft.js`), as native ES modules, and the node loads the built worklet from its
 * default URL next to the module, `/dist/web/lipsync.worklet.js`: nothing of `src/` reaches the browser.
 */
export const PAGE_HTML = `<!doctype html><html><head><meta charset="utf-8"><title>lipsync-live web test</title>
${IMPORT_MAP_SCRIPT}</head>
<body><button id="gesture">start</button><script type="module" src="/lib/page.js"></script></body></html>`;

let drivers: Promise<string> | null = null;

/** Bundles the page drivers, with the library left to the import map, once per test file. */
export function webBundles(): Promise<string> {
  drivers ??= bundle('test/web/page-entry.ts', { shipped: true });
  return drivers;
}

/** Serves the test page and its drivers on a loopback server; the library itself is served from `dist/`. */
export async function serveWebPage(headers: Record<string, string> = {}): Promise<TestServer> {
  requireDist();
  const server = await startServer(headers);
  server.route('/page.html', PAGE_HTML);
  server.route('/favicon.ico', '', 'image/x-icon');
  server.route('/lib/page.js', await webBundles());
  return server;
}

/** Serves raw little-endian float32 samples at `path`. */
export function routeSamples(server: TestServer, path: string, samples: Float32Array): void {
  server.route(path, Buffer.from(samples.buffer, samples.byteOffset, samples.byteLength), 'application/octet-stream');
}

/** Opens the test page in either engine and waits until the library is loaded. */
export async function openTestPage(browser: TestBrowser, url: string): Promise<TestPage> {
  const page = await browser.newPage();
  page.onConsole((text, type) => void (type === 'error' && console.error(`${browser.name} console error:`, text)));
  await page.goto(url);
  await page.waitFor(() => document.documentElement.dataset['ready'] === 'true');
  return page;
}
