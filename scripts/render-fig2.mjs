// Renders the built-in head in the four states of the paper's Fig. 2 to docs/fig2-*.png, in
// headless Chromium with a software WebGL (SwiftShader), through the real MorphTargetApplier.
// Usage: node scripts/render-fig2.mjs [--rig paper|arkit|vrm|head-vowels] [--view front|side|close|eyes] [--eyes-closed 0..1] [--out DIR] [--prefix NAME]
//   [--vowels] (instead of Fig. 2: the head saying the five vowels a i u e o, each state the frame of the default model
//   with the largest weight of that vowel in test-vectors/inputs/child-vowels.json (needs npm run build), through
//   HEAD_VOWEL_RIG; writes PREFIX-vowel-a.png … and PREFIX-strip.png, prefix default "vowels")
//   [--hide MESH,MESH] (hides meshes by name, to inspect what lies under the skin)
//   [--fps SECONDS] (then measures the frame rate of the live head at 640x480 in this browser)
import { Buffer } from 'node:buffer';
import { build } from 'esbuild';
import { mkdirSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';

const root = fileURLToPath(new URL('..', import.meta.url));
const args = process.argv.slice(2);
const option = (name, fallback) => {
  const at = args.indexOf(`--${name}`);
  return at >= 0 && args[at + 1] ? args[at + 1] : fallback;
};
const vowels = args.includes('--vowels');
const rig = option('rig', vowels ? 'head-vowels' : 'paper');
const view = option('view', 'front');
const outDir = option('out', join(root, 'docs'));
const prefix = option('prefix', vowels ? 'vowels' : 'fig2');
const hide = option('hide', '');
const fpsSeconds = Number(option('fps', '0'));
const detail = option('detail', '1');
const eyesClosed = option('eyes-closed', '');

// The helpers are TypeScript: bundle them for Node once so this script can reuse them.
// Kept two folders deep, as test/helpers/ is, so the helpers' repository root still resolves.
const helpers = join(root, '.tmp', 'helpers', 'browser.mjs');
await build({
  entryPoints: [join(root, 'test/helpers/browser.ts')],
  bundle: true,
  platform: 'node',
  format: 'esm',
  packages: 'external',
  outfile: helpers,
  logLevel: 'silent',
});
const { launchChromium, startServer, bundle } = await import(helpers);

/** Per vowel, the engine frame (default preset, live) with the largest weight of that vowel in the child-vowels input. */
async function vowelStates() {
  const { analyzeBuffer, VOWEL_NAMES } = await import(join(root, 'dist/core/index.js'));
  const { readFileSync } = await import('node:fs');
  const input = JSON.parse(readFileSync(join(root, 'test-vectors/inputs/child-vowels.json'), 'utf8'));
  const frames = analyzeBuffer(Float32Array.from(input.samples), input.sampleRate, { causal: true });
  const states = {};
  for (const name of VOWEL_NAMES) {
    const best = frames.reduce((a, b) => (b.vowels[name] > a.vowels[name] ? b : a));
    const { kiss, lipsClosed, mouthOpen, vowels: weights, time } = best;
    states[`vowel-${name}`] = { kiss, lipsClosed, mouthOpen, vowels: { ...weights } };
    const shown = Object.entries(weights)
      .map(([v, w]) => `${v} ${w.toFixed(2)}`)
      .join(' ');
    process.stderr.write(
      `${name}: frame at ${time.toFixed(3)} s: kiss ${kiss.toFixed(2)} lipsClosed ${lipsClosed.toFixed(2)} mouthOpen ${mouthOpen.toFixed(2)}; ${shown}\n`,
    );
  }
  return states;
}

const server = await startServer();
const browser = await launchChromium(['--use-angle=swiftshader', '--enable-unsafe-swiftshader']);
try {
  server.route('/favicon.ico', '', 'image/x-icon');
  server.route('/fig2.js', await bundle('scripts/fig2-page.ts'));
  server.route(
    '/fig2.html',
    '<!doctype html><meta charset="utf-8"><body style="margin:0"><script type="module" src="/fig2.js"></script>',
  );
  const page = await browser.newPage();
  const errors = [];
  page.on('pageerror', (error) => errors.push(error.message));
  page.on('console', (message) => message.type() === 'error' && errors.push(message.text()));
  await page.goto(
    `${server.origin}/fig2.html?rig=${rig}&view=${view}&hide=${hide}&detail=${detail}&antialias=${fpsSeconds > 0 ? 0 : 1}&eyesClosed=${eyesClosed}`,
  );
  await page.waitForFunction(() => 'renderFig2' in globalThis, null, { timeout: 60_000 });
  const states = vowels ? await vowelStates() : undefined;
  const started = Date.now();
  const images = await page.evaluate((given) => globalThis.renderFig2(given), states);
  const seconds = (Date.now() - started) / 1000;
  if (errors.length) throw new Error(errors.join('\n'));
  mkdirSync(outDir, { recursive: true });
  for (const [name, url] of Object.entries(images)) {
    const file = join(outDir, `${prefix}-${name}.png`);
    writeFileSync(file, Buffer.from(url.slice(url.indexOf(',') + 1), 'base64'));
    process.stderr.write(`wrote ${file}\n`);
  }
  process.stderr.write(`rendered ${Object.keys(images).length - 1} states in ${seconds.toFixed(2)} s\n`);
  if (fpsSeconds > 0) {
    const fps = await page.evaluate((s) => globalThis.measureFps(s), fpsSeconds);
    process.stderr.write(
      `head at 640x480, idle and lip-sync running: ${fps.toFixed(1)} frames/s over ${fpsSeconds} s\n`,
    );
  }
} catch (error) {
  process.stderr.write(`lipsync-live: render-fig2 failed: ${error instanceof Error ? error.message : String(error)}\n`);
  process.exitCode = 1;
} finally {
  await browser.close();
  await server.close();
}
