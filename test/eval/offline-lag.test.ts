import { fileURLToPath } from 'node:url';
import { describe, expect, it } from 'vitest';
import { OFFLINE_PRESETS, summarise } from '../../eval/lib/evaluate.js';
import { loadCorpus, readVisemeTable } from '../../eval/lib/corpus.js';
import { scoreItem } from '../../eval/lib/score.js';
import { engineTrack } from '../../eval/lib/systems.js';

const evalDir = fileURLToPath(new URL('../../eval/', import.meta.url));
const visemes = readVisemeTable(`${evalDir}visemes.json`);
const corpus = loadCorpus(`${evalDir}corpus`, visemes);

// Whatever the model's constants become, the offline shift derived from them must keep the bake on the audio.
describe('the offline bake is aligned with the audio on the committed corpus', () => {
  it.each(OFFLINE_PRESETS)(
    'preset %s: best lag 0 ± 10 ms offline, later live, and no correlation lost',
    (preset) => {
      const pooled = (causal: boolean) =>
        summarise(
          corpus.items,
          corpus.items.map((item) => scoreItem(item, engineTrack(item, { preset, causal }), visemes.targets)),
        ).pooled;
      const live = pooled(true);
      const offline = pooled(false);
      expect(Math.abs(offline.bestLagMs)).toBeLessThanOrEqual(10);
      expect(live.bestLagMs).toBeGreaterThanOrEqual(20);
      expect(offline.openR).toBeGreaterThanOrEqual(live.openR - 0.01);
      expect(offline.openR0).toBeGreaterThan(live.openR0);
      expect(offline.closureRate ?? 0).toBeGreaterThanOrEqual((live.closureRate ?? 0) - 0.02);
    },
    60_000,
  );
});
