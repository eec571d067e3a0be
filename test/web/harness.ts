import type { Browser, LaunchOptions, Page } from 'playwright-core';
import { chromium } from 'playwright-core';
import {
  bundle,
  CHROMIUM_ARGS,
  CHROMIUM_PATH,
  launchChromium,
  startServer,
  type TestServer,
} from '../helpers/browser.js';

/** The test page: loads the bundled library and the page drivers, nothing else. */
export const PAGE_HTML = `<!doctype html><html><head><meta charset="utf-8"><title>lipsync-live web test</title></head>
<body><button id="gesture">start</button><script type="module" src="/lib/page.js"></script></body></html>`;

let bundles: Promise<{ page: string; worklet: string }> | null = null;

/** Bundles the page drivers (with src/web) and the worklet from source, once per test file. */
export function webBundles(): Promise<{ page: string; worklet: string }> {
  bundles ??= Promise.all([bundle('test/web/page-entry.ts'), bundle('src/web/lipsync.worklet.ts')]).then(
    ([page, worklet]) => ({ page, worklet }),
  );
  return bundles;
}

/** Serves the test page and the bundles on a loopback server. */
export async function serveWebPage(headers: Record<string, string> = {}): Promise<TestServer> {
  const server = await startServer(headers);
  const { page, worklet } = await webBundles();
  server.route('/page.html', PAGE_HTML);
  server.route('/lib/page.js', page);
  server.route('/lib/lipsync.worklet.js', worklet);
  return server;
}

/** Serves raw little-endian float32 samples at `path`. */
export function routeSamples(server: TestServer, path: string, samples: Float32Array): void {
  server.route(path, Buffer.from(samples.buffer, samples.byteOffset, samples.byteLength), 'application/octet-stream');
}

/** Opens the test page and waits until the library is loaded. */
export async function openPage(browser: Browser, url: string): Promise<Page> {
  const page = await browser.newPage();
  page.on('pageerror', (error) => console.error('page error:', error.message));
  await page.goto(url);
  await page.waitForFunction(() => document.documentElement.dataset['ready'] === 'true');
  return page;
}

/** Launches Chromium with the standard flags, minus `without`, plus `extra`. */
export async function launchWithout(
  without: string[],
  extra: string[] = [],
  options: LaunchOptions = {},
): Promise<Browser> {
  if (without.length === 0) return launchChromium(extra, options);
  return chromium.launch({
    executablePath: CHROMIUM_PATH,
    headless: true,
    args: [...CHROMIUM_ARGS.filter((arg) => !without.some((flag) => arg.startsWith(flag))), ...extra],
    ...options,
  });
}
