// The demo page in Chromium, served two ways: the Vite production build from a static server, and the dev
// server exactly as the README starts it (`npm start`, on a free port). One scenario runs against both.
import { spawn, type ChildProcess } from 'node:child_process';
import { readFileSync, readdirSync } from 'node:fs';
import { createServer } from 'node:net';
import { join } from 'node:path';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import type { Browser, Page } from 'playwright-core';
import { build } from 'vite';
import { REPO_ROOT, launchChromium, startServer } from './helpers/browser.js';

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

/** A free TCP port on the loopback address (never 5173: the ephemeral range, so a user's demo is left alone). */
async function freePort(): Promise<number> {
  const probe = createServer();
  await new Promise<void>((resolve) => probe.listen(0, '127.0.0.1', resolve));
  const address = probe.address();
  await new Promise<void>((resolve) => probe.close(() => resolve()));
  if (typeof address !== 'object' || !address) throw new Error('no port');
  return address.port;
}

/** Whether any process of the group led by `pid` is still alive. */
function groupAlive(pid: number): boolean {
  try {
    process.kill(-pid, 0);
    return true;
  } catch {
    return false;
  }
}

/** Ends the process group of `child` (npm, its shell, vite): SIGTERM, then SIGKILL; throws if any survives. */
async function killGroup(child: ChildProcess): Promise<void> {
  const pid = child.pid as number;
  for (const [signal, waitMs] of [
    ['SIGTERM', 5000],
    ['SIGKILL', 5000],
  ] as const) {
    if (!groupAlive(pid)) return;
    try {
      process.kill(-pid, signal);
    } catch {
      return;
    }
    for (let waited = 0; waited < waitMs && groupAlive(pid); waited += 100) await sleep(100);
  }
  if (groupAlive(pid)) throw new Error(`the dev server's process group ${pid} survived SIGKILL`);
}

/**
 * `npm start -- --port <free port> --strictPort`: the README's command, in its own process group, on a port
 * that cannot be a user's demo (strictPort: vite fails rather than moving to another port, so the page opened is
 * this server's), with file watching off. Resolves once the page is served.
 */
async function serveDev(): Promise<ServedDemo> {
  let lastFailure = '';
  for (let attempt = 0; attempt < 3; attempt++) {
    const port = await freePort();
    const origin = `http://127.0.0.1:${port}`;
    const child = spawn('npm', ['start', '--', '--port', String(port), '--strictPort'], {
      cwd: REPO_ROOT,
      // No file watching: an edit elsewhere in the working tree must not reload the page under test.
      env: { ...process.env, LIPSYNC_DEMO_WATCH: '0' },
      detached: true,
      stdio: ['ignore', 'pipe', 'pipe'],
    });
    let output = '';
    child.stdout?.on('data', (chunk: Buffer) => (output += chunk.toString()));
    child.stderr?.on('data', (chunk: Buffer) => (output += chunk.toString()));
    let exited = false;
    child.on('exit', () => (exited = true));
    const started = Date.now();
    while (!exited && Date.now() - started < 60_000) {
      try {
        const response = await fetch(`${origin}/`);
        if (response.ok && (await response.text()).includes('<title>lipsync-live demo</title>')) {
          return { origin, page: `${origin}/`, missing: `${origin}/no-such-file.wav`, close: () => killGroup(child) };
        }
      } catch {
        // Not listening yet.
      }
      await sleep(200);
    }
    await killGroup(child);
    lastFailure = `npm start on port ${port} ${exited ? 'exited' : 'did not serve the demo in 60 s'}:\n${output}`;
  }
  throw new Error(lastFailure);
}

// ---- Reading the page --------------------------------------------------------------------------

/** The scene's background, #e9e4dc. */
const BACKGROUND = [0xe9, 0xe4, 0xdc];

/**
 * The 3D canvas as drawn: copied inside an animation frame right after the demo's own render (its loop
 * registered its next frame first), before the drawing buffer is presented and cleared. Returns how many pixels
 * differ from the background and a grey value per pixel on a coarse grid, to compare two moments.
 */
async function sceneSnapshot(page: Page): Promise<{ width: number; foreground: number; grey: number[] }> {
  return page.evaluate(
    (background) =>
      new Promise((resolve) =>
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
          resolve({ width: copy.width * copy.height, foreground, grey });
        }),
      ),
    BACKGROUND,
  );
}

/** How many grid pixels of two snapshots differ by more than 8 grey levels. */
function changedPixels(a: { grey: number[] }, b: { grey: number[] }): number {
  let changed = 0;
  for (let i = 0; i < Math.min(a.grey.length, b.grey.length); i++)
    if (Math.abs((a.grey[i] as number) - (b.grey[i] as number)) > 8) changed++;
  return changed;
}

// ---- The scenario ------------------------------------------------------------------------------

/** The demo as a user meets it: load, microphone, parameters, backends, stop, an error. */
function demoScenario(title: string, serve: () => Promise<ServedDemo>): void {
  describe(title, () => {
    let browser: Browser;
    let served: ServedDemo;
    let page: Page;
    const errors: string[] = [];
    /** Console warnings, but for Chromium's own notes on the software GL driver ("GPU stall due to ReadPixels"). */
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
        if (message.type() === 'warning' && !message.text().includes('GL Driver Message'))
          warnings.push(message.text());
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
      expect(drawn.foreground / drawn.width).toBeGreaterThan(0.1);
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

demoScenario('demo page, production build (vite build), in Chromium', serveBuild);
demoScenario('demo page through `npm start` (the Vite dev server), in Chromium', serveDev);
