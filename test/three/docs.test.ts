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
    rows[name] = {
      kiss: Number(cells[2]),
      lipsClosed: Number(cells[3]),
      mouthOpen: Number(cells[4]),
      bias: Number(cells[5]),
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
          },
        ]),
      );
      expect(documentedTable(rig)).toEqual(expected);
    }
  });
});
