// The demo page in Chromium, served two ways: the Vite production build from a static server, and the dev
// server exactly as the README starts it (`npm start`, on a free port). One scenario runs against both.
import { spawn } from 'node:child_process';
import { readFileSync, readdirSync } from 'node:fs';
import { join } from 'node:path';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import type { Browser, Page } from 'playwright-core';
import type { Browser as PuppeteerBrowser, Page as PuppeteerPage } from 'puppeteer-core';
import { build } from 'vite';
import { startDemoDevServer, type DemoDevServer } from '../demo/dev-server.js';
import { REPO_ROOT, launchChromium, startServer } from './helpers/browser.js';
import { launchFirefox } from './helpers/firefox.js';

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

/** A served copy of the demo. */
interface ServedDemo {
  /** The origin every request of the page must stay in. */
  origin: string;
  /** The page's address. */
  page: string;
  /** A same-origin audio address that does not exist. */
  missing: string;
  close(): Promise<void>;
}

const sleep = (ms: number) => new Promise((resolve) => setTimeout(resolve, ms));

// ---- Two ways to serve -------------------------------------------------------------------------

/** `vite build` of the demo, served by the tests' static server. */
async function serveBuild(): Promise<ServedDemo> {
  await build({ configFile: join(REPO_ROOT, 'demo/vite.config.ts'), logLevel: 'silent' });
  const server = await startServer();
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
  server.route('/favicon.ico', '', 'image/x-icon');
  return {
    origin: server.origin,
    page: `${server.origin}/demo/index.html`,
    missing: `${server.origin}/demo/no-such-file.wav`,
    close: () => server.close(),
  };
}

/** `npm start` as the README runs it (demo/dev-server.ts), on a free port, without file watching. */
async function serveDev(): Promise<ServedDemo> {
  const server = await startDemoDevServer({ watch: false });
  return {
    origin: server.origin,
    page: `${server.origin}/`,
    missing: `${server.origin}/no-such-file.wav`,
    close: server.close,
  };
}

// ---- Reading the page --------------------------------------------------------------------------

/** The scene's background, #e9e4dc. */
const BACKGROUND = [0xe9, 0xe4, 0xdc];

interface Snapshot {
  /** Pixels of the canvas. */
  pixels: number;
  /** Pixels whose colour is not the background's. */
  foreground: number;
  /** Grey value of every other pixel of every other row. */
  grey: number[];
}

/** Runs in the page: see {@link sceneSnapshot}. */
function snapshotInPage(background: number[]): Promise<Snapshot> {
  return new Promise((resolve) =>
    requestAnimationFrame(() => {
      const scene = document.getElementById('scene') as HTMLCanvasElement;
      const copy = document.createElement('canvas');
      copy.width = scene.width;
      copy.height = scene.height;
      const context = copy.getContext('2d') as CanvasRenderingContext2D;
      context.drawImage(scene, 0, 0);
      const data = context.getImageData(0, 0, copy.width, copy.height).data;
      let foreground = 0;
      const grey: number[] = [];
      for (let y = 0; y < copy.height; y++) {
        for (let x = 0; x < copy.width; x++) {
          const i = (y * copy.width + x) * 4;
          const [r, g, b] = [data[i] as number, data[i + 1] as number, data[i + 2] as number];
          const distance =
            Math.abs(r - (background[0] as number)) +
            Math.abs(g - (background[1] as number)) +
            Math.abs(b - (background[2] as number));
          if (distance > 30) foreground++;
          if (x % 2 === 0 && y % 2 === 0) grey.push(Math.round((r + g + b) / 3));
        }
      }
      resolve({ pixels: copy.width * copy.height, foreground, grey });
    }),
  );
}

/**
 * The 3D canvas as drawn, in either engine's page: copied inside an animation frame right after the demo's own
 * render (its loop registered its next frame first), before the drawing buffer is presented and cleared.
 */
function sceneSnapshot(page: { evaluate(expression: string): Promise<unknown> }): Promise<Snapshot> {
  return page.evaluate(`(${snapshotInPage.toString()})(${JSON.stringify(BACKGROUND)})`) as Promise<Snapshot>;
}

/** How many grid pixels of two snapshots differ by more than 8 grey levels. */
function changedPixels(a: { grey: number[] }, b: { grey: number[] }): number {
  let changed = 0;
  for (let i = 0; i < Math.min(a.grey.length, b.grey.length); i++)
    if (Math.abs((a.grey[i] as number) - (b.grey[i] as number)) > 8) changed++;
  return changed;
}

// ---- The scenario ------------------------------------------------------------------------------

/**
 * The demo as a user meets it: load, microphone, parameters, backends, stop, an error; with `streams`, the stream
 * source too (its WebSocket is the dev server's, so a static copy of the build has none).
 */
function demoScenario(title: string, serve: () => Promise<ServedDemo>, streams: boolean): void {
  describe(title, () => {
    let browser: Browser;
    let served: ServedDemo;
    let page: Page;
    const errors: string[] = [];
    /**
     * Console warnings, but for Chromium's own notes on the software GL driver ("GPU stall due to ReadPixels") and its
     * "Canvas2D: Multiple readback operations" hint, which this test's own getImageData polls of the demo's plots
     * provoke (the page itself never reads a canvas back).
     */
    const warnings: string[] = [];
    const foreignRequests: string[] = [];
    /** Main-frame navigations: one, the first load; a second would be a reload that lost the page's state. */
    let navigations = 0;

    beforeAll(async () => {
      served = await serve();
      browser = await launchChromium([
        '--use-angle=swiftshader',
        '--enable-unsafe-swiftshader',
        `--use-file-for-fake-audio-capture=${join(REPO_ROOT, 'test/fixtures/speech-48000.wav')}`,
      ]);
      page = await browser.newPage({ viewport: { width: 1100, height: 760 } });
      page.on('pageerror', (error) => errors.push(error.message));
      page.on('console', (message) => {
        if (message.type() === 'error') errors.push(message.text());
        const text = message.text();
        if (message.type() !== 'warning') return;
        if (!text.includes('GL Driver Message') && !text.startsWith('Canvas2D: Multiple readback operations'))
          warnings.push(text);
      });
      page.on('request', (request) => {
        const url = request.url();
        if (!url.startsWith(`${served.origin}/`) && !url.startsWith('data:') && !url.startsWith('blob:'))
          foreignRequests.push(url);
      });
      // The dev server's live-reload socket must stay on the page's host and port too.
      page.on('websocket', (socket) => {
        if (new URL(socket.url()).host !== new URL(served.origin).host) foreignRequests.push(socket.url());
      });
      page.on('framenavigated', (frame) => void (frame === page.mainFrame() && navigations++));
      await page.goto(served.page);
      await page
        .waitForFunction(() => 'lipsyncDemo' in globalThis, null, { timeout: 60_000 })
        .catch(() => {
          throw new Error(`the demo did not start: ${errors.join('; ') || 'no error reported'}`);
        });
    }, 180_000);

    afterAll(async () => {
      await browser?.close();
      await served?.close();
    });

    const hook = <T>(body: (demo: DemoHook) => T) =>
      page.evaluate(`(${body.toString()})(globalThis.lipsyncDemo)`) as Promise<T>;

    it('loads with no console error or warning, the built-in head drawn and detected as the paper rig', async () => {
      expect(errors).toEqual([]);
      expect(warnings).toEqual([]);
      expect(await hook((demo) => demo.rig())).toContain('rig paper');
      // The head covers a good part of the canvas: its pixels are not the background's.
      const drawn = await sceneSnapshot(page);
      expect(drawn.foreground / drawn.pixels).toBeGreaterThan(0.1);
      // The parameter readouts are filled in at load (the preset's values, γ estimated for the default model).
      expect(await page.textContent('#sensitivity-value')).toMatch(/^0\.50 \(dimensionless; preset 0\.5\)$/);
      expect(await page.textContent('#vocalTract-value')).toMatch(/estimated from the voice \(preset auto\)$/);
    });

    it('with the fake microphone playing speech, the worklet runs, the head moves and the plots draw', async () => {
      const atRest = await sceneSnapshot(page);
      await page.click('#mic');
      await page.waitForFunction(() => document.getElementById('status')?.textContent?.startsWith('Listening'), null, {
        timeout: 30_000,
      });
      // The node runs in the AudioWorklet, not the analyser fallback, from its first source on.
      expect(await hook((demo) => demo.backend())).toBe('worklet');
      expect(await hook((demo) => demo.lastError())).toBeNull();
      await hook((demo) => (demo.takeMeans(), demo.takeShown()));
      // A rendered frame with the mouth well open, to compare with the head at rest.
      await page.waitForFunction(
        () => (globalThis as unknown as { lipsyncDemo: DemoHook }).lipsyncDemo.influence('mouthOpen') > 0.3,
        null,
        { timeout: 20_000, polling: 'raf' },
      );
      const speaking = await sceneSnapshot(page);
      await sleep(6000);
      const spoken = await hook((demo) => demo.takeMeans());
      const shown = await hook((demo) => demo.takeShown());
      expect(errors).toEqual([]);
      // The engine's weights over every analysis frame, and the head's influence over the rendered frames
      // (few when WebGL runs on the CPU, so a smaller bar for them).
      expect(spoken.frames).toBeGreaterThan(60);
      expect(spoken.maxMouthOpen).toBeGreaterThan(0.15);
      expect(shown.max - shown.min).toBeGreaterThan(0.05);
      // And the picture changed: the open mouth (and the idle life) moved pixels.
      expect(changedPixels(atRest, speaking)).toBeGreaterThan(200);
      const drawn = await page.evaluate(() => {
        const canvas = document.getElementById('timeline') as HTMLCanvasElement;
        const data = (canvas.getContext('2d') as CanvasRenderingContext2D).getImageData(
          0,
          0,
          canvas.width,
          canvas.height,
        ).data;
        let coloured = 0;
        for (let i = 0; i < data.length; i += 4)
          if ((data[i] as number) > 60 || (data[i + 2] as number) > 60) coloured++;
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
          for (let i = 0; i < data.length; i += 4)
            if ((data[i + 1] as number) > 150 && (data[i] as number) < 160) bars++;
          return bars > 200;
        },
        null,
        { timeout: 20_000, polling: 200 },
      );
    }, 90_000);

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
      await sleep(500);
      await hook((demo) => demo.takeMeans());
      await sleep(4500);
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
      await sleep(1000);
      await hook((demo) => (demo.takeMeans(), demo.takeShown()));
      await sleep(6000);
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
      await sleep(3000);
      expect(await hook((demo) => demo.weights())).toEqual(rest);
      expect(await page.textContent('#status')).toBe('Stopped.');
      expect(errors).toEqual([]);
      expect(warnings).toEqual([]);
    }, 60_000);

    it.runIf(streams)(
      'the stream source: speech over the WebSocket moves the head, Interrupt silences it and rests the mouth',
      async () => {
        const status = () => page.textContent('#status');
        await hook((demo) => demo.takeMeans());
        await page.click('#stream');
        await page.waitForFunction(
          () => document.getElementById('status')?.textContent?.startsWith('Streaming'),
          null,
          {
            timeout: 20_000,
          },
        );
        await sleep(1500);
        const streaming = await hook((demo) => demo.takeMeans());
        expect(streaming.maxMouthOpen).toBeGreaterThan(0.1);
        expect((await hook((demo) => demo.takeShown())).max).toBeGreaterThan(0.1);
        await page.click('#interrupt');
        await page.waitForFunction(
          () => {
            const demo = (globalThis as unknown as { lipsyncDemo: DemoHook }).lipsyncDemo;
            const { kiss, lipsClosed, mouthOpen } = demo.weights();
            return kiss === 0 && lipsClosed === 0 && mouthOpen === 0;
          },
          null,
          { timeout: 20_000 },
        );
        expect(await status()).toMatch(/^Interrupted after \d+\.\d\d s heard; \d+\.\d\d s dropped\.$/);
        // Nothing plays after the interrupt (the server's chunks still on their way are dropped): the head rests.
        await hook((demo) => demo.takeShown());
        await sleep(1000);
        expect(await hook((demo) => demo.takeShown())).toEqual({ min: 0, max: 0 });
        expect(await hook((demo) => demo.weights())).toEqual({ kiss: 0, lipsClosed: 0, mouthOpen: 0 });
        expect(errors).toEqual([]);
        expect(warnings).toEqual([]);
      },
      60_000,
    );

    it('sent no request outside its own origin, and never reloaded', () => {
      expect(foreignRequests).toEqual([]);
      expect(navigations).toBe(1);
    });

    it('shows a web node error as a sentence with its code and message', async () => {
      // Last, because the browser logs the 404 itself as a console error. (The dev server answers an unknown
      // path with the page itself, so there the bytes fail to decode instead.)
      await page.fill('#url', served.missing);
      await page.click('#url-form button');
      await page.waitForFunction(() => document.getElementById('status')?.classList.contains('error'), null, {
        timeout: 20_000,
      });
      const text = await page.textContent('#status');
      expect(text).toMatch(
        /^The audio could not be loaded\. \[load-failed\] lipsync-live: could not (fetch|decode) .*no-such-file\.wav/,
      );
    }, 60_000);
  });
}

demoScenario('demo page, production build (vite build), in Chromium', serveBuild, false);
demoScenario('demo page through `npm start` (the Vite dev server), in Chromium', serveDev, true);

describe('demo page through `npm start` in a Chromium without WebGL', () => {
  let browser: Browser;
  let server: DemoDevServer;
  let page: Page;
  const pageErrors: string[] = [];
  const consoleErrors: string[] = [];

  beforeAll(async () => {
    server = await startDemoDevServer({ watch: false });
    browser = await launchChromium(['--disable-3d-apis']);
    page = await browser.newPage({ viewport: { width: 1100, height: 760 } });
    page.on('pageerror', (error) => pageErrors.push(error.message));
    page.on('console', (message) => void (message.type() === 'error' && consoleErrors.push(message.text())));
    await page.goto(`${server.origin}/`);
    await page
      .waitForFunction(() => 'lipsyncDemo' in globalThis, null, { timeout: 60_000 })
      .catch(() => {
        throw new Error(`the demo did not start: ${[...pageErrors, ...consoleErrors].join('; ') || 'no error'}`);
      });
  }, 180_000);

  afterAll(async () => {
    await browser?.close();
    await server?.close();
  });

  it('says the head cannot be drawn, and the sample still moves its mouth and the plots', async () => {
    expect(pageErrors).toEqual([]);
    // three.js itself logs the failed context; nothing else goes wrong.
    for (const text of consoleErrors) expect(text).toMatch(/WebGL/);
    expect(await page.textContent('#status')).toMatch(/^WebGL is unavailable in this browser/);
    expect(await page.textContent('#rig')).toMatch(/not drawn: this browser has no WebGL$/);
    await page.click('#sample');
    await page.waitForFunction(
      () => (globalThis as unknown as { lipsyncDemo: DemoHook }).lipsyncDemo.influence('mouthOpen') > 0.3,
      null,
      { timeout: 30_000 },
    );
    expect(await page.evaluate(() => (globalThis as unknown as { lipsyncDemo: DemoHook }).lipsyncDemo.backend())).toBe(
      'worklet',
    );
    const coloured = await page.evaluate(() => {
      const canvas = document.getElementById('timeline') as HTMLCanvasElement;
      const data = (canvas.getContext('2d') as CanvasRenderingContext2D).getImageData(
        0,
        0,
        canvas.width,
        canvas.height,
      ).data;
      let count = 0;
      for (let i = 0; i < data.length; i += 4) if ((data[i] as number) > 60 || (data[i + 2] as number) > 60) count++;
      return count;
    });
    expect(coloured).toBeGreaterThan(200);
    expect(pageErrors).toEqual([]);
  }, 60_000);
});

// ---- Firefox -----------------------------------------------------------------------------------

/** A virtual X display (Xvfb) on a free display number, for a Firefox with WebGL. */
async function startXvfb(): Promise<{ display: string; close(): Promise<void> }> {
  // -displayfd: Xvfb picks a free display itself and writes its number to fd 3 once it accepts clients.
  const child = spawn('Xvfb', ['-displayfd', '3', '-screen', '0', '1280x1024x24', '-nolisten', 'tcp'], {
    stdio: ['ignore', 'ignore', 'pipe', 'pipe'],
  });
  let log = '';
  child.stderr?.on('data', (chunk: Buffer) => (log += chunk.toString()));
  const display = await new Promise<string>((resolve, reject) => {
    let written = '';
    (child.stdio[3] as NodeJS.ReadableStream).on('data', (chunk: Buffer) => {
      written += chunk.toString();
      if (written.includes('\n')) resolve(`:${written.trim()}`);
    });
    child.on('error', (error) =>
      reject(new Error(`Xvfb could not start (${error.message}): apt-get install xvfb`, { cause: error })),
    );
    child.on('exit', (code) => reject(new Error(`Xvfb exited (${code}): ${log}`)));
  });
  return {
    display,
    close: async () => {
      if (child.exitCode !== null) return;
      const exited = new Promise((resolve) => child.once('exit', resolve));
      child.kill('SIGTERM');
      await exited;
    },
  };
}

describe('demo page through `npm start` in Firefox, playing the bundled speech sample (its fake microphone is a tone)', () => {
  let firefox: PuppeteerBrowser;
  let xvfb: Awaited<ReturnType<typeof startXvfb>>;
  let server: DemoDevServer;
  let page: PuppeteerPage;
  const errors: string[] = [];
  const warnings: string[] = [];
  const foreignRequests: string[] = [];

  beforeAll(async () => {
    server = await startDemoDevServer({ watch: false });
    // Headless Firefox has no WebGL on a machine without a GPU ("Exhausted GL driver options"); a windowed one on
    // a virtual display renders with Mesa's software GL (llvmpipe), as Chromium does with SwiftShader.
    xvfb = await startXvfb();
    firefox = await launchFirefox({}, { headless: false, env: { ...process.env, DISPLAY: xvfb.display } });
    page = await firefox.newPage();
    await page.setViewport({ width: 1100, height: 760 });
    page.on('pageerror', (error) => errors.push(error instanceof Error ? error.message : String(error)));
    page.on('console', (message) => {
      if (message.type() === 'error') errors.push(message.text());
      if (message.type() === 'warn') warnings.push(message.text());
    });
    page.on('request', (request) => {
      const url = request.url();
      if (!url.startsWith(`${server.origin}/`) && !url.startsWith('data:') && !url.startsWith('blob:'))
        foreignRequests.push(url);
    });
    await page.goto(`${server.origin}/`);
    await page
      .waitForFunction(() => 'lipsyncDemo' in globalThis, { timeout: 60_000 })
      .catch(() => {
        throw new Error(`the demo did not start: ${errors.join('; ') || 'no error reported'}`);
      });
  }, 180_000);

  afterAll(async () => {
    await firefox?.close();
    await xvfb?.close();
    await server?.close();
  });

  const hook = <T>(body: (demo: DemoHook) => T) =>
    page.evaluate(`(${body.toString()})(globalThis.lipsyncDemo)`) as Promise<T>;

  it('loads with no console error or warning and draws the head', async () => {
    expect(errors).toEqual([]);
    expect(warnings).toEqual([]);
    const drawn = await sceneSnapshot(page);
    expect(drawn.foreground / drawn.pixels).toBeGreaterThan(0.1);
  });

  it('plays the sample through the worklet, and the head moves', async () => {
    const atRest = await sceneSnapshot(page);
    await hook((demo) => (demo.takeMeans(), demo.takeShown()));
    await page.click('#sample');
    await page.waitForFunction(() => document.getElementById('status')?.textContent?.startsWith('Playing'), {
      timeout: 30_000,
    });
    expect(await hook((demo) => demo.backend())).toBe('worklet');
    await page.waitForFunction(
      () => (globalThis as unknown as { lipsyncDemo: DemoHook }).lipsyncDemo.influence('mouthOpen') > 0.3,
      { timeout: 20_000, polling: 'raf' },
    );
    const speaking = await sceneSnapshot(page);
    await sleep(3000);
    const spoken = await hook((demo) => demo.takeMeans());
    const shown = await hook((demo) => demo.takeShown());
    expect(spoken.frames).toBeGreaterThan(60);
    expect(spoken.maxMouthOpen).toBeGreaterThan(0.15);
    expect(shown.max - shown.min).toBeGreaterThan(0.05);
    expect(changedPixels(atRest, speaking)).toBeGreaterThan(200);
    expect(await hook((demo) => demo.lastError())).toBeNull();
    expect(errors).toEqual([]);
    expect(warnings).toEqual([]);
  }, 90_000);

  it('sent no request outside its own origin', () => {
    expect(foreignRequests).toEqual([]);
  });
});
