import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import type { Browser, Page } from 'playwright-core';
import { applyRig, type LipWeights } from '../../src/core/index.js';
import {
  bundle,
  IMPORT_MAP_SCRIPT,
  launchChromium,
  requireDist,
  startServer,
  type TestServer,
} from '../helpers/browser.js';

interface DriveResult {
  bytes: number;
  rig: string;
  missing: string[];
  influences: Record<string, Record<string, number>>;
}
interface Rendered {
  pixels: number[][];
  width: number;
  height: number;
  renderer: string;
}

let browser: Browser;
let server: TestServer;
let page: Page;
const errors: string[] = [];

beforeAll(async () => {
  // The page takes lipsync-live and lipsync-live/three from the built dist/ and three from node_modules, through
  // its import map, as a page without a bundler does; only the page's own code is bundled.
  requireDist(['dist/three/index.js']);
  server = await startServer();
  server.route('/favicon.ico', '', 'image/x-icon');
  server.route(
    '/glb.js',
    await bundle('test/three/pages/glb-page.ts', { shipped: true, external: ['three', 'three/*'] }),
  );
  server.route(
    '/glb.html',
    `<!doctype html><meta charset="utf-8">${IMPORT_MAP_SCRIPT}<body><script type="module" src="/glb.js"></script>`,
  );
  browser = await launchChromium(['--use-angle=swiftshader', '--enable-unsafe-swiftshader']);
  page = await browser.newPage();
  page.on('pageerror', (error) => errors.push(error.message));
  page.on('console', (message) => void (message.type() === 'error' && errors.push(message.text())));
  await page.goto(`${server.origin}/glb.html`);
  await page.waitForFunction(() => 'glbCase' in globalThis);
}, 60_000);

afterAll(async () => {
  await browser?.close();
  await server?.close();
});

async function glbCase(weights: LipWeights): Promise<{ arkit: DriveResult; oculus: DriveResult }> {
  return page.evaluate((w) => (globalThis as unknown as { glbCase: (w: LipWeights) => never }).glbCase(w), weights);
}

describe('generated GLB avatars in Chromium', () => {
  it('an ARKit-named GLB is detected and its mouth targets follow the ARKit table on every mesh', async () => {
    const weights = { kiss: 0.2, lipsClosed: 0.1, mouthOpen: 0.9 };
    const { arkit } = await glbCase(weights);
    expect(arkit.bytes).toBeGreaterThan(0);
    expect(arkit.rig).toBe('arkit');
    expect(arkit.missing).toEqual([]);
    const expected = applyRig(weights, 'arkit');
    for (const [name, value] of Object.entries(expected))
      expect(arkit.influences['Face']?.[name]).toBeCloseTo(value, 6);
    expect(arkit.influences['Teeth']?.['jawOpen']).toBeCloseTo(expected['jawOpen'] ?? -1, 6);
    expect(arkit.influences['Face']?.['jawOpen']).toBeGreaterThan(0.5);
    expect(arkit.influences['Face']?.['eyeBlinkLeft']).toBe(0);
    expect(arkit.influences['Face']?.['mouthSmileLeft']).toBe(0);
    expect(errors).toEqual([]);
  });

  it('an Oculus-viseme GLB is detected and driven: open vowel on viseme_aa, rounding on viseme_U', async () => {
    const open = (await glbCase({ kiss: 0, lipsClosed: 0, mouthOpen: 1 })).oculus;
    expect(open.rig).toBe('oculus');
    expect(open.influences['Wolf3D_Head']?.['viseme_aa']).toBe(1);
    expect(open.influences['Wolf3D_Teeth']?.['viseme_aa']).toBe(1);
    expect(open.influences['Wolf3D_Head']?.['viseme_sil']).toBe(0);
    expect(open.influences['Wolf3D_Head']?.['eyeBlinkLeft']).toBe(0);
    const round = (await glbCase({ kiss: 1, lipsClosed: 0, mouthOpen: 0 })).oculus;
    expect(round.influences['Wolf3D_Head']?.['viseme_U']).toBe(1);
    expect(round.influences['Wolf3D_Head']?.['viseme_aa']).toBe(0);
    const silent = (await glbCase({ kiss: 0, lipsClosed: 0, mouthOpen: 0 })).oculus;
    expect(silent.influences['Wolf3D_Head']?.['viseme_sil']).toBe(1);
    expect(errors).toEqual([]);
  });
});

describe('what the page ran', () => {
  it('the built dist/three and dist/core, three.js from node_modules, nothing of src/', () => {
    expect(server.requests).toEqual(
      expect.arrayContaining([
        '/glb.js',
        '/dist/three/index.js',
        '/dist/core/index.js',
        '/node_modules/three/build/three.module.js',
      ]),
    );
    expect(server.requests.filter((path) => path.startsWith('/src/') || path.endsWith('.ts'))).toEqual([]);
  });
});

describe('built-in head in WebGL', () => {
  it('renders, and each Fig. 2 state changes the pixels of the mouth', async () => {
    const states: LipWeights[] = [
      { kiss: 0, lipsClosed: 0, mouthOpen: 0 },
      { kiss: 1, lipsClosed: 0, mouthOpen: 0 },
      { kiss: 0, lipsClosed: 1, mouthOpen: 0 },
      { kiss: 0, lipsClosed: 0, mouthOpen: 1 },
    ];
    const rendered = await page.evaluate(
      (s) => (globalThis as unknown as { renderHead: (s: LipWeights[]) => Rendered }).renderHead(s),
      states,
    );
    expect(errors).toEqual([]);
    const [neutral, ...shaped] = rendered.pixels as [number[], ...number[][]];
    // The mouth region is not the flat background: the head is drawn.
    const background = [0xe9, 0xe4, 0xdc];
    let drawn = 0;
    for (let i = 0; i < neutral.length; i += 4) {
      if (Math.abs((neutral[i] as number) - (background[0] as number)) > 8) drawn++;
    }
    expect(drawn / (neutral.length / 4)).toBeGreaterThan(0.9);
    // Each shape changes a visible share of the mouth region, and the open mouth darkens it.
    const changed = (a: number[], b: number[]) => {
      let count = 0;
      for (let i = 0; i < a.length; i += 4) {
        const difference =
          Math.abs((a[i] as number) - (b[i] as number)) +
          Math.abs((a[i + 1] as number) - (b[i + 1] as number)) +
          Math.abs((a[i + 2] as number) - (b[i + 2] as number));
        if (difference > 30) count++;
      }
      return count / (a.length / 4);
    };
    for (const image of shaped) expect(changed(neutral, image)).toBeGreaterThan(0.15);
    const darkness = (image: number[]) => {
      let dark = 0;
      for (let i = 0; i < image.length; i += 4)
        if ((image[i] as number) + (image[i + 1] as number) + (image[i + 2] as number) < 120) dark++;
      return dark;
    };
    expect(darkness(shaped[2] as number[])).toBeGreaterThan(darkness(neutral) + 1000);
  }, 60_000);
});
