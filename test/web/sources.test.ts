import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import {
  BROWSERS,
  launchBrowser,
  startServer,
  type TestBrowser,
  type TestPage,
  type TestServer,
} from '../helpers/browser.js';
import { encodeWav16, readWav } from '../helpers/wav.js';
import { openTestPage, serveWebPage } from './harness.js';

const FIXTURE = '/test/fixtures/speech-48000.wav';

let server: TestServer;
let plainOrigin: TestServer;
let corsOrigin: TestServer;
let isolated: TestServer;

beforeAll(async () => {
  [server, plainOrigin, corsOrigin, isolated] = await Promise.all([
    serveWebPage(),
    startServer(),
    startServer({ 'access-control-allow-origin': '*' }),
    serveWebPage({ 'cross-origin-opener-policy': 'same-origin', 'cross-origin-embedder-policy': 'require-corp' }),
  ]);
  // The first 1.5 s of the speech fixture, for a source that plays to its end.
  const speech = readWav(new URL('../fixtures/speech-48000.wav', import.meta.url));
  server.route('/speech-short.wav', Buffer.from(encodeWav16(speech.samples.subarray(0, 72_000), 48000)), 'audio/wav');
}, 60_000);

afterAll(async () => {
  await Promise.all([server, plainOrigin, corsOrigin, isolated].map((each) => each?.close()));
});

// The same scenarios in each engine; where an engine differs, the test says how and asserts what is true there.
describe.each(BROWSERS)('%s', (name) => {
  let browser: TestBrowser;
  let page: TestPage;

  beforeAll(async () => {
    browser = await launchBrowser(name);
    page = await openTestPage(browser, `${server.origin}/page.html`);
  }, 60_000);

  afterAll(async () => {
    await browser?.close();
  });

  describe('the page runs the shipped package', () => {
    it('loads dist/web/index.js, the dist/ modules it imports and the built worklet, nothing of src/', async () => {
      server.requests.length = 0;
      const run = await page.evaluate(() => window.T.vowelRun({}, 600));
      expect(run.backend).toBe('worklet');
      expect(run.maxMouthOpen).toBeGreaterThan(0.1);
      // The node was created in this run, so its module request is in this log: the default URL, next to the module.
      expect(server.requests).toContain('/dist/web/lipsync.worklet.js');
      expect(await page.evaluate(() => String(window.LipSync.defaultWorkletUrl()))).toBe(
        `${server.origin}/dist/web/lipsync.worklet.js`,
      );
      const reload = await openTestPage(browser, `${server.origin}/page.html`);
      await reload.close();
      expect(server.requests).toEqual(expect.arrayContaining(['/lib/page.js', '/dist/web/index.js']));
      expect(server.requests.some((path) => path.startsWith('/dist/core/'))).toBe(true);
      // Everything the page fetched is the page, its drivers or the built package (fft.js, where the main thread
      // imports it, from dist/vendor): no src/, no node_modules.
      const pageFiles = ['/page.html', '/favicon.ico', '/lib/page.js'];
      expect(
        server.requests.filter((path) => !pageFiles.includes(path) && !/^\/dist\/[\w/.-]+\.js$/.test(path)),
      ).toEqual([]);
    }, 30_000);
  });

  describe('HTMLMediaElement source', () => {
    it('still animates when the element is muted (tapped before the output gain)', async () => {
      const run = await page.evaluate((url) => window.T.mediaElementRun(url, { muted: true }, 1500), FIXTURE);
      expect(run.elementPlaying).toBe(true);
      expect(run.tap).toBe('capture');
      expect(run.maxMouthOpen).toBeGreaterThan(0.1);
      expect(run.errors.filter((error) => error.code === 'silent-input')).toEqual([]);
    }, 30_000);

    it('still animates at volume 0', async () => {
      const run = await page.evaluate((url) => window.T.mediaElementRun(url, { volume: 0 }, 1500), FIXTURE);
      expect(run.maxMouthOpen).toBeGreaterThan(0.1);
    }, 30_000);

    it('reports silent-input with a CORS explanation for a cross-origin element without CORS', async () => {
      const url = `${plainOrigin.origin}${FIXTURE}`;
      const run = await page.evaluate((url) => window.T.mediaElementRun(url, {}, 1500), url);
      expect(run.elementPlaying).toBe(true);
      expect(run.tap).toBe('element');
      expect(run.maxMouthOpen).toBe(0);
      const silent = run.errors.find((error) => error.code === 'silent-input');
      expect(silent?.message).toMatch(/^lipsync-live: .*without CORS.*crossOrigin/);
    }, 30_000);

    it('animates a cross-origin element served with CORS and crossOrigin = anonymous', async () => {
      const url = `${corsOrigin.origin}${FIXTURE}`;
      const run = await page.evaluate((url) => window.T.mediaElementRun(url, { crossOrigin: 'anonymous' }, 1500), url);
      expect(run.maxMouthOpen).toBeGreaterThan(0.1);
      expect(run.errors).toEqual([]);
    }, 30_000);
  });

  describe('MediaStream, microphone and AudioNode sources', () => {
    for (const input of ['stream', 'microphone'] as const) {
      for (const endBy of ['stop', 'event'] as const) {
        // Firefox does not deliver a script-dispatched (untrusted) event to addEventListener listeners of a
        // MediaStreamTrack (only to `onended`), so a dispatched `ended` cannot stand in for an unplugged device
        // there; the browser's own `ended` is tested in both engines below (a captured stream that ends).
        it.skipIf(endBy === 'event' && name === 'firefox')(
          `surfaces a ${input} track that ends (${endBy === 'stop' ? 'track.stop()' : 'an ended event'}) and stops cleanly`,
          async () => {
            const run = await page.evaluate(([input, endBy]) => window.T.streamEndRun(input, endBy), [
              input,
              endBy,
            ] as const);
            expect(run.before.frames).toBeGreaterThan(50);
            if (input === 'stream') expect(run.before.maxMouthOpen).toBeGreaterThan(0.1);
            expect(run.errors.map((error) => error.code)).toContain('track-ended');
            expect(run.errors.find((error) => error.code === 'track-ended')?.message).toMatch(
              /^lipsync-live: the .* track ended/,
            );
            expect(run.states).toContain('ended');
            expect(run.state).toBe('ended');
            expect(run.framesAfterEndSettled).toBe(0);
            expect(run.weights).toMatchObject({ kiss: 0, lipsClosed: 0, mouthOpen: 0 });
          },
          30_000,
        );
      }
    }

    it('surfaces a track that the browser ends (a captured element that plays to its end)', async () => {
      const run = await page.evaluate((url) => window.T.capturedStreamEndRun(url), '/speech-short.wav');
      expect(run.elementEnded).toBe(true);
      expect(run.trackState).toBe('ended');
      expect(run.maxMouthOpen).toBeGreaterThan(0.1);
      expect(run.errors.map((error) => error.code)).toEqual(['track-ended']);
      expect(run.errors[0]?.message).toMatch(/^lipsync-live: the media stream track ended/);
      expect(run.state).toBe('ended');
      expect(run.weights).toMatchObject({ kiss: 0, lipsClosed: 0, mouthOpen: 0 });
    }, 30_000);

    it('opens the microphone chosen by deviceId, and reports a deviceId that is gone', async () => {
      const run = await page.evaluate(() => window.T.chosenMicrophoneRun());
      expect(run.devices).toBeGreaterThan(0);
      expect(run.opened).toBe(run.wanted);
      expect(run.frames).toBeGreaterThan(20);
      const gone = await page.evaluate(() => window.T.microphoneErrorRun('no-such-device'));
      expect(gone.code).toBe('no-input-device');
      expect(gone.message).toMatch(/^lipsync-live: no microphone was found/);
    }, 30_000);

    it("analyses the application's own AnalyserNode without touching its settings", async () => {
      const run = await page.evaluate(() => window.T.analyserSourceRun(600));
      expect(run.maxMouthOpen).toBeGreaterThan(0.1);
      expect(run.fftSize).toBe(4096);
      expect(run.smoothing).toBeCloseTo(0.1, 6);
    }, 30_000);
  });

  describe('backends, transports and live options', () => {
    it('worklet: frames at the default hop of 256 samples, posted with audio timestamps', async () => {
      const run = await page.evaluate(() => window.T.vowelRun({}, 600));
      expect(run.backend).toBe('worklet');
      expect(run.transport).toBe('message');
      expect(run.hopSize).toBe(256);
      expect(run.frames).toBeGreaterThan(60);
      for (const hop of run.hops) expect(hop).toBeCloseTo(256 / 48000, 9);
      expect(run.maxMouthOpen).toBeGreaterThan(0.1);
    }, 30_000);

    it('analyser backend: one read per animation frame drives the paper rules', async () => {
      const run = await page.evaluate(() => window.T.vowelRun({ backend: 'analyser', preset: 'paper' }, 800));
      expect(run.backend).toBe('analyser');
      expect(run.transport).toBeNull();
      expect(run.frames).toBeGreaterThan(10);
      expect(run.maxMouthOpen).toBeGreaterThan(0.1);
      expect(run.weightsAtEnd.mouthOpen).toBeGreaterThan(0.05);
    }, 30_000);

    it('changes δ and the preset without restarting and rejects an invalid value', async () => {
      const run = await page.evaluate(() => window.T.liveOptionsRun());
      expect(run.normal.maxMouthOpen).toBeGreaterThan(0.1);
      expect(run.muted.maxMouthOpen).toBe(0);
      expect(run.restored.maxMouthOpen).toBeGreaterThan(0.05);
      expect(run.afterPreset).toEqual({ preset: 'paper-male', hopSize: 256, vocalTract: 0.8 });
      expect(run.invalid).toMatch(/^lipsync-live: smoothing must be/);
      expect(run.smoothingAfterInvalid).toBeCloseTo(0.6, 9);
      for (const part of [run.normal, run.muted, run.restored]) {
        for (const hop of part.hops) expect(hop).toBeCloseTo(256 / 48000, 9);
      }
    }, 30_000);

    it('falls back to the analyser backend when the worklet module cannot load, and says so', async () => {
      const run = await page.evaluate(() => window.T.fallbackRun());
      expect(run.fellBack.backend).toBe('analyser');
      expect(run.fellBack.code).toBe('worklet-unavailable');
      expect(run.fellBack.message).toMatch(/^lipsync-live: the AudioWorklet module .* failed to load/);
      expect(run.fellBack.frames).toBeGreaterThan(5);
      expect(run.strict).toBe('worklet-unavailable');
      // An AnalyserNode computes only the paper's spectrum: without a preset the analyser backend runs `paper`.
      expect(run.fellBackPreset).toBe('paper');
      expect(run.analyserPreset).toBe('paper');
      expect(run.analyserDefault).toMatch(
        /^not-supported: lipsync-live: the analyser backend runs only the paper model/,
      );
    }, 30_000);

    it('uses a SharedArrayBuffer when the page is cross-origin isolated', async () => {
      const coi = await openTestPage(browser, `${isolated.origin}/page.html`);
      try {
        expect(await coi.evaluate(() => crossOriginIsolated)).toBe(true);
        const run = await coi.evaluate(() => window.T.vowelRun({}, 800));
        expect(run.transport).toBe('shared');
        expect(run.frames).toBeGreaterThan(100);
        for (const hop of run.hops) expect(hop).toBeCloseTo(256 / 48000, 9);
        expect(run.maxMouthOpen).toBeGreaterThan(0.1);
        expect(run.weightsAtEnd.mouthOpen).toBeGreaterThan(0.05);
      } finally {
        await coi.close();
      }
    }, 30_000);
  });
});
