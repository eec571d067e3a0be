import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import type { Browser } from 'playwright-core';
import type { TestServer } from '../helpers/browser.js';
import { launchWithout, openPage, serveWebPage } from './harness.js';
import type { AutoplayBefore } from './page.js';

/** Loads the library and starts the scenario from a module script: page script, no gesture. */
const AUTOPLAY_HTML = `<!doctype html><html><head><meta charset="utf-8"></head><body>
<button id="gesture" style="width:200px;height:80px">start</button>
<script type="module">import '/lib/page.js'; window.T.startAutoplayScenario();</script></body></html>`;

let browser: Browser;
let server: TestServer;

beforeAll(async () => {
  server = await serveWebPage();
  server.route('/autoplay.html', AUTOPLAY_HTML);
  // The real autoplay policy, no fake devices or auto-accepted prompts, and a host name that is not a secure context.
  browser = await launchWithout(
    ['--autoplay-policy', '--use-fake-ui-for-media-stream', '--use-fake-device-for-media-stream'],
    ['--host-resolver-rules=MAP insecure.test 127.0.0.1'],
  );
}, 60_000);

afterAll(async () => {
  await browser?.close();
  await server?.close();
});

describe('autoplay policy', () => {
  it('reports a context created without a gesture as suspended, and starts it on a click', async () => {
    const page = await browser.newPage();
    try {
      const ready = page.waitForEvent('console', {
        predicate: (message) => message.text() === 'autoplay-before-ready',
      });
      await page.goto(`${server.origin}/autoplay.html`);
      await ready;
      const before = (await page.evaluate(
        () => (window as unknown as { autoplay: { before: AutoplayBefore } }).autoplay.before,
      )) as AutoplayBefore;
      expect(before.contextState).toBe('suspended');
      expect(before.nodeState).toBe('suspended');
      expect(before.code).toBe('context-suspended');
      expect(before.message).toMatch(/^lipsync-live: audio is paused until you click/);
      expect(before.blockedByAutoplay).toBe(true);
      expect(before.frames).toBe(0);
      await page.click('#gesture');
      await page.waitForFunction(
        () => (window as unknown as { autoplay: { after: unknown } }).autoplay.after !== null,
        null,
        { timeout: 10_000 },
      );
      const after = await page.evaluate(
        () =>
          (
            window as unknown as {
              autoplay: {
                after: {
                  contextState: string;
                  nodeState: string;
                  frames: number;
                  maxMouthOpen: number;
                  states: string[];
                };
              };
            }
          ).autoplay.after,
      );
      expect(after.contextState).toBe('running');
      expect(after.nodeState).toBe('running');
      expect(after.states).toContain('running');
      expect(after.frames).toBeGreaterThan(50);
      expect(after.maxMouthOpen).toBeGreaterThan(0.1);
    } finally {
      await page.close();
    }
  }, 30_000);
});

describe('error states', () => {
  it('insecure context: no AudioWorklet (analyser fallback) and no microphone, each said plainly', async () => {
    const page = await openPage(browser, `${server.origin.replace('127.0.0.1', 'insecure.test')}/page.html`);
    try {
      const run = await page.evaluate(() => window.T.insecureRun());
      expect(run.secure).toBe(false);
      expect(run.backend).toBe('analyser');
      expect(run.code).toBe('worklet-unavailable');
      expect(run.message).toMatch(/^lipsync-live: AudioWorklet needs a secure context/);
      expect(run.microphone).toMatch(/^insecure-context: lipsync-live: the microphone needs a secure context/);
    } finally {
      await page.close();
    }
  }, 30_000);

  it('permission denied', async () => {
    // A fake device exists, but the prompt is not auto-accepted: headless Chromium dismisses it.
    const prompting = await launchWithout(['--use-fake-ui-for-media-stream']);
    try {
      const page = await openPage(prompting, `${server.origin}/page.html`);
      const run = await page.evaluate(() => window.T.microphoneErrorRun());
      expect(run.code).toBe('permission-denied');
      expect(run.message).toMatch(/^lipsync-live: microphone permission was denied/);
    } finally {
      await prompting.close();
    }
  }, 30_000);

  it('no input device', async () => {
    const context = await browser.newContext({ permissions: ['microphone'] });
    try {
      const own = await context.newPage();
      await own.goto(`${server.origin}/page.html`);
      await own.waitForFunction(() => document.documentElement.dataset['ready'] === 'true');
      const run = await own.evaluate(() => window.T.microphoneErrorRun());
      expect(run.code).toBe('no-input-device');
      expect(run.message).toMatch(/^lipsync-live: no microphone was found/);
    } finally {
      await context.close();
    }
  }, 30_000);
});
