import { spawnSync } from 'node:child_process';
import { mkdtempSync, readFileSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { afterAll, describe, expect, it } from 'vitest';

const evalDir = fileURLToPath(new URL('../../eval/', import.meta.url));
const builder = join(evalDir, 'build-corpus.py');
const scratch = mkdtempSync(join(tmpdir(), 'lipsync-corpus-'));
afterAll(() => rmSync(scratch, { recursive: true, force: true }));

interface Entry {
  id: string;
  voice: string;
}

describe('eval/build-corpus.py', () => {
  it('rebuilds the committed slt items byte for byte', () => {
    const run = spawnSync('python3', [builder, '--voices', 'fslt', '--out', scratch], { encoding: 'utf8' });
    expect(run.status, run.stderr).toBe(0);
    const committed = (JSON.parse(readFileSync(join(evalDir, 'corpus', 'corpus.json'), 'utf8')) as Entry[]).filter(
      (entry) => entry.voice === 'fslt',
    );
    const rebuilt = JSON.parse(readFileSync(join(scratch, 'corpus.json'), 'utf8')) as Entry[];
    expect(rebuilt).toEqual(committed);
    for (const { id } of committed) {
      for (const suffix of ['.wav', '.lab']) {
        const same = readFileSync(join(scratch, id + suffix)).equals(
          readFileSync(join(evalDir, 'corpus', id + suffix)),
        );
        expect(same, `${id}${suffix}`).toBe(true);
      }
    }
  }, 60_000);

  it('refuses to write a restricted voice into the committed corpus', () => {
    const run = spawnSync('python3', [builder, '--voices', 'us1'], { encoding: 'utf8' });
    expect(run.status).toBe(1);
    expect(run.stderr).toMatch(/^lipsync-live: build-corpus: voice\(s\) us1 may not be redistributed/);
  });

  it('rejects an unknown voice with a clear message', () => {
    const run = spawnSync('python3', [builder, '--voices', 'nobody', '--out', scratch], { encoding: 'utf8' });
    expect(run.status).toBe(1);
    expect(run.stderr).toMatch(/^lipsync-live: build-corpus: unknown voice\(s\) nobody/);
  });
});
