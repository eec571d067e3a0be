// The consumer matrix: the packed tarball installed from the npm cache into scratch copies of examples/, served the
// ways users serve it (Vite dev, Vite build, esbuild with the documented worklet copy, a page with an import map and
// no bundler), opened in Chromium and Firefox with a microphone that plays speech, Start clicked. Each page must run
// the worklet backend with the `default` preset, move the mouth, log no error and request nothing off its origin.
import { cpSync, mkdirSync, mkdtempSync, readFileSync, readdirSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import {
  SPEECH_WAV,
  launchChromiumEngine,
  launchFirefoxEngine,
  virtualDisplay,
  type ConsumerPage,
  type Engine,
  type EngineName,
} from './engines.js';
import {
  lockedVersion,
  packRepository,
  run,
  scratchProject,
  serveDirectory,
  startViteDev,
  type StaticServer,
} from './scratch.js';

interface Scenario {
  /** e.g. `live-three, Vite dev`. */
  name: string;
  /** Set once the servers run. */
  url: () => string;
  /** `fallback`: the worklet file is missing, the page must say so. */
  expect: 'worklet' | 'fallback';
  /** AudioContexts the page makes (React StrictMode mounts twice in development). */
  contexts: number;
  /** Waits this long before Start (longer than the node's silence timeout: the page must still show no error). */
  idleBeforeStart?: number;
}

/** What the test reads in the page, set by the init script and by the example (`window.lipsync`). */
interface PageGlobals {
  lipsync?: {
    backend: string;
    transport: string | null;
    state: string;
    options: { preset: string };
    lastError: { code: string; message: string } | null;
    weights: { mouthOpen: number };
    context: unknown;
    on(type: 'frame', listener: (frame: { mouthOpen: number }) => void): () => void;
  };
  __consumer: {
    contexts: { state: string }[];
    constraints: string[];
    peak: { frames: number; frame: number; weights: number };
  };
}

/**
 * Before any script of the page: counts the AudioContexts it makes and records the getUserMedia constraints. With
 * `speech` (base64 WAV; Firefox, whose fake microphone is a tone) getUserMedia returns a stream playing it in a loop.
 */
function initScript(speech: string | null): string {
  return `(() => {
  const Native = globalThis.AudioContext;
  const state = { contexts: [], constraints: [], peak: { frames: 0, frame: 0, weights: 0 } };
  globalThis.__consumer = state;
  globalThis.AudioContext = class extends Native {
    constructor(...args) { super(...args); state.contexts.push(this); }
  };
  const speech = ${JSON.stringify(speech)};
  const media = navigator.mediaDevices;
  const real = media.getUserMedia.bind(media);
  media.getUserMedia = async (constraints) => {
    state.constraints.push(JSON.stringify(constraints));
    if (!speech) return real(constraints);
    const context = new Native();
    const bytes = Uint8Array.from(atob(speech), (c) => c.charCodeAt(0));
    const buffer = await context.decodeAudioData(bytes.buffer);
    const source = new AudioBufferSourceNode(context, { buffer, loop: true });
    const destination = context.createMediaStreamDestination();
    source.connect(destination);
    source.start();
    await context.resume();
    return destination.stream;
  };
})();`;
}

const scratch = mkdtempSync(join(tmpdir(), 'lipsync-consumer-'));
const servers: StaticServer[] = [];
const origins: Record<string, string> = {};
const timings: Record<string, number> = {};

const scenarios: Scenario[] = [
  {
    name: 'live-three, Vite dev',
    url: () => `${origins['three-dev']}/`,
    expect: 'worklet',
    contexts: 1,
    idleBeforeStart: 2500,
  },
  { name: 'live-three, Vite build', url: () => `${origins['three-build']}/`, expect: 'worklet', contexts: 1 },
  {
    name: 'live-three, esbuild + worklet copy',
    url: () => `${origins['esbuild']}/out/`,
    expect: 'worklet',
    contexts: 1,
  },
  { name: 'live-three, import map, no bundler', url: () => `${origins['importmap']}/`, expect: 'worklet', contexts: 1 },
  {
    name: 'react-three-fiber, Vite dev (StrictMode)',
    url: () => `${origins['r3f-dev']}/`,
    expect: 'worklet',
    contexts: 2,
  },
  { name: 'react-three-fiber, Vite build', url: () => `${origins['r3f-build']}/`, expect: 'worklet', contexts: 1 },
  {
    name: 'live-three, esbuild without the worklet copy: the fallback is shown',
    url: () => `${origins['esbuild']}/missing/`,
    expect: 'fallback',
    contexts: 1,
  },
];

async function timed<T>(label: string, work: () => Promise<T>): Promise<T> {
  const start = performance.now();
  try {
    return await work();
  } finally {
    timings[label] = Math.round(performance.now() - start);
  }
}

beforeAll(async () => {
  const tarball = await timed('pack', () => packRepository(scratch));
  const [three, r3f, esbuild, importmap] = await timed('install', () =>
    Promise.all([
      scratchProject('live-three', join(scratch, 'live-three'), tarball),
      scratchProject('react-three-fiber', join(scratch, 'react-three-fiber'), tarball),
      // esbuild instead of Vite, as an esbuild user's project would have it.
      scratchProject('live-three', join(scratch, 'esbuild'), tarball, {
        production: true,
        extra: { esbuild: `^${lockedVersion('esbuild')}` },
      }),
      // No bundler at all: the example's dependencies only (lipsync-live, three).
      scratchProject('live-three', join(scratch, 'importmap'), tarball, { production: true }),
    ]),
  );
  const vite = (dir: string) => join(dir, 'node_modules/vite/bin/vite.js');
  await timed('builds', async () => {
    await Promise.all([
      run(process.execPath, [vite(three), 'build', '--logLevel', 'warn'], three),
      run(process.execPath, [vite(r3f), 'build', '--logLevel', 'warn'], r3f),
      run(join(esbuild, 'node_modules/.bin/esbuild'), ['main.js', '--bundle', '--format=esm', '--outdir=out'], esbuild),
    ]);
    // The documented copy for esbuild: the worklet next to the bundle. `missing/` is the same page without it.
    cpSync(join(esbuild, 'index.html'), join(esbuild, 'out/index.html'));
    mkdirSync(join(esbuild, 'missing'));
    cpSync(join(esbuild, 'out'), join(esbuild, 'missing'), { recursive: true });
    cpSync(
      join(esbuild, 'node_modules/lipsync-live/dist/web/lipsync.worklet.js'),
      join(esbuild, 'out/lipsync.worklet.js'),
    );
  });
  await timed('servers', async () => {
    const start = async (key: string, server: Promise<StaticServer>) => {
      const started = await server;
      servers.push(started);
      origins[key] = started.origin;
    };
    await Promise.all([
      start('three-dev', startViteDev(three)),
      start('r3f-dev', startViteDev(r3f)),
      start('three-build', serveDirectory(join(three, 'dist'))),
      start('r3f-build', serveDirectory(join(r3f, 'dist'))),
      start('esbuild', serveDirectory(esbuild)),
      start('importmap', serveDirectory(importmap)),
    ]);
  });
}, 300_000);

afterAll(async () => {
  await Promise.all(servers.map((server) => server.close()));
  rmSync(scratch, { recursive: true, force: true });
  console.log(`consumer matrix timings (ms): ${JSON.stringify(timings)}`);
});

describe('the built package in scratch projects', () => {
  it('Vite build emits the worklet as an asset, for both examples', () => {
    for (const example of ['live-three', 'react-three-fiber']) {
      const assets = readdirSync(join(scratch, example, 'dist/assets'));
      expect(
        assets.some((file) => /^lipsync\.worklet.*\.js$/.test(file)),
        `${example}: ${assets.join(', ')}`,
      ).toBe(true);
    }
  });
});

/** Opens a scenario's page, clicks Start, and reports what the page shows. */
async function visit(engine: Engine, scenario: Scenario, speech: string | null) {
  const page: ConsumerPage = await engine.newPage(initScript(speech));
  try {
    await page.goto(scenario.url());
    await page.waitFor(() => (globalThis as unknown as PageGlobals).lipsync?.backend, 60_000);
    await page.evaluate(() => {
      const { lipsync, __consumer: state } = globalThis as unknown as PageGlobals;
      lipsync?.on('frame', (frame) => {
        state.peak.frames++;
        state.peak.frame = Math.max(state.peak.frame, frame.mouthOpen);
      });
      setInterval(() => (state.peak.weights = Math.max(state.peak.weights, lipsync?.weights.mouthOpen ?? 0)), 10);
    });
    if (scenario.idleBeforeStart) await new Promise((resolve) => setTimeout(resolve, scenario.idleBeforeStart));
    // Before any gesture the browser keeps the page's AudioContext suspended.
    const before = await page.evaluate(() => (globalThis as unknown as PageGlobals).lipsync?.state);
    const status = () => page.evaluate(() => document.querySelector('#status')?.textContent ?? '');
    if (scenario.expect === 'fallback') {
      await page.waitFor(() => document.querySelector('#status')?.textContent?.includes('lipsync-live:'), 10_000);
    } else {
      await page.waitFor(() => !(document.querySelector('#start') as HTMLButtonElement | null)?.disabled, 30_000);
      await page.click('#start');
      await page.waitFor(() => (globalThis as unknown as PageGlobals).__consumer.peak.frame > 0.3, 30_000);
      // A little more speech, for the synchronous weights read by the render loop to catch a peak too.
      await page.waitFor(() => (globalThis as unknown as PageGlobals).__consumer.peak.weights > 0.3, 10_000);
    }
    const shown = await page.evaluate(() => {
      const { lipsync, __consumer: state } = globalThis as unknown as PageGlobals;
      const canvas = document.querySelector('canvas');
      return {
        backend: lipsync?.backend,
        preset: lipsync?.options.preset,
        state: lipsync?.state,
        lastError: lipsync?.lastError?.code ?? null,
        contexts: state.contexts.map((context) => context.state),
        nodeInLastContext: lipsync?.context === state.contexts[state.contexts.length - 1],
        constraints: state.constraints,
        peak: state.peak,
        canvas: canvas ? canvas.width * canvas.height : 0,
      };
    });
    const origin = new URL(scenario.url()).origin;
    const foreign = page.requests.filter(
      (url) => !url.startsWith(`${origin}/`) && !url.startsWith('data:') && !url.startsWith('blob:'),
    );
    return {
      ...shown,
      before,
      status: await status(),
      problems: [...page.problems],
      warnings: [...page.warnings],
      foreign,
    };
  } finally {
    await page.close();
  }
}

const engines: {
  name: EngineName;
  launch: () => Promise<{ engine: Engine; speech: string | null; close(): Promise<void> }>;
}[] = [
  {
    name: 'chromium',
    launch: async () => {
      const engine = await launchChromiumEngine();
      return { engine, speech: null, close: () => engine.close() };
    },
  },
  {
    name: 'firefox',
    launch: async () => {
      const display = await virtualDisplay();
      const engine = await launchFirefoxEngine(display.display);
      const speech = readFileSync(SPEECH_WAV).toString('base64');
      return {
        engine,
        speech,
        close: async () => {
          await engine.close();
          await display.close();
        },
      };
    },
  },
];

for (const { name, launch } of engines) {
  describe(`the examples as users serve them, in ${name}`, () => {
    let launched: Awaited<ReturnType<typeof launch>> | null = null;
    beforeAll(async () => {
      launched = await launch();
    }, 120_000);
    afterAll(async () => {
      await launched?.close();
    });

    for (const scenario of scenarios) {
      it(
        scenario.name,
        async () => {
          const started = performance.now();
          const shown = await visit(launched!.engine, scenario, launched!.speech);
          timings[`${name}: ${scenario.name}`] = Math.round(performance.now() - started);
          const context = JSON.stringify(shown);
          expect(shown.foreign, context).toEqual([]);
          expect(shown.canvas, context).toBeGreaterThan(0);
          expect(shown.contexts, context).toHaveLength(scenario.contexts);
          expect(shown.nodeInLastContext, context).toBe(true);
          if (scenario.expect === 'fallback') {
            // The weaker model is never a silent change: the page shows the node's own message.
            expect(shown.backend, context).toBe('analyser');
            expect(shown.preset, context).toBe('paper');
            expect(shown.lastError, context).toBe('worklet-unavailable');
            expect(shown.status, context).toMatch(/analyser backend with the paper preset instead of "default"/);
            // The one error is the browser's report of the missing file.
            expect(shown.problems.length, context).toBeLessThanOrEqual(2);
            for (const problem of shown.problems) expect(problem, context).toMatch(/worklet|404|Not Found/i);
            return;
          }
          expect(shown.problems, context).toEqual([]);
          // Chromium's word for nodes made in a closed context (createLipSync must reject there, not build a node).
          expect(
            shown.warnings.filter((text) => /closed/i.test(text)),
            context,
          ).toEqual([]);
          expect(shown.before, context).toBe('suspended');
          expect(shown.backend, context).toBe('worklet');
          expect(shown.preset, context).toBe('default');
          expect(shown.state, context).toBe('running');
          expect(shown.lastError, context).toBeNull();
          expect(shown.status, context).not.toMatch(/lipsync-live:/);
          expect(shown.peak.frame, context).toBeGreaterThan(0.3);
          expect(shown.peak.weights, context).toBeGreaterThan(0.3);
          // StrictMode's first mount: its context closed by the hook's cleanup, the node lives in the second.
          for (const state of shown.contexts.slice(0, -1)) expect(state, context).toBe('closed');
          expect(shown.contexts.at(-1), context).toBe('running');
          const [constraints] = shown.constraints.map((text) => JSON.parse(text) as { audio: Record<string, unknown> });
          expect(constraints?.audio, context).toMatchObject({
            echoCancellation: false,
            noiseSuppression: false,
            autoGainControl: false,
          });
        },
        90_000,
      );
    }
  });
}
