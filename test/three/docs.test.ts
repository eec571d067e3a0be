import { readFileSync } from 'node:fs';
import { describe, expect, it } from 'vitest';
import { RIGS, RIG_NAMES, type RigChannelMapping } from '../../src/core/index.js';

const doc = readFileSync(new URL('../../docs/three.md', import.meta.url), 'utf8');

/** The rows of the documented table under the heading that starts with the rig's name in backticks. */
function documentedTable(rig: string): Record<string, RigChannelMapping> {
  const start = doc.indexOf(`### \`${rig}\``);
  expect(start, `docs/three.md has a table for ${rig}`).toBeGreaterThanOrEqual(0);
  const rows: Record<string, RigChannelMapping> = {};
  for (const line of doc.slice(start).split('\n').slice(1)) {
    if (line.startsWith('### ') || line.startsWith('## ')) break;
    const cells = line.split('|').map((cell) => cell.trim());
    const name = /^`(.+)`$/.exec(cells[1] ?? '')?.[1];
    if (!name) continue;
    const without = cells[11] === '–' ? undefined : (cells[11] ?? '').split(',').map(Number);
    rows[name] = {
      kiss: Number(cells[2]),
      lipsClosed: Number(cells[3]),
      mouthOpen: Number(cells[4]),
      bias: Number(cells[5]),
      a: Number(cells[6]),
      i: Number(cells[7]),
      u: Number(cells[8]),
      e: Number(cells[9]),
      o: Number(cells[10]),
      ...(without
        ? { withoutVowels: { kiss: without[0], lipsClosed: without[1], mouthOpen: without[2], bias: without[3] } }
        : {}),
    };
  }
  return rows;
}

describe('docs/three.md', () => {
  it('documents every rig table exactly as the code has it', () => {
    for (const rig of RIG_NAMES) {
      const table = RIGS[rig] as Record<string, RigChannelMapping>;
      const expected = Object.fromEntries(
        Object.entries(table).map(([name, mapping]) => [
          name,
          {
            kiss: mapping.kiss ?? 0,
            lipsClosed: mapping.lipsClosed ?? 0,
            mouthOpen: mapping.mouthOpen ?? 0,
            bias: mapping.bias ?? 0,
            a: mapping.a ?? 0,
            i: mapping.i ?? 0,
            u: mapping.u ?? 0,
            e: mapping.e ?? 0,
            o: mapping.o ?? 0,
            ...(mapping.withoutVowels
              ? {
                  withoutVowels: {
                    kiss: mapping.withoutVowels.kiss ?? 0,
                    lipsClosed: mapping.withoutVowels.lipsClosed ?? 0,
                    mouthOpen: mapping.withoutVowels.mouthOpen ?? 0,
                    bias: mapping.withoutVowels.bias ?? 0,
                  },
                }
              : {}),
          },
        ]),
      );
      expect(documentedTable(rig)).toEqual(expected);
    }
  });
});
