import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import {
  BROWSERS,
  IMPORT_MAP_SCRIPT,
  launchBrowser,
  type LaunchSpec,
  type TestBrowser,
  type TestServer,
} from '../helpers/browser.js';
import { openTestPage, serveWebPage } from './harness.js';
import type { AutoplayBefore } from './page.js';

/** Loads the library and starts the scenario from a module script: page script, no gesture. */
const AUTOPLAY_HTML = `<!doctype html><html><head><meta charset="utf-8">${IMPORT_MAP_SCRIPT}</head><body>
<button id="gesture" style="width:200px;height:80px">start</button>
<script type="module">import '/lib/page.js'; window.T.startAutoplayScenario();</script></body></html>`;

let server: TestServer;

beforeAll(async () => {
  server = await serveWebPage();
  server.route('/autoplay.html', AUTOPLAY_HTML);
}, 60_000);

afterAll(async () => {
  await server?.close();
});

/**
 * The real autoplay policy, no auto-accepted prompts, and a host name (insecure.test → 127.0.0.1) that is not a
 * secure context. Chromium: without its fake-device flags; Firefox: autoplay blocked (Web Audio too), the
 * microphone permission denied without a prompt (a headless prompt would never be answered), the fake device kept.
 */
const ENVIRONMENT: LaunchSpec = {
  chromiumWithout: ['--autoplay-policy', '--use-fake-ui-for-media-stream', '--use-fake-device-for-media-stream'],
  chromiumArgs: ['--host-resolver-rules=MAP insecure.test 127.0.0.1'],
  firefoxPrefs: {
    'media.autoplay.default': 1,
    'media.autoplay.block-webaudio': true,
    'network.dns.localDomains': 'insecure.test',
    'media.navigator.permission.disabled': false,
    'permissions.default.microphone': 2,
  },
};

interface AutoplayAfter {
  contextState: string;
  nodeState: string;
  frames: number;
  maxMouthOpen: number;
  states: string[];
}

describe.each(BROWSERS)('%s', (name) => {
  let browser: TestBrowser;

  beforeAll(async () => {
    browser = await launchBrowser(name, ENVIRONMENT);
  }, 60_000);

  afterAll(async () => {
    await browser?.close();
  });

  describe('autoplay policy', () => {
    it('reports a context created without a gesture as suspended, and starts it on a click', async () => {
      const page = await browser.newPage();
      try {
        const ready = new Promise<void>((resolve) =>
          page.onConsole((text) => void (text === 'autoplay-before-ready' && resolve())),
        );
        await page.goto(`${server.origin}/autoplay.html`);
        await ready;
        const before = await page.evaluate(
          () => (window as unknown as { autoplay: { before: AutoplayBefore } }).autoplay.before,
        );
        expect(before.contextState).toBe('suspended');
        expect(before.nodeState).toBe('suspended');
        expect(before.code).toBe('context-suspended');
        expect(before.message).toMatch(/^lipsync-live: audio is paused until you click/);
        expect(before.blockedByAutoplay).toBe(true);
        expect(before.frames).toBe(0);
        await page.click('#gesture');
        await page.waitFor(
          () => (window as unknown as { autoplay: { after: unknown } }).autoplay.after !== null,
          10_000,
        );
        const after = await page.evaluate(
          () => (window as unknown as { autoplay: { after: AutoplayAfter } }).autoplay.after,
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
      const page = await openTestPage(browser, `${server.origin.replace('127.0.0.1', 'insecure.test')}/page.html`);
      try {
        const run = await page.evaluate(() => window.T.insecureRun());
        expect(run.secure).toBe(false);
        expect(run.hasWorklet).toBe(false);
        expect(run.backend).toBe('analyser');
        expect(run.code).toBe('worklet-unavailable');
        expect(run.message).toMatch(/^lipsync-live: AudioWorklet needs a secure context/);
        expect(run.microphone).toMatch(/^insecure-context: lipsync-live: the microphone needs a secure context/);
      } finally {
        await page.close();
      }
    }, 30_000);

    it('permission denied', async () => {
      // Chromium: a fake device exists, but the prompt is not auto-accepted: headless Chromium dismisses it.
      // Firefox: the environment's browser denies the permission by preference.
      const denying =
        name === 'chromium'
          ? await launchBrowser(name, { chromiumWithout: ['--use-fake-ui-for-media-stream'] })
          : browser;
      try {
        const page = await openTestPage(denying, `${server.origin}/page.html`);
        const run = await page.evaluate(() => window.T.microphoneErrorRun());
        expect(run.code).toBe('permission-denied');
        expect(run.message).toMatch(/^lipsync-live: microphone permission was denied/);
        await page.close();
      } finally {
        if (denying !== browser) await denying.close();
      }
    }, 30_000);

    // Firefox is left out: with a PulseAudio server (which its realtime audio needs) the sink's monitor is always
    // an input device, so "no microphone" cannot happen there. A deviceId that is gone gives the same code in both
    // engines (sources.test.ts).
    it.runIf(name === 'chromium')(
      'no input device',
      async () => {
        const context = await (browser.chromium as NonNullable<TestBrowser['chromium']>).newContext({
          permissions: ['microphone'],
        });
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
      },
      30_000,
    );
  });
});
