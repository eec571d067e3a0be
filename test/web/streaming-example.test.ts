// examples/streaming as a user runs it: its server.mjs (the stand-in voice agent, a real WebSocket) sends the speech
// fixture (twice over); its page, served with the repository's import map (the built dist/ and three.js), plays it into the
// built-in head, and its Interrupt button stops it. docs/web.md's streaming section shows that main.js verbatim.
import { spawn, type ChildProcess } from 'node:child_process';
import { copyFileSync, mkdirSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import type { Browser, Page } from 'playwright-core';
import {
  IMPORT_MAP_SCRIPT,
  REPO_ROOT,
  launchChromium,
  requireDist,
  startServer,
  type TestServer,
} from '../helpers/browser.js';

const EXAMPLE = join(REPO_ROOT, 'examples/streaming');
const script = join(REPO_ROOT, '.tmp', `streaming-agent-${process.pid}.mjs`);
const reply = join(REPO_ROOT, '.tmp', `streaming-reply-${process.pid}.wav`);

/**
 * The speech fixture twice over (8.8 s), as one WAV: Interrupt must land while the reply still plays, and under the
 * whole suite's load the 4.4 s fixture alone had once played to its end before the click arrived.
 */
function writeLongReply(): void {
  const bytes = readFileSync(join(REPO_ROOT, 'test/fixtures/speech-48000.wav'));
  const at = bytes.indexOf('data');
  const size = bytes.readUInt32LE(at + 4);
  const data = bytes.subarray(at + 8, at + 8 + size);
  const out = Buffer.concat([bytes.subarray(0, at + 8), data, data]);
  out.writeUInt32LE(2 * size, at + 4);
  out.writeUInt32LE(out.length - 8, 4);
  writeFileSync(reply, out);
}

describe('docs/web.md streaming section', () => {
  it('shows examples/streaming/main.js verbatim', () => {
    const markdown = readFileSync(join(REPO_ROOT, 'docs/web.md'), 'utf8');
    const section = markdown.slice(markdown.indexOf('## Streaming TTS / voice agents'));
    expect(/```js\n([\s\S]*?)```/.exec(section)?.[1]).toBe(readFileSync(join(EXAMPLE, 'main.js'), 'utf8'));
  });
});

describe('examples/streaming in Chromium, with its server.mjs', () => {
  let agent: ChildProcess;
  let socketUrl = '';
  let server: TestServer;
  let browser: Browser;
  let page: Page;
  const errors: string[] = [];

  beforeAll(async () => {
    requireDist(['dist/three/index.js']);
    // Run from .tmp/: there `lipsync-live` is the repository's own package (its exports, the built dist/), as it is
    // the installed one in a copy of the example; next to the example's package.json it would not resolve.
    mkdirSync(join(REPO_ROOT, '.tmp'), { recursive: true });
    copyFileSync(join(EXAMPLE, 'server.mjs'), script);
    writeLongReply();
    agent = spawn(process.execPath, [script, reply, '0'], {
      cwd: REPO_ROOT,
      stdio: ['ignore', 'pipe', 'inherit'],
    });
    socketUrl = await new Promise<string>((resolve, reject) => {
      agent.stdout?.on('data', (data: Buffer) => {
        const url = /ws:\/\/[\d.:]+\//.exec(String(data))?.[0];
        if (url) resolve(url);
      });
      agent.on('exit', (code) => reject(new Error(`server.mjs exited with ${code}`)));
    });
    server = await startServer();
    const html = readFileSync(join(EXAMPLE, 'index.html'), 'utf8').replace(
      /<script type="importmap">[\s\S]*?<\/script>/,
      IMPORT_MAP_SCRIPT,
    );
    server.route('/examples/streaming/index.html', html);
    browser = await launchChromium(['--use-angle=swiftshader', '--enable-unsafe-swiftshader']);
    page = await browser.newPage();
    page.on('pageerror', (error) => errors.push(error.message));
    page.on('console', (message) => void (message.type() === 'error' && errors.push(message.text())));
    await page.goto(`${server.origin}/examples/streaming/index.html?socket=${encodeURIComponent(socketUrl)}`);
    await page.waitForFunction(() => 'lipsync' in window, null, { timeout: 30_000 });
  }, 60_000);

  afterAll(async () => {
    await browser?.close();
    await server?.close();
    agent?.kill();
    rmSync(script, { force: true });
    rmSync(reply, { force: true });
  });

  const status = () => page.textContent('#status');
  /** The stream has started playing (an underrun on a loaded machine shows "Waiting for audio…" meanwhile). */
  const speaking = () => /^(Speaking|Waiting for audio)/.test(document.querySelector('#status')?.textContent ?? '');
  /** The largest mouthOpen of the frames the node delivers over `ms` (every frame, however busy the page is). */
  const peakMouth = (ms: number) =>
    page.evaluate(async (ms) => {
      type Node = { on(type: 'frame', listener: (frame: { mouthOpen: number }) => void): () => void };
      let peak = 0;
      const off = (window as unknown as { lipsync: Node }).lipsync.on('frame', (frame) => {
        peak = Math.max(peak, frame.mouthOpen);
      });
      await new Promise((resolve) => setTimeout(resolve, ms));
      off();
      return peak;
    }, ms);

  it('Start streams the reply into the head; Interrupt silences it and rests the mouth', async () => {
    await page.click('#start');
    await page.waitForFunction(speaking, null, { timeout: 30_000 });
    expect(await peakMouth(1500)).toBeGreaterThan(0.1);
    await page.click('#interrupt');
    // On a timeout, say what the page showed instead (under the whole suite's load it once showed "Done.": the
    // 4.4 s reply had ended before the click, hence the longer reply).
    await page
      .waitForFunction(() => document.querySelector('#status')?.textContent?.startsWith('Interrupted'), null, {
        timeout: 30_000,
      })
      .catch(async (error: unknown) => {
        throw new Error(`no "Interrupted" status: "${await status()}"; page errors: ${errors.join('; ') || 'none'}`, {
          cause: error,
        });
      });
    expect(await status()).toMatch(/^Interrupted after \d+\.\d\d s\.$/);
    await page.waitForFunction(
      () => (window as unknown as { lipsync: { weights: { mouthOpen: number } } }).lipsync.weights.mouthOpen === 0,
      null,
      { timeout: 5_000 },
    );
    expect(await peakMouth(1000)).toBe(0);
    expect(errors).toEqual([]);
  }, 60_000);

  it('Start again plays a new reply to its end', async () => {
    await page.click('#start');
    await page.waitForFunction(speaking, null, { timeout: 30_000 });
    expect(await peakMouth(1000)).toBeGreaterThan(0.1);
    await page.waitForFunction(() => document.querySelector('#status')?.textContent === 'Done.', null, {
      timeout: 30_000,
    });
    expect(errors).toEqual([]);
  }, 60_000);
});
