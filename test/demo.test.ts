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
  backend(): 'worklet' | 'analyser' | null;
  lastError(): string | null;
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
    // The default preset estimates γ from the voice: the box is ticked, the slider idle, the readout live.
    expect(await page.isChecked('#vocalTract-auto')).toBe(true);
    expect(await page.isDisabled('#vocalTract')).toBe(true);
    const gammaText = (await page.textContent('#vocalTract-value')) as string;
    expect(gammaText).toMatch(/^\d\.\d\d × band edges, estimated from the voice \(preset auto\)$/);
    expect(Number(gammaText.slice(0, 4))).not.toBe(1);
    expect(await hook((demo) => demo.backend())).toBe('worklet');
    expect(await page.textContent('#backend-readout')).toMatch(/AudioWorklet, hop 256 samples/);
    // Frames carry their audio time: the readout is the message wait plus half the analysis window.
    expect(await page.textContent('#latency')).toMatch(/^\d+ ms \(audio→page \d+ ms \+ half window 8 ms\)$/);
    // The spectrum shows the latest frame only, which may fall in a pause of the speech: wait for a voiced one.
    await page.waitForFunction(
      () => {
        const canvas = document.getElementById('spectrum') as HTMLCanvasElement;
        const data = (canvas.getContext('2d') as CanvasRenderingContext2D).getImageData(
          0,
          0,
          canvas.width,
          canvas.height,
        ).data;
        let bars = 0;
        for (let i = 0; i < data.length; i += 4) if ((data[i + 1] as number) > 150 && (data[i] as number) < 160) bars++;
        return bars > 200;
      },
      null,
      { timeout: 20_000, polling: 200 },
    );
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
    // The paper's model takes γ as a number only.
    expect(await page.isDisabled('#vocalTract-auto')).toBe(true);
    expect(await page.isDisabled('#vocalTract')).toBe(false);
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

  it('the backend toggle switches to the paper analyser backend, and the weights still move', async () => {
    await page.selectOption('#backend', 'analyser');
    await page.waitForFunction(
      () => (globalThis as unknown as { lipsyncDemo: DemoHook }).lipsyncDemo.backend() === 'analyser',
      null,
      { timeout: 20_000 },
    );
    // The analyser computes the paper's spectrum only, so the other models' presets are not offered.
    expect(await page.inputValue('#preset')).toBe('paper');
    expect(await page.textContent('#backend-readout')).toMatch(/AnalyserNode/);
    await new Promise((resolve) => setTimeout(resolve, 1000));
    await hook((demo) => (demo.takeMeans(), demo.takeShown()));
    await new Promise((resolve) => setTimeout(resolve, 6000));
    const spoken = await hook((demo) => demo.takeMeans());
    const shown = await hook((demo) => demo.takeShown());
    // One analyser frame per display frame, and the display runs slowly on software WebGL.
    expect(spoken.frames).toBeGreaterThan(3);
    expect(spoken.maxMouthOpen).toBeGreaterThan(0.1);
    expect(shown.max - shown.min).toBeGreaterThan(0.05);
    expect(await hook((demo) => demo.lastError())).toBeNull();
    expect(errors).toEqual([]);
  }, 60_000);

  it('rests the mouth when the source stops', async () => {
    await page.selectOption('#backend', 'worklet');
    await page.waitForFunction(
      () => (globalThis as unknown as { lipsyncDemo: DemoHook }).lipsyncDemo.backend() === 'worklet',
      null,
      { timeout: 20_000 },
    );
    await page.click('#stop');
    const rest = { kiss: 0, lipsClosed: 0, mouthOpen: 0 };
    // Frames already on their way from the audio thread may land just after Stop; then only silence is analysed.
    await page.waitForFunction(
      () => {
        const demo = (globalThis as unknown as { lipsyncDemo: DemoHook }).lipsyncDemo;
        const { kiss, lipsClosed, mouthOpen } = demo.weights();
        return kiss === 0 && lipsClosed === 0 && mouthOpen === 0 && demo.influence('mouthOpen') === 0;
      },
      null,
      { timeout: 20_000 },
    );
    // Longer than the node's 2 s silence timeout: silence after Stop is not reported as a fault.
    await new Promise((resolve) => setTimeout(resolve, 3000));
    expect(await hook((demo) => demo.weights())).toEqual(rest);
    expect(await page.textContent('#status')).toBe('Stopped.');
  }, 60_000);

  it('sent no request outside its own origin', () => {
    expect(foreignRequests).toEqual([]);
  });

  it('shows a web node error as a sentence with its code and message', async () => {
    // Last, because the browser logs the 404 itself as a console error.
    await page.fill('#url', `${server.origin}/demo/no-such-file.wav`);
    await page.click('#url-form button');
    await page.waitForFunction(() => document.getElementById('status')?.classList.contains('error'), null, {
      timeout: 20_000,
    });
    const text = await page.textContent('#status');
    expect(text).toMatch(
      /^The audio could not be loaded\. \[load-failed\] lipsync-live: could not fetch .*no-such-file\.wav/,
    );
  }, 60_000);
});
