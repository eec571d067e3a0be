import { createServer, type Server } from 'node:http';
import { existsSync } from 'node:fs';
import { readFile } from 'node:fs/promises';
import { extname, join, normalize, relative, resolve as resolvePath } from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium, type Browser, type LaunchOptions, type Page } from 'playwright-core';
import type { Browser as PuppeteerBrowser, Page as PuppeteerPage } from 'puppeteer-core';
import { build, type Plugin } from 'esbuild';
import { launchFirefox } from './firefox.js';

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

/**
 * Chromium's environment: no PulseAudio server. The Firefox tests start one (test/helpers/firefox.ts), and a
 * Chromium that finds it plays into it, whose output stream takes about 2 s to start (the context is `running`
 * while its clock stands still). Without a server Chromium renders into its own fake output at once, as it does on
 * a machine where no Firefox test has run yet: the same behaviour whatever the order of the test files.
 */
export const CHROMIUM_ENV: Record<string, string | undefined> = {
  ...process.env,
  PULSE_SERVER: 'unix:/nonexistent/lipsync-live-tests-no-pulseaudio',
};

/** Launches headless Chromium with the audio flags plus `extraArgs`. */
export async function launchChromium(extraArgs: string[] = [], options: LaunchOptions = {}): Promise<Browser> {
  return chromium.launch({
    executablePath: CHROMIUM_PATH,
    headless: true,
    args: [...CHROMIUM_ARGS, ...extraArgs],
    env: CHROMIUM_ENV,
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
  /** Every path requested so far, in order (clear it with `requests.length = 0`). */
  requests: string[];
  close(): Promise<void>;
}

/**
 * Starts a server that answers routed paths first, then files under the repository root.
 * Bound to the loopback address only.
 */
export async function startServer(headers: Record<string, string> = {}): Promise<TestServer> {
  const routes = new Map<string, { body: string | Buffer; type: string }>();
  const requests: string[] = [];
  const server: Server = createServer((request, response) => {
    const path = decodeURIComponent(new URL(request.url ?? '/', 'http://x').pathname);
    requests.push(path);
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
    requests,
    close: () => new Promise<void>((resolve) => server.close(() => resolve())),
  };
}

/** The package's entries by the source file each is built from. */
const ENTRY_OF_SOURCE: Record<string, string> = {
  'src/core/index': 'lipsync-live',
  'src/core/dsp': 'lipsync-live/dsp',
  'src/web/index': 'lipsync-live/web',
  'src/core/formats/index': 'lipsync-live/formats',
  'src/three/index': 'lipsync-live/three',
};

/**
 * esbuild plugin for page drivers: an import of a package entry's source (`../../src/web/index.js`, whose types the
 * driver is checked against without a build) becomes an external import of the package itself (`lipsync-live/web`),
 * which the page's import map resolves to the built `dist/`. Any other file of `src/` is an error, so a driver can
 * never run source code in place of what is shipped.
 */
const linkShippedPackage: Plugin = {
  name: 'link-shipped-package',
  setup(build) {
    build.onResolve({ filter: /^\.{1,2}\// }, (args) => {
      const target = relative(REPO_ROOT, resolvePath(args.resolveDir, args.path)).replace(/\.(js|ts)$/, '');
      if (!target.startsWith('src/')) return undefined;
      const entry = ENTRY_OF_SOURCE[target];
      if (entry) return { path: entry, external: true };
      return { errors: [{ text: `${args.path}: a page takes the library from lipsync-live/*, not from src/` }] };
    });
  },
};

/**
 * Bundles a TypeScript/JavaScript entry (from the repository) into one browser ESM file. With `shipped`, the
 * library's entries stay imports by package name (see {@link linkShippedPackage}) and so do `external` ones
 * (e.g. `three`), for the page's {@link IMPORT_MAP} to resolve; nothing of `src/` is bundled.
 */
export async function bundle(entry: string, options: { shipped?: boolean; external?: string[] } = {}): Promise<string> {
  const result = await build({
    entryPoints: [join(REPO_ROOT, entry)],
    bundle: true,
    format: 'esm',
    platform: 'browser',
    target: 'es2022',
    write: false,
    logLevel: 'silent',
    external: options.shipped ? ['lipsync-live', 'lipsync-live/*', ...(options.external ?? [])] : options.external,
    plugins: options.shipped ? [linkShippedPackage] : [],
  });
  return result.outputFiles[0]?.text ?? '';
}

/** The built files the browser tests load; `npm run build` makes them (and `npm test` runs it first). */
const SHIPPED = ['dist/core/index.js', 'dist/web/index.js', 'dist/web/lipsync.worklet.js', 'dist/vendor/fft.js'];

/** Throws "run npm run build first" unless `dist/` holds the built browser entries. */
export function requireDist(extra: string[] = []): void {
  const missing = [...SHIPPED, ...extra].filter((file) => !existsSync(join(REPO_ROOT, file)));
  if (missing.length > 0) {
    throw new Error(
      `the browser tests load the built package, but ${missing.join(', ')} is missing: run npm run build first`,
    );
  }
}

/**
 * The import map of a page without a bundler: the package's entries by name, resolved to the built files the
 * repository-root server serves (`dist/…`), and three.js from node_modules for the three.js entry.
 */
export const IMPORT_MAP = {
  imports: {
    'lipsync-live': '/dist/core/index.js',
    'lipsync-live/dsp': '/dist/core/dsp.js',
    'lipsync-live/web': '/dist/web/index.js',
    'lipsync-live/formats': '/dist/core/formats/index.js',
    'lipsync-live/three': '/dist/three/index.js',
    three: '/node_modules/three/build/three.module.js',
    'three/': '/node_modules/three/',
  },
};

/** `<script type="importmap">` for {@link IMPORT_MAP}. */
export const IMPORT_MAP_SCRIPT = `<script type="importmap">${JSON.stringify(IMPORT_MAP)}</script>`;

/** The browser engines the shared scenarios run in. */
export type BrowserName = 'chromium' | 'firefox';
export const BROWSERS: readonly BrowserName[] = ['chromium', 'firefox'];

/** How to launch each engine: Chromium flags (minus `without`), Firefox preferences (`undefined` removes one). */
export interface LaunchSpec {
  chromiumArgs?: string[];
  chromiumWithout?: string[];
  firefoxPrefs?: Record<string, unknown>;
}

/** A page of either engine, with the few operations the shared scenarios use. */
export interface TestPage {
  readonly browser: BrowserName;
  /** Runs `fn(arg)` in the page and returns its (serialisable) result. */
  evaluate<R, A = undefined>(fn: (arg: A) => R | Promise<R>, arg?: A): Promise<R>;
  /** Waits until `fn()` is truthy in the page. */
  waitFor(fn: () => unknown, timeoutMs?: number): Promise<void>;
  goto(url: string): Promise<void>;
  click(selector: string): Promise<void>;
  /** Calls `listener` with the text of every console message. */
  onConsole(listener: (text: string, type: string) => void): void;
  /** Uncaught errors of the page so far. */
  readonly errors: string[];
  /** The playwright page, in Chromium only (DevTools protocol sessions, contexts). */
  readonly chromium: Page | null;
  close(): Promise<void>;
}

/** A launched browser of either engine. */
export interface TestBrowser {
  readonly name: BrowserName;
  newPage(): Promise<TestPage>;
  /** The playwright browser, in Chromium only. */
  readonly chromium: Browser | null;
  close(): Promise<void>;
}

function wrapChromium(page: Page): TestPage {
  const errors: string[] = [];
  page.on('pageerror', (error) => errors.push(error.message));
  return {
    browser: 'chromium',
    evaluate: <R, A>(fn: (arg: A) => R | Promise<R>, arg?: A) =>
      page.evaluate(fn as (arg: unknown) => R | Promise<R>, arg) as Promise<R>,
    waitFor: async (fn, timeoutMs = 30_000) => {
      await page.waitForFunction(fn, null, { timeout: timeoutMs });
    },
    goto: async (url) => {
      await page.goto(url);
    },
    click: (selector) => page.click(selector),
    onConsole: (listener) => page.on('console', (message) => listener(message.text(), message.type())),
    errors,
    chromium: page,
    close: () => page.close(),
  };
}

function wrapFirefox(page: PuppeteerPage): TestPage {
  const errors: string[] = [];
  page.on('pageerror', (error) => errors.push(error instanceof Error ? error.message : String(error)));
  return {
    browser: 'firefox',
    evaluate: <R, A>(fn: (arg: A) => R | Promise<R>, arg?: A) =>
      page.evaluate(fn as (arg: unknown) => R | Promise<R>, arg) as Promise<R>,
    waitFor: async (fn, timeoutMs = 30_000) => {
      await page.waitForFunction(fn, { timeout: timeoutMs, polling: 50 });
    },
    goto: async (url) => {
      await page.goto(url);
    },
    click: (selector) => page.click(selector),
    onConsole: (listener) => page.on('console', (message) => listener(message.text(), message.type())),
    errors,
    chromium: null,
    close: () => page.close(),
  };
}

/** Launches `name` headless for audio tests (Chromium with {@link CHROMIUM_ARGS}, Firefox ESR with its prefs). */
export async function launchBrowser(name: BrowserName, spec: LaunchSpec = {}): Promise<TestBrowser> {
  if (name === 'chromium') {
    const without = spec.chromiumWithout ?? [];
    const browser = await chromium.launch({
      executablePath: CHROMIUM_PATH,
      headless: true,
      args: [
        ...CHROMIUM_ARGS.filter((arg) => !without.some((flag) => arg.startsWith(flag))),
        ...(spec.chromiumArgs ?? []),
      ],
      env: CHROMIUM_ENV,
    });
    return {
      name,
      chromium: browser,
      newPage: async () => wrapChromium(await browser.newPage()),
      close: () => browser.close(),
    };
  }
  const browser: PuppeteerBrowser = await launchFirefox(spec.firefoxPrefs ?? {});
  return {
    name,
    chromium: null,
    newPage: async () => wrapFirefox(await browser.newPage()),
    close: () => browser.close(),
  };
}
