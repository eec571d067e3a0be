import { readFileSync, readdirSync } from 'node:fs';
import { join } from 'node:path';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import type { Browser, Page } from 'playwright-core';
import { build } from 'vite';
import { REPO_ROOT, launchChromium, startServer, type TestServer } from './helpers/browser.js';

interface Means {
  kiss: number;
  lipsClosed: number;
  mouthOpen: number;
  maxMouthOpen: number;
  frames: number;
}
interface DemoHook {
  weights(): { kiss: number; lipsClosed: number; mouthOpen: number };
  takeMeans(): Means;
  takeShown(): { min: number; max: number };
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

describe('demo page in Chromium', () => {
  it('loads with no console error, the built-in head detected as the paper rig', async () => {
    expect(await hook((demo) => demo.rig())).toContain('rig paper');
    expect(errors).toEqual([]);
  });

  it('with the fake microphone playing speech, the head moves and the plots draw', async () => {
    await page.click('#mic');
    await hook((demo) => (demo.takeMeans(), demo.takeShown()));
    await new Promise((resolve) => setTimeout(resolve, 8000));
    const spoken = await hook((demo) => demo.takeMeans());
    const shown = await hook((demo) => demo.takeShown());
    expect(errors).toEqual([]);
    // The engine's weights over every analysis frame, and the head's influence over the rendered frames
    // (few when WebGL runs on the CPU, so a smaller bar for them).
    expect(spoken.frames).toBeGreaterThan(60);
    expect(spoken.maxMouthOpen).toBeGreaterThan(0.15);
    expect(shown.max - shown.min).toBeGreaterThan(0.05);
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

  /** Sets a slider, lets the change settle, then returns the mean weights over one loop of the speech file. */
  async function meansWith(id: string, value: number): Promise<Means> {
    await page.evaluate(
      ([sliderId, v]) => {
        const slider = document.getElementById(sliderId as string) as HTMLInputElement;
        slider.value = String(v);
        slider.dispatchEvent(new Event('input'));
      },
      [id, value],
    );
    await new Promise((resolve) => setTimeout(resolve, 500));
    await hook((demo) => demo.takeMeans());
    await new Promise((resolve) => setTimeout(resolve, 4500));
    return hook((demo) => demo.takeMeans());
  }

  it('changing the sensitivity δ changes the weights (paper preset)', async () => {
    await page.selectOption('#preset', 'paper');
    const low = await meansWith('sensitivity', 0.1);
    const high = await meansWith('sensitivity', 0.9);
    expect(low.frames).toBeGreaterThan(200);
    expect(high.frames).toBeGreaterThan(200);
    const total = (m: Means) => m.kiss + m.lipsClosed + m.mouthOpen;
    expect(total(high) - total(low)).toBeGreaterThan(0.3);
    expect(errors).toEqual([]);
  }, 60_000);

  it('changing the vocal tract γ changes the weights', async () => {
    await meansWith('sensitivity', 0.5);
    const short = await meansWith('vocalTract', 0.6);
    const long = await meansWith('vocalTract', 1.4);
    // A longer vocal tract (γ > 1) moves the top band up, past most fricative energy.
    expect(short.lipsClosed - long.lipsClosed).toBeGreaterThan(0.1);
    expect(errors).toEqual([]);
  }, 60_000);

  it('rests the mouth when the source stops', async () => {
    await page.click('#stop');
    expect(await hook((demo) => demo.weights())).toEqual({ kiss: 0, lipsClosed: 0, mouthOpen: 0 });
    await page.waitForFunction(
      () => (globalThis as unknown as { lipsyncDemo: DemoHook }).lipsyncDemo.influence('mouthOpen') === 0,
      null,
      { timeout: 20_000 },
    );
    await new Promise((resolve) => setTimeout(resolve, 1000));
    expect(await hook((demo) => demo.weights())).toEqual({ kiss: 0, lipsClosed: 0, mouthOpen: 0 });
    expect(await page.textContent('#status')).toBe('Stopped.');
  }, 60_000);

  it('sent no request outside its own origin', () => {
    expect(foreignRequests).toEqual([]);
  });
});
