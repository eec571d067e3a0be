import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import {
  analyzeBuffer,
  LipSyncEngine,
  VOWEL_NAMES,
  copyFrame,
  resolveOptions,
  type LipSyncFrame,
  type LipSyncOptions,
} from '../../src/core/index.js';
import { BROWSERS, launchBrowser, type TestBrowser, type TestPage, type TestServer } from '../helpers/browser.js';
import { readWav } from '../helpers/wav.js';
import { openTestPage, routeSamples, serveWebPage } from './harness.js';
import { spectrumChecksum, type PlainFrame } from './page.js';

const speech48 = readWav(new URL('../fixtures/speech-48000.wav', import.meta.url));
const speech44 = readWav(new URL('../fixtures/speech-44100.wav', import.meta.url));
const WEIGHTS = ['kiss', 'lipsClosed', 'mouthOpen'] as const;

/** Largest absolute difference over every weight of every frame (frames matched by index). */
function maxWeightDifference(browser: PlainFrame[], node: LipSyncFrame[]): number {
  let worst = 0;
  for (let i = 0; i < node.length; i++) {
    for (const key of WEIGHTS)
      worst = Math.max(worst, Math.abs((browser[i] as PlainFrame)[key] - (node[i] as LipSyncFrame)[key]));
  }
  return worst;
}

let server: TestServer;

beforeAll(async () => {
  server = await serveWebPage();
  routeSamples(server, '/speech-48000.f32', speech48.samples);
  routeSamples(server, '/speech-44100.f32', speech44.samples);
}, 60_000);

afterAll(async () => {
  await server?.close();
});

// The same scenarios in each engine: the worklet runs the same engine code, so the frames must match Node's.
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

  describe('worklet backend in an OfflineAudioContext vs analyzeBuffer() in Node', () => {
    const cases: { name: string; url: string; pcm: typeof speech48; options: LipSyncOptions }[] = [
      { name: 'default options (hop 256) at 48 kHz', url: '/speech-48000.f32', pcm: speech48, options: {} },
      {
        name: 'paper preset at 60 frames/s, 48 kHz',
        url: '/speech-48000.f32',
        pcm: speech48,
        options: { preset: 'paper', frameRate: 60 },
      },
      {
        name: 'hop 128 with energies, paper-male, 44.1 kHz',
        url: '/speech-44100.f32',
        pcm: speech44,
        options: { preset: 'paper-male', hopSize: 128, includeEnergies: true },
      },
      {
        name: 'default preset with energies and spectrum at 48 kHz',
        url: '/speech-48000.f32',
        pcm: speech48,
        options: { preset: 'default', includeEnergies: true, includeSpectrum: true },
      },
      {
        name: 'fractional hop (frameRate 90) at 44.1 kHz',
        url: '/speech-44100.f32',
        pcm: speech44,
        options: { frameRate: 90, smoothing: 0.3 },
      },
      {
        name: 'paper preset with the opt-in vowels at 44.1 kHz',
        url: '/speech-44100.f32',
        pcm: speech44,
        options: { preset: 'paper', vowels: true },
      },
    ];
    for (const { name, url, pcm, options } of cases) {
      it(
        name,
        async () => {
          const result = await page.evaluate(
            ([url, rate, options]) => window.T.renderWorkletOffline(url, rate, options),
            [url, pcm.sampleRate, options] as const,
          );
          expect(result.backend).toBe('worklet');
          // A rendered OfflineAudioContext ends normally (Firefox then reports it `closed`): no error.
          expect(result.errors).toEqual([]);
          const nodeOptions =
            options.hopSize === undefined && options.frameRate === undefined ? { ...options, hopSize: 256 } : options;
          const expected = analyzeBuffer(pcm.samples, pcm.sampleRate, {
            ...nodeOptions,
            causal: true,
          }); /* live = causal */
          expect(expected.length).toBeGreaterThan(100);
          // The context renders whole 128-sample quanta, so a hop that ends in the last partial quantum adds frames past the audio.
          const duration = pcm.samples.length / pcm.sampleRate;
          expect(result.frames.length).toBeGreaterThanOrEqual(expected.length);
          for (const extra of result.frames.slice(expected.length)) expect(extra.time).toBeGreaterThan(duration);
          expect(maxWeightDifference(result.frames, expected)).toBeLessThanOrEqual(1e-4);
          // The five vowel weights cross the worklet boundary with the frame, when the model gives them.
          const vowelsExpected = expected[0]?.vowels !== undefined;
          expect(vowelsExpected).toBe(resolveOptions(options).vowels);
          for (let i = 0; i < expected.length; i++) {
            const want = (expected[i] as LipSyncFrame).vowels;
            const got = result.frames[i]?.vowels;
            if (!want) expect(got).toBeUndefined();
            else for (const v of VOWEL_NAMES) expect(Math.abs((got?.[v] ?? NaN) - want[v])).toBeLessThanOrEqual(1e-4);
          }
          for (let i = 0; i < expected.length; i++) {
            expect(result.frames[i]?.time).toBeCloseTo((expected[i] as LipSyncFrame).time, 9);
            expect(result.frames[i]?.contextTime).toBeCloseTo((expected[i] as LipSyncFrame).time, 9);
          }
          if (options.includeEnergies) {
            const worst = Math.max(
              ...expected.flatMap((frame, i) =>
                [...(frame.energies ?? [])].map((value, m) =>
                  Math.abs(value - (result.frames[i]?.energies?.[m] ?? NaN)),
                ),
              ),
            );
            expect(worst).toBeLessThanOrEqual(1e-4);
          }
          if (options.includeSpectrum) {
            for (let i = 0; i < expected.length; i++) {
              const checksum = spectrumChecksum((expected[i] as LipSyncFrame).spectrum as Float64Array);
              const received = result.frames[i]?.spectrum;
              expect(received?.length).toBe(checksum.length);
              expect(Math.abs((received?.sum ?? NaN) - checksum.sum)).toBeLessThanOrEqual(
                1e-6 * Math.max(1, Math.abs(checksum.sum)),
              );
            }
          }
        },
        60_000,
      );
    }

    // Firefox has no OfflineAudioContext.suspend(), so a change cannot be placed on a render quantum there; the
    // realtime live-options test (sources.test.ts) covers setOptions() in Firefox.
    it.runIf(name === 'chromium')(
      'applies setOptions (δ) live, at the render quantum where it arrives, without a restart',
      async () => {
        const at = (48000 * 1.5) / 48000;
        const result = await page.evaluate(
          ([url, at]) =>
            window.T.renderWorkletOffline(url, 48000, {}, { at, options: { sensitivity: 0.2, smoothing: 0.3 } }),
          ['/speech-48000.f32', at] as const,
        );
        const engine = new LipSyncEngine(48000, { hopSize: 256 });
        const expected: LipSyncFrame[] = [];
        const split = Math.round(at * 48000);
        engine.push(speech48.samples.subarray(0, split), (frame) => expected.push(copyFrame(frame)));
        engine.setOptions({ sensitivity: 0.2, smoothing: 0.3 });
        engine.push(speech48.samples.subarray(split), (frame) => expected.push(copyFrame(frame)));
        expect(result.frames.length).toBe(expected.length);
        expect(maxWeightDifference(result.frames, expected)).toBeLessThanOrEqual(1e-4);
        const unchanged = analyzeBuffer(speech48.samples, 48000, { causal: true, hopSize: 256 });
        expect(maxWeightDifference(result.frames, unchanged)).toBeGreaterThan(0.05);
      },
      60_000,
    );
  });

  describe('analyser backend (a real AnalyserNode) vs the engine, paper preset', () => {
    // Reads at exact render quanta need OfflineAudioContext.suspend(), which Firefox lacks; its analyser backend
    // runs live in sources.test.ts.
    it.runIf(name === 'chromium')(
      'matches the spec-exact engine within the analyser tolerance (Chromium computes in float32)',
      async () => {
        const hop = 768;
        const frames = await page.evaluate(
          ([url, hop]) => window.T.renderAnalyserOffline(url, 48000, { preset: 'paper' }, hop),
          ['/speech-48000.f32', hop] as const,
        );
        const expected = analyzeBuffer(speech48.samples, 48000, { causal: true, preset: 'paper', hopSize: hop });
        expect(frames.length).toBeGreaterThan(200);
        const count = Math.min(frames.length, expected.length);
        const worst = maxWeightDifference(frames.slice(0, count), expected.slice(0, count));
        console.log(
          `analyser backend vs engine, paper preset: max |Δweight| = ${worst.toExponential(2)} over ${count} frames`,
        );
        expect(worst).toBeLessThanOrEqual(1e-3);
        for (let i = 0; i < count; i++)
          expect(frames[i]?.contextTime).toBeCloseTo((expected[i] as LipSyncFrame).time, 6);
      },
      60_000,
    );
  });
});
