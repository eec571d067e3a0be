// The two browser engines of the consumer matrix behind one small interface: a page with an init script, its
// uncaught errors, console errors and every request URL (to check that nothing leaves the page's origin).
import { spawn, type ChildProcess } from 'node:child_process';
import { existsSync } from 'node:fs';
import { join } from 'node:path';
import { chromium, type Browser as PlaywrightBrowser } from 'playwright-core';
import { CHROMIUM_ARGS, CHROMIUM_PATH, REPO_ROOT } from '../helpers/browser.js';
import { launchFirefox } from '../helpers/firefox.js';

export type EngineName = 'chromium' | 'firefox';

export interface ConsumerPage {
  goto(url: string): Promise<void>;
  /** Runs `fn(arg)` in the page. */
  evaluate<R, A = undefined>(fn: (arg: A) => R | Promise<R>, arg?: A): Promise<R>;
  /** Waits until `fn()` is truthy in the page. */
  waitFor(fn: () => unknown, timeoutMs: number): Promise<void>;
  click(selector: string): Promise<void>;
  /** Uncaught errors and console errors, in order. */
  readonly problems: string[];
  /** Console warnings. */
  readonly warnings: string[];
  /** Every URL the page requested. */
  readonly requests: string[];
  close(): Promise<void>;
}

export interface Engine {
  readonly name: EngineName;
  /** A fresh page (its own permissions and storage) running `initScript` before any script of the page. */
  newPage(initScript: string): Promise<ConsumerPage>;
  close(): Promise<void>;
}

/** The speech sample the fake microphone plays in Chromium (and the test's stand-in microphone in Firefox). */
export const SPEECH_WAV = join(REPO_ROOT, 'test/fixtures/speech-48000.wav');

const VIEWPORT = { width: 640, height: 480 };

/**
 * Chromium: the fake microphone plays the speech sample; WebGL through SwiftShader. The autoplay policy is the
 * browser's own (the test helpers' `--autoplay-policy=no-user-gesture-required` is left out): audio starts in the
 * click on Start, as for a user.
 */
export async function launchChromiumEngine(): Promise<Engine> {
  const browser: PlaywrightBrowser = await chromium.launch({
    executablePath: CHROMIUM_PATH,
    headless: true,
    args: [
      ...CHROMIUM_ARGS.filter((arg) => !arg.startsWith('--autoplay-policy')),
      '--use-angle=swiftshader',
      '--enable-unsafe-swiftshader',
      `--use-file-for-fake-audio-capture=${SPEECH_WAV}`,
    ],
  });
  return {
    name: 'chromium',
    async newPage(initScript) {
      const context = await browser.newContext({ viewport: VIEWPORT });
      await context.addInitScript({ content: initScript });
      const page = await context.newPage();
      const problems: string[] = [];
      const warnings: string[] = [];
      const requests: string[] = [];
      page.on('pageerror', (error) => problems.push(`page error: ${error.message}`));
      page.on('console', (message) => {
        if (message.type() === 'error') problems.push(`console error: ${message.text()} (${message.location().url})`);
        if (message.type() === 'warning') warnings.push(message.text());
      });
      page.on('request', (request) => requests.push(request.url()));
      return {
        goto: async (url) => void (await page.goto(url)),
        evaluate: <R, A>(fn: (arg: A) => R | Promise<R>, arg?: A) =>
          page.evaluate(fn as (arg: unknown) => R | Promise<R>, arg) as Promise<R>,
        waitFor: async (fn, timeoutMs) => void (await page.waitForFunction(fn, null, { timeout: timeoutMs })),
        click: (selector) => page.click(selector),
        problems,
        warnings,
        requests,
        close: () => context.close(),
      };
    },
    close: () => browser.close(),
  };
}

/**
 * An X display for Firefox. Headless Firefox renders WebGL only through a GL driver it reaches over X (Mesa's
 * llvmpipe here); with no display it has no WebGL at all ("Exhausted GL driver options") and three.js cannot draw.
 * Uses $DISPLAY when set, else starts Xvfb on a free display number and stops it on `close()`.
 */
export async function virtualDisplay(): Promise<{ display: string; close(): Promise<void> }> {
  if (process.env['DISPLAY']) return { display: process.env['DISPLAY'], close: async () => undefined };
  let number = 90;
  while (existsSync(`/tmp/.X11-unix/X${number}`) || existsSync(`/tmp/.X${number}-lock`)) number++;
  const display = `:${number}`;
  const child: ChildProcess = spawn('Xvfb', [display, '-screen', '0', '1280x800x24', '-nolisten', 'tcp'], {
    stdio: 'ignore',
  });
  const failed = new Promise<never>((_, reject) =>
    child.on('error', (error) =>
      reject(
        new Error(
          `consumer test: Firefox needs an X display for WebGL and Xvfb did not start (${error.message}); ` +
            'install it with apt-get install xvfb',
        ),
      ),
    ),
  );
  const ready = (async () => {
    for (let i = 0; i < 100 && !existsSync(`/tmp/.X11-unix/X${number}`); i++) {
      await new Promise((resolve) => setTimeout(resolve, 50));
    }
    if (!existsSync(`/tmp/.X11-unix/X${number}`)) throw new Error(`consumer test: Xvfb ${display} did not start`);
  })();
  await Promise.race([ready, failed]);
  return {
    display,
    close: () =>
      new Promise<void>((resolve) => {
        if (child.exitCode !== null) return resolve();
        child.once('exit', () => resolve());
        child.kill('SIGTERM');
      }),
  };
}

/**
 * Firefox ESR through the project's helper (PulseAudio null sink, WebDriver BiDi), on `display`, with Firefox's own
 * autoplay policy (the helper's autoplay preferences removed).
 */
export async function launchFirefoxEngine(display: string): Promise<Engine> {
  const browser = await launchFirefox(
    {
      'media.autoplay.default': undefined,
      'media.autoplay.blocking_policy': undefined,
      'media.autoplay.block-webaudio': undefined,
    },
    { env: { ...process.env, DISPLAY: display } },
  );
  return {
    name: 'firefox',
    async newPage(initScript) {
      const page = await browser.newPage();
      await page.setViewport(VIEWPORT);
      await page.evaluateOnNewDocument(initScript);
      const problems: string[] = [];
      const warnings: string[] = [];
      const requests: string[] = [];
      page.on('pageerror', (error) => problems.push(`page error: ${error instanceof Error ? error.message : error}`));
      page.on('console', (message) => {
        if (message.type() === 'error') problems.push(`console error: ${message.text()}`);
        if (message.type() === 'warn') warnings.push(message.text());
      });
      page.on('request', (request) => requests.push(request.url()));
      return {
        goto: async (url) => void (await page.goto(url)),
        evaluate: <R, A>(fn: (arg: A) => R | Promise<R>, arg?: A) =>
          page.evaluate(fn as (arg: unknown) => R | Promise<R>, arg) as Promise<R>,
        waitFor: async (fn, timeoutMs) => void (await page.waitForFunction(fn, { timeout: timeoutMs, polling: 100 })),
        click: (selector) => page.click(selector),
        problems,
        warnings,
        requests,
        close: () => page.close(),
      };
    },
    close: () => browser.close(),
  };
}
