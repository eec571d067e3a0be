import { fileURLToPath } from 'node:url';
import { describe, expect, it } from 'vitest';
import { loadCorpus, readVisemeTable } from '../../eval/lib/corpus.js';
import { runWawa } from '../../eval/lib/wawa.js';

const evalDir = fileURLToPath(new URL('../../eval/', import.meta.url));

describe('wawa-lipsync in headless Chromium', () => {
  it('plays a corpus item into the library and records a viseme per animation frame', async () => {
    const corpus = loadCorpus(`${evalDir}corpus`, readVisemeTable(`${evalDir}visemes.json`));
    const item = corpus.items.reduce((shortest, candidate) =>
      candidate.duration < shortest.duration ? candidate : shortest,
    );
    const { tracks, contextRate } = await runWawa([item], () => {});
    const track = tracks[0];
    expect(contextRate).toBeGreaterThan(0);
    expect(track).toBeDefined();
    if (!track) return;
    // requestAnimationFrame at ~60 Hz over the whole file (allowing a slow, shared machine).
    expect(track.times.length).toBeGreaterThan(item.duration * 20);
    for (let i = 1; i < track.times.length; i++)
      expect(track.times[i]).toBeGreaterThanOrEqual(track.times[i - 1] as number);
    expect(track.times[track.times.length - 1]).toBeGreaterThan(item.duration - 0.1);
    expect(Math.max(...Array.from(track.mouthOpen))).toBeGreaterThan(0);
  }, 60_000);
});
