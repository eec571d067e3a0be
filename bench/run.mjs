// Runs the benchmarks (each in its own process, one after the other) and prints their figures.
import { spawnSync } from 'node:child_process';

const only = process.argv.slice(2);
// The benchmark entry points; the other files in bench/ are their helpers. `npm run bench -- engine` runs one.
const BENCHMARKS = ['engine.mjs', 'cli.mjs', 'cli-stream.mjs', 'web.mjs', 'stream.mjs'];
const scripts = BENCHMARKS.filter((name) => only.length === 0 || only.some((o) => name.startsWith(o)));
let failed = 0;
for (const script of scripts) {
  console.log(`\n== bench/${script}`);
  const run = spawnSync(process.execPath, ['--expose-gc', new URL(script, import.meta.url).pathname], {
    stdio: 'inherit',
  });
  if (run.status !== 0) failed++;
}
process.exit(failed ? 1 : 0);
