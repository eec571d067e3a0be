import { readFileSync, readdirSync } from 'node:fs';
import { join } from 'node:path';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import type { Browser, Page } from 'playwright-core';
import { build } from 'vite';
import { REPO_ROOT, launchChromium, startServer, type TestServer } from './helpers/browser.js';

interface DemoHook {
  weights(): { kiss: number; lipsClosed: number; mouthOpen: number };
  influence(name: string): number;
  rig(): string;
}

let browser: Browser;
let server: TestServer;
let page: Page;
const errors: string[] = [];
const foreignRequests: string[] = [];

beforeAll(async () => {
  await build({ configFile: join(REPO_ROOT, 'demo/vite.config.ts'), logLevel: 'silent' });
  server = await startServer();
  // Route the built files with their content types (the helper's static server knows no .css).
  const types: Record<string, string> = {
    '.html': 'text/html; charset=utf-8',
    '.js': 'text/javascript',
    '.css': 'text/css',
    '.wav': 'audio/wav',
  };
  const builtDir = join(REPO_ROOT, '.tmp/demo-build');
  for (const file of readdirSync(builtDir, { recursive: true, withFileTypes: true })) {
    if (!file.isFile()) continue;
    const path = join(file.parentPath, file.name);
    server.route(
      `/demo/${path.slice(builtDir.length + 1)}`,
      readFileSync(path),
      types[file.name.slice(file.name.lastIndexOf('.'))] ?? 'application/octet-stream',
    );
  }
  browser = await launchChromium([
    '--use-angle=swiftshader',
    '--enable-unsafe-swiftshader',
    `--use-file-for-fake-audio-capture=${join(REPO_ROOT, 'test/fixtures/speech-48000.wav')}`,
  ]);
  page = await browser.newPage({ viewport: { width: 1100, height: 760 } });
  page.on('pageerror', (error) => errors.push(error.message));
  page.on('console', (message) => void (message.type() === 'error' && errors.push(message.text())));
  page.on('request', (request) => {
    const url = request.url();
    if (!url.startsWith(server.origin) && !url.startsWith('data:') && !url.startsWith('blob:'))
      foreignRequests.push(url);
  });
  server.route('/favicon.ico', '', 'image/x-icon');
  await page.goto(`${server.origin}/demo/index.html`);
  await page.waitForFunction(() => 'lipsyncDemo' in globalThis, null, { timeout: 60_000 });
}, 120_000);

afterAll(async () => {
  await browser?.close();
  await server?.close();
});

const hook = <T>(body: (demo: DemoHook) => T) =>
  page.evaluate(`(${body.toString()})(globalThis.lipsyncDemo)`) as Promise<T>;

/** Samples the head's influences and the weights every 100 ms for `seconds`. */
async function watch(seconds: number) {
  const open: number[] = [];
  const weights: number[] = [];
  const end = Date.now() + seconds * 1000;
  while (Date.now() < end) {
    open.push(await hook((demo) => demo.influence('mouthOpen')));
    weights.push(await hook((demo) => demo.weights().mouthOpen));
    await new Promise((resolve) => setTimeout(resolve, 100));
  }
  const mean = weights.reduce((sum, value) => sum + value, 0) / weights.length;
  return { open, mean, max: Math.max(...open), min: Math.min(...open) };
}

describe('demo page in Chromium', () => {
  it('loads with no console error, the built-in head detected as the paper rig', async () => {
    expect(await hook((demo) => demo.rig())).toContain('rig paper');
    expect(errors).toEqual([]);
  });

  it('with the fake microphone playing speech, the head moves and the plots draw', async () => {
    await page.click('#mic');
    const seen = await watch(8);
    expect(errors).toEqual([]);
    expect(seen.max).toBeGreaterThan(0.2);
    expect(seen.max - seen.min).toBeGreaterThan(0.2);
    const drawn = await page.evaluate(() => {
      const canvas = document.getElementById('timeline') as HTMLCanvasElement;
      const data = (canvas.getContext('2d') as CanvasRenderingContext2D).getImageData(
        0,
        0,
        canvas.width,
        canvas.height,
      ).data;
      let coloured = 0;
      for (let i = 0; i < data.length; i += 4) if ((data[i] as number) > 60 || (data[i + 2] as number) > 60) coloured++;
      return coloured;
    });
    expect(drawn).toBeGreaterThan(500);
    expect(await page.textContent('#level')).toMatch(/dBFS/);
  }, 60_000);

  it('changing the sensitivity δ changes the weights', async () => {
    const setSensitivity = (value: number) =>
      page.evaluate((v) => {
        const slider = document.getElementById('sensitivity') as HTMLInputElement;
        slider.value = String(v);
        slider.dispatchEvent(new Event('input'));
      }, value);
    await setSensitivity(0.05);
    const low = await watch(4);
    await setSensitivity(0.95);
    const high = await watch(4);
    expect(Math.abs(high.mean - low.mean)).toBeGreaterThan(0.05);
    expect(errors).toEqual([]);
  }, 60_000);

  it('sent no request outside its own origin', () => {
    expect(foreignRequests).toEqual([]);
  });
});
