// The tables are written once, in src/core/tables/*.json; scripts/tables.mjs derives the `as const` TypeScript
// modules next to them and the Python package's copy. This fails while either is stale (run `npm run build`).
import { readFileSync, readdirSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { describe, expect, expectTypeOf, it } from 'vitest';
import { derived } from '../../scripts/tables.mjs';
import { PRESETS, RIGS } from '../../src/core/index.js';
import { DEFAULT_MODEL_TUNING, VOCAL_TRACT_ESTIMATION, PAPER_BAND_EDGES_HZ } from '../../src/core/dsp.js';
import type { ChannelOf, PresetName, RigName } from '../../src/core/index.js';

const tablesDir = fileURLToPath(new URL('../../src/core/tables/', import.meta.url));

/** A table's JSON without its "//" documentation keys. */
function data(name: string): unknown {
  return JSON.parse(readFileSync(`${tablesDir}${name}.json`, 'utf8'), (key, value: unknown) => {
    if (value !== null && typeof value === 'object' && !Array.isArray(value)) {
      return Object.fromEntries(Object.entries(value).filter(([k]) => !k.startsWith('//')));
    }
    return value;
  });
}

describe('shared tables', () => {
  it('the generated modules and the Python copy are current', async () => {
    for (const { file, contents } of await derived()) {
      expect(readFileSync(file, 'utf8'), `${file} is stale: run node scripts/tables.mjs`).toBe(contents);
    }
  });

  it('every table has its JSON, its module and nothing else', () => {
    const files = readdirSync(tablesDir).sort();
    const names = files.filter((file) => file.endsWith('.json')).map((file) => file.slice(0, -5));
    expect(files).toEqual(names.flatMap((name) => [`${name}.json`, `${name}.ts`]).sort());
  });

  it('the public constants are the JSON values, key for key and in order', () => {
    expect(JSON.stringify(PRESETS)).toBe(JSON.stringify(data('presets')));
    expect(JSON.stringify(RIGS)).toBe(JSON.stringify(data('rigs')));
    expect(JSON.stringify(DEFAULT_MODEL_TUNING)).toBe(JSON.stringify(data('default-model')));
    expect(JSON.stringify(VOCAL_TRACT_ESTIMATION)).toBe(JSON.stringify(data('vocal-tract')));
    expect(PAPER_BAND_EDGES_HZ).toEqual((data('bands') as { paperBandEdgesHz: number[] }).paperBandEdgesHz);
  });

  it('keeps the literal types the public types are built from', () => {
    expectTypeOf<PresetName>().toEqualTypeOf<'default' | 'paper' | 'paper-male'>();
    expectTypeOf<RigName>().toEqualTypeOf<'paper' | 'arkit' | 'oculus' | 'vrm'>();
    expectTypeOf<ChannelOf<'vrm'>>().toEqualTypeOf<'aa' | 'ih' | 'ou' | 'ee' | 'oh'>();
    expectTypeOf(PRESETS.paper.vocalTract).toEqualTypeOf<1>();
    expectTypeOf(DEFAULT_MODEL_TUNING.openBand).toEqualTypeOf<readonly [700, 2500]>();
    expectTypeOf(PAPER_BAND_EDGES_HZ).toEqualTypeOf<readonly [0, 500, 700, 3000, 6000]>();
  });
});
