// The README's live flow as a new user writes it: `await createLipSync(context)`, then `lipsync.on('error', …)`,
// then a source when Start is clicked. Each test failed before the fix it guards.
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { BROWSERS, launchBrowser, type TestBrowser, type TestPage, type TestServer } from '../helpers/browser.js';
import { encodeWav16, readWav } from '../helpers/wav.js';
import { openTestPage, serveWebPage } from './harness.js';

let server: TestServer;

beforeAll(async () => {
  server = await serveWebPage();
  // 1.5 s of exact zeros, then speech: a source that is silent at first and then sounds.
  const speech = readWav(new URL('../fixtures/speech-48000.wav', import.meta.url));
  const track = new Float32Array(Math.round(1.5 * speech.sampleRate) + speech.samples.length);
  track.set(speech.samples, track.length - speech.samples.length);
  server.route('/zeros-then-speech.wav', Buffer.from(encodeWav16(track, speech.sampleRate)), 'audio/wav');
}, 60_000);

afterAll(async () => {
  await server?.close();
});

describe.each(BROWSERS)('%s', (name) => {
  let browser: TestBrowser;
  let page: TestPage;
  const warnings: string[] = [];

  beforeAll(async () => {
    browser = await launchBrowser(name);
    page = await openTestPage(browser, `${server.origin}/page.html`);
    // console.warn is 'warning' in playwright (Chromium), 'warn' in puppeteer (Firefox).
    page.onConsole((text, type) => void ((type === 'warning' || type === 'warn') && warnings.push(text)));
  }, 60_000);

  afterAll(async () => {
    await browser?.close();
  });

  describe('a worklet that does not load (e.g. an esbuild bundle without the worklet file)', () => {
    it('reports worklet-unavailable to a listener attached after `await createLipSync()`, naming the preset change', async () => {
      const run = await page.evaluate(() => window.T.readmeFallbackRun(true));
      expect(run.backend).toBe('analyser');
      expect(run.preset).toBe('paper');
      expect(run.heard?.errors.map((error) => error.code)).toEqual(['worklet-unavailable']);
      expect(run.heard?.errors[0]?.message).toMatch(
        /^lipsync-live: the AudioWorklet module .*missing-worklet\.js failed to load .*workletUrl.* with the paper preset instead of "default"$/,
      );
      expect(run.lastError?.code).toBe('worklet-unavailable');
    }, 30_000);

    it('writes the fallback to the console when no error listener hears it', async () => {
      warnings.length = 0;
      const run = await page.evaluate(() => window.T.readmeFallbackRun(false));
      expect(run.lastError?.code).toBe('worklet-unavailable');
      expect(warnings.some((text) => /paper preset instead of "default"/.test(text))).toBe(true);
    }, 30_000);
  });

  describe('silence', () => {
    it('is not reported before any source is attached, is reported for a playing source that is silent, and clears', async () => {
      const run = await page.evaluate(() => window.T.silenceBeforeAndAfterSourceRun('/zeros-then-speech.wav'));
      // 1.2 s with nothing attached and a 0.5 s timeout: no error (it said "nothing is connected…" before).
      expect(run.beforeSource).toEqual({ errors: 0, lastError: null });
      // The element plays exact zeros for 1.5 s: reported once, then cleared by speech, and the mouth moves.
      expect(run.heard.errors.map((error) => error.code)).toEqual(['silent-input']);
      expect(run.heard.errors[0]?.message).toMatch(
        /^lipsync-live: the media element is playing but its audio is exact zeros/,
      );
      expect(run.heard.cleared).toEqual(['silent-input']);
      expect(run.lastError).toBeNull();
      expect(run.mouthAfterCleared).toBeGreaterThan(0.1);
      // Unheard (`output: false`), the element still plays: it stood at 0 s before the graph pulled it.
      expect(run.elementTime).toBeGreaterThan(2);
    }, 30_000);
  });

  describe('a context closed while the node is being created (React StrictMode)', () => {
    it('rejects with context-closed instead of resolving to a dead node', async () => {
      const run = await page.evaluate(() => window.T.closedDuringCreateRun());
      expect(run).toEqual({ resolved: false, code: 'context-closed', state: null });
    }, 30_000);
  });
});
