// Screenshots of the demo page while the fake microphone plays the bundled speech sample:
// docs/demo.png (1100×760) and docs/demo-phone.png (390×844), and the timeline with the vowel bars beside it
// (demo-vowels.png, from the 1100-wide page), in headless Chromium; then reads the
// page's fps readout at 640×480 once a second for --fps-seconds and prints the readings on stderr.
// The page is the one the README's `npm start` serves (the Vite dev server, on a free port), so the pictures
// show what a user gets from that command; test/demo.test.ts checks the production build as well.
// Usage: node scripts/screenshot-demo.mjs [--out DIR] [--seconds N] [--fps-seconds N]
import { build as bundleForNode } from 'esbuild';
import { mkdirSync } from 'node:fs';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';

const root = fileURLToPath(new URL('..', import.meta.url));
const args = process.argv.slice(2);
const option = (name, fallback) => {
  const at = args.indexOf(`--${name}`);
  return at >= 0 && args[at + 1] ? args[at + 1] : fallback;
};
const outDir = option('out', join(root, 'docs'));
const seconds = Number(option('seconds', '5'));
const fpsSeconds = Number(option('fps-seconds', '15'));

// Kept two folders deep, as test/helpers/ is, so the helpers' repository root still resolves.
const helpers = join(root, '.tmp', 'helpers', 'browser.mjs');
const devServer = join(root, '.tmp', 'helpers', 'dev-server.mjs');
for (const [entry, outfile] of [
  ['test/helpers/browser.ts', helpers],
  ['demo/dev-server.ts', devServer],
]) {
  await bundleForNode({
    entryPoints: [join(root, entry)],
    bundle: true,
    platform: 'node',
    format: 'esm',
    packages: 'external',
    outfile,
    logLevel: 'silent',
  });
}
const { launchChromium } = await import(helpers);
const { startDemoDevServer } = await import(devServer);

// No file watching: an edit elsewhere in the tree must not reload the page mid-screenshot.
const server = await startDemoDevServer({ root, watch: false });
const browser = await launchChromium([
  '--use-angle=swiftshader',
  '--enable-unsafe-swiftshader',
  `--use-file-for-fake-audio-capture=${join(root, 'test/fixtures/speech-48000.wav')}`,
]);
try {
  mkdirSync(outDir, { recursive: true });
  for (const [name, viewport] of [
    ['demo', { width: 1100, height: 760 }],
    ['demo-phone', { width: 390, height: 844 }],
  ]) {
    const page = await browser.newPage({ viewport });
    const errors = [];
    page.on('pageerror', (error) => errors.push(error.message));
    page.on('console', (message) => message.type() === 'error' && errors.push(message.text()));
    await page.goto(`${server.origin}/`);
    await page.waitForFunction(() => 'lipsyncDemo' in globalThis, null, { timeout: 60_000 });
    await page.click('#mic');
    // A fresh browser takes a few seconds to start the context, the worklet and the fake device.
    await page.waitForFunction(
      () => globalThis.document.getElementById('status')?.textContent?.startsWith('Listening'),
      null,
      {
        timeout: 60_000,
      },
    );
    await page.waitForTimeout(seconds * 1000);
    if (errors.length) throw new Error(errors.join('\n'));
    const file = join(outDir, `${name}.png`);
    await page.screenshot({ path: file, fullPage: name === 'demo-phone' });
    process.stderr.write(`wrote ${file}\n`);
    if (name === 'demo') {
      const plots = join(outDir, 'demo-vowels.png');
      await page.locator('.timeline-row').screenshot({ path: plots });
      process.stderr.write(`wrote ${plots}\n`);
    }
    await page.close();
  }
  const page = await browser.newPage({ viewport: { width: 640, height: 480 } });
  await page.goto(`${server.origin}/`);
  await page.waitForFunction(() => 'lipsyncDemo' in globalThis, null, { timeout: 60_000 });
  await page.click('#mic');
  await page.waitForTimeout(3000);
  const readings = [];
  for (let second = 0; second < fpsSeconds; second++) {
    await page.waitForTimeout(1000);
    readings.push(Number.parseFloat((await page.textContent('#fps')) ?? ''));
  }
  const canvasSize = await page.evaluate(() => {
    const scene = globalThis.document.getElementById('scene');
    return `${scene.clientWidth}×${scene.clientHeight}`;
  });
  const sorted = readings.filter(Number.isFinite).sort((a, b) => a - b);
  process.stderr.write(
    `fps at 640×480 (canvas ${canvasSize} CSS px, ${fpsSeconds} readings): ${readings.join(' ')}; median ${sorted[sorted.length >> 1]}\n`,
  );
  await page.close();
} catch (error) {
  process.stderr.write(
    `lipsync-live: screenshot-demo failed: ${error instanceof Error ? error.message : String(error)}\n`,
  );
  process.exitCode = 1;
} finally {
  await browser.close();
  await server.close();
}
