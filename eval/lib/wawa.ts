import { launchChromium, startServer, bundle } from '../../test/helpers/browser.js';
import { encodeWav16 } from './corpus.js';
import { wawaTrack } from './systems.js';
import type { Track } from './score.js';
import type { Audio } from './systems.js';

/** Pages that play items at the same time (each plays in real time). */
export const WAWA_PARALLEL_PAGES = 4;

interface PageResult {
  times: number[];
  visemes: string[];
  contextRate: number;
}

const PAGE_HTML =
  '<!doctype html><meta charset="utf-8"><title>wawa-lipsync eval</title><script type="module" src="/wawa-page.js"></script>';

/**
 * Runs wawa-lipsync 0.0.2 for real in headless Chromium: each item plays in real time into the
 * library's own AnalyserNode while `processAudio()` runs once per animation frame, as its README
 * shows. Returns one track per item, in order, with the context rate Chromium used.
 */
export async function runWawa(
  audios: readonly Audio[],
  log: (line: string) => void,
): Promise<{ tracks: Track[]; contextRate: number }> {
  const server = await startServer();
  const browser = await launchChromium();
  try {
    server.route('/index.html', PAGE_HTML);
    server.route('/wawa-page.js', await bundle('eval/lib/wawa-page.ts'));
    audios.forEach((audio, index) =>
      server.route(`/item-${index}.wav`, Buffer.from(encodeWav16(audio.samples, audio.sampleRate))),
    );
    const tracks: Track[] = new Array(audios.length);
    let contextRate = 0;
    let next = 0;
    const worker = async () => {
      const page = await browser.newPage();
      await page.goto(`${server.origin}/index.html`);
      await page.waitForFunction(() => 'runWawaItem' in window);
      while (next < audios.length) {
        const index = next++;
        const result = (await page.evaluate(
          (url) => (window as unknown as { runWawaItem(url: string): Promise<PageResult> }).runWawaItem(url),
          `/item-${index}.wav`,
        )) as PageResult;
        if (result.times.length === 0)
          throw new Error('lipsync-live: wawa-lipsync produced no frames (is requestAnimationFrame running?)');
        contextRate = result.contextRate;
        tracks[index] = wawaTrack(result.times, result.visemes);
        log(`wawa-lipsync: item ${index + 1}/${audios.length}, ${result.times.length} frames`);
      }
      await page.close();
    };
    await Promise.all(Array.from({ length: Math.min(WAWA_PARALLEL_PAGES, audios.length) }, worker));
    return { tracks, contextRate };
  } finally {
    await browser.close();
    await server.close();
  }
}
