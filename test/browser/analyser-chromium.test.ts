import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import type { Browser, Page } from 'playwright-core';
import { SpectrumAnalyser } from '../../src/core/dsp.js';
import { launchChromium, startServer, type TestServer } from '../helpers/browser.js';
import { readWav } from '../helpers/wav.js';

// Chromium recomputes the analysis at most once per 128-sample render quantum, so reads are
// placed on quantum boundaries through OfflineAudioContext.suspend().
const readEvery = (fftSize: number) => Math.max(512, fftSize / 4);
const TOLERANCE_DB = 0.01;
const FLOOR_DB = -100;

let browser: Browser;
let server: TestServer;
let page: Page;

beforeAll(async () => {
  browser = await launchChromium();
  server = await startServer();
  server.route('/blank.html', '<!doctype html><title>analyser</title>');
  page = await browser.newPage();
  await page.goto(`${server.origin}/blank.html`);
}, 60_000);

afterAll(async () => {
  await browser?.close();
  await server?.close();
});

interface Reads {
  readEnds: number[];
  spectra: number[][];
}

async function chromiumReads(
  samples: Float32Array,
  sampleRate: number,
  fftSize: number,
  smoothing: number,
): Promise<Reads> {
  return page.evaluate(
    async ({ data, sampleRate, fftSize, smoothing, every }) => {
      const input = Float32Array.from(data);
      const context = new OfflineAudioContext(1, input.length, sampleRate);
      const buffer = context.createBuffer(1, input.length, sampleRate);
      buffer.copyToChannel(input, 0);
      const source = context.createBufferSource();
      source.buffer = buffer;
      const analyser = context.createAnalyser();
      analyser.fftSize = fftSize;
      analyser.smoothingTimeConstant = smoothing;
      analyser.minDecibels = -200;
      source.connect(analyser).connect(context.destination);
      const readEnds: number[] = [];
      const spectra: number[][] = [];
      const out = new Float32Array(analyser.frequencyBinCount);
      for (let end = every; end < input.length; end += every) {
        context.suspend(end / sampleRate).then(() => {
          analyser.getFloatFrequencyData(out);
          readEnds.push(end);
          spectra.push(Array.from(out));
          void context.resume();
        });
      }
      source.start();
      await context.startRendering();
      return { readEnds, spectra };
    },
    { data: Array.from(samples), sampleRate, fftSize, smoothing, every: readEvery(fftSize) },
  );
}

function ours(samples: Float32Array, readEnds: number[], fftSize: number, smoothing: number): Float64Array[] {
  const analyser = new SpectrumAnalyser(fftSize, smoothing);
  const block = new Float64Array(fftSize);
  return readEnds.map((end) => {
    block.fill(0);
    for (let i = 0; i < fftSize; i++) {
      const at = end - fftSize + i;
      if (at >= 0) block[i] = samples[at] as number;
    }
    return analyser.analyse(block).slice();
  });
}

function tones(sampleRate: number, seconds: number): Float32Array {
  const out = new Float32Array(Math.round(sampleRate * seconds));
  const freqs = [220, 1000, 3150.5, 7000];
  for (let i = 0; i < out.length; i++) {
    let value = 0;
    freqs.forEach((f, k) => (value += (0.4 / (k + 1)) * Math.sin((2 * Math.PI * f * i) / sampleRate + k)));
    out[i] = value;
  }
  return out;
}

function compare(name: string, samples: Float32Array, sampleRate: number, fftSize: number, smoothing: number) {
  it(`${name}: fs ${sampleRate} Hz, fftSize ${fftSize}, τ ${smoothing}`, async () => {
    const chromium = await chromiumReads(samples, sampleRate, fftSize, smoothing);
    expect(chromium.readEnds.length).toBeGreaterThanOrEqual(5);
    const mine = ours(samples, chromium.readEnds, fftSize, smoothing);
    let worst = 0;
    let compared = 0;
    chromium.spectra.forEach((spectrum, read) => {
      spectrum.forEach((db, k) => {
        if (db > FLOOR_DB) {
          compared++;
          worst = Math.max(worst, Math.abs(db - (mine[read]?.[k] as number)));
        }
      });
    });
    console.info(
      `[analyser parity] ${name} fs=${sampleRate} N=${fftSize} τ=${smoothing}: ${compared} bins, max |Δ| = ${worst.toFixed(5)} dB`,
    );
    expect(compared).toBeGreaterThan(4 * chromium.spectra.length);
    expect(worst).toBeLessThanOrEqual(TOLERANCE_DB);
  }, 60_000);
}

describe('SpectrumAnalyser agrees with Chromium’s AnalyserNode', () => {
  const speech44 = readWav(new URL('../fixtures/speech-44100.wav', import.meta.url));
  const speech48 = readWav(new URL('../fixtures/speech-48000.wav', import.meta.url));
  compare('speech', speech44.samples, 44100, 1024, 0.6);
  compare('speech', speech48.samples, 48000, 1024, 0.6);
  compare('speech', speech48.samples, 48000, 2048, 0.8);
  compare('speech', speech44.samples, 44100, 256, 0);
  for (let fftSize = 32; fftSize <= 32768; fftSize *= 2) {
    const sampleRate = fftSize % 2048 === 0 ? 48000 : 44100;
    compare('tones', tones(sampleRate, fftSize >= 8192 ? 1.5 : 0.5), sampleRate, fftSize, 0.6);
  }
});
