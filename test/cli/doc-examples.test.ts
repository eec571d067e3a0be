import { spawnSync } from 'node:child_process';
import { fileURLToPath } from 'node:url';
import { describe, expect, it } from 'vitest';

const script = fileURLToPath(new URL('../../scripts/doc-examples.mjs', import.meta.url));

describe('docs/cli.md and README.md', () => {
  it('shows, under every `lipsync analyze` example, exactly what the built command prints', () => {
    const run = spawnSync(process.execPath, [script, '--check'], { encoding: 'utf8' });
    expect(run.stderr).toBe('');
    expect(run.status).toBe(0);
    expect(run.stdout).toMatch(/^doc-examples: \d+ examples in docs\/cli.md and README.md match the CLI\n$/);
  });
});
