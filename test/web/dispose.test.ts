import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import type { CDPSession, Page } from 'playwright-core';
import { BROWSERS, launchBrowser, type TestBrowser, type TestServer } from '../helpers/browser.js';
import { openTestPage, serveWebPage } from './harness.js';

const FIXTURE = '/test/fixtures/speech-48000.wav';

let server: TestServer;

beforeAll(async () => {
  server = await serveWebPage();
}, 60_000);

afterAll(async () => {
  await server?.close();
});

/** Live Web Audio nodes by type, from the DevTools protocol (created minus destroyed), and all ever created. */
async function watchNodes(cdp: CDPSession): Promise<{ live: Map<string, string>; created: string[] }> {
  const live = new Map<string, string>();
  const created: string[] = [];
  cdp.on('WebAudio.audioNodeCreated', (event) => {
    live.set(event.node.nodeId, event.node.nodeType);
    created.push(event.node.nodeType);
  });
  cdp.on('WebAudio.audioNodeWillBeDestroyed', (event) => live.delete(event.nodeId));
  await cdp.send('WebAudio.enable');
  return { live, created };
}

function count(live: Map<string, string>, type: string): number {
  return [...live.values()].filter((each) => each === type).length;
}

async function heapAfterGc(cdp: CDPSession): Promise<number> {
  for (let i = 0; i < 3; i++) await cdp.send('HeapProfiler.collectGarbage');
  const usage = await cdp.send('Runtime.getHeapUsage');
  return usage.usedSize;
}

describe.each(BROWSERS)('%s: dispose()', (name) => {
  let browser: TestBrowser;

  beforeAll(async () => {
    browser = await launchBrowser(name);
  }, 60_000);

  afterAll(async () => {
    await browser?.close();
  });

  for (const backend of ['worklet', 'analyser'] as const) {
    it(`${backend}: leaves no listener, no animation frame, no timer, no frame and no open track`, async () => {
      const page = await openTestPage(browser, `${server.origin}/page.html`);
      try {
        await page.evaluate(() => window.T.instrument());
        const run = await page.evaluate(([backend, url]) => window.T.disposeRun(backend, url), [
          backend,
          FIXTURE,
        ] as const);
        expect(run.framesDuring).toBeGreaterThan(10);
        expect(run.during.listeners).toBeGreaterThan(run.baseline.listeners);
        if (backend === 'analyser') expect(run.during.animationFrames).toBe(1);
        expect(run.after.listeners, run.after.detail.join(', ')).toBe(run.baseline.listeners);
        expect(run.after.animationFrames).toBe(0);
        expect(run.after.timers).toBe(run.baseline.timers);
        expect(run.framesAfterDispose).toBe(0);
        expect(run.state).toBe('disposed');
        expect(run.worklet).toBe(false);
        expect(run.analyser).toBe(false);
        expect(run.microphoneTrack).toBe('ended');
        // A stream the application passed in is the application's: it is disconnected, not stopped.
        expect(run.streamTrack).toBe('live');
        expect(run.onAfterDispose).toBe('function');
      } finally {
        await page.close();
      }
    }, 60_000);
  }

  it('settles even while the context is suspended', async () => {
    const page = await openTestPage(browser, `${server.origin}/page.html`);
    try {
      expect(await page.evaluate(() => window.T.disposeWhileSuspended())).toBe('resolved');
    } finally {
      await page.close();
    }
  }, 30_000);

  // Chromium only: the node count and the heap come from its DevTools protocol.
  it.runIf(name === 'chromium')(
    '100 create/dispose cycles per backend free their nodes and do not grow the heap',
    async () => {
      const page: Page = (await openTestPage(browser, `${server.origin}/page.html`)).chromium as Page;
      try {
        const cdp = await page.context().newCDPSession(page);
        const { live, created } = await watchNodes(cdp);
        await page.evaluate(() => window.T.createDisposeCycles(20, 'worklet'));
        await page.evaluate(() => window.T.createDisposeCycles(20, 'analyser'));
        const before = await heapAfterGc(cdp);
        expect(await page.evaluate(() => window.T.createDisposeCycles(100, 'worklet'))).toBe(100);
        expect(await page.evaluate(() => window.T.createDisposeCycles(100, 'analyser'))).toBe(100);
        const after = await heapAfterGc(cdp);
        // Node destruction is reported after the collection; give the audio thread a moment.
        await page.waitForTimeout(300);
        const growth = after - before;
        console.log(
          `heap before ${(before / 1024).toFixed(0)} KiB, after 200 more cycles ${(after / 1024).toFixed(0)} KiB (${(growth / 1024).toFixed(1)} KiB); live AudioWorklet nodes ${count(live, 'AudioWorklet')}, Analyser ${count(live, 'Analyser')}`,
        );
        expect(growth).toBeLessThan(512 * 1024);
        expect(created.filter((type) => type === 'AudioWorklet').length).toBeGreaterThanOrEqual(120);
        expect(count(live, 'AudioWorklet')).toBeLessThanOrEqual(2);
        expect(count(live, 'Analyser')).toBeLessThanOrEqual(2);
      } finally {
        await page.close();
      }
    },
    120_000,
  );

  // Firefox exposes no count of live audio nodes or of the heap to a test, so there the cycles show that creation
  // and disposal repeat cleanly (each node delivers its first frame), nothing about memory.
  it.runIf(name === 'firefox')(
    'create/dispose cycles per backend each deliver a frame',
    async () => {
      const page = await openTestPage(browser, `${server.origin}/page.html`);
      try {
        expect(await page.evaluate(() => window.T.createDisposeCycles(30, 'worklet'))).toBe(30);
        expect(await page.evaluate(() => window.T.createDisposeCycles(30, 'analyser'))).toBe(30);
        expect(page.errors).toEqual([]);
      } finally {
        await page.close();
      }
    },
    120_000,
  );
});
