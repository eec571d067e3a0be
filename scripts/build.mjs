// Builds dist/: tsc emits the ESM modules and their declarations; esbuild then bundles the
// AudioWorklet processor self-contained, because a worklet module cannot resolve the bare
// `fft.js` import (a CommonJS package) that the core uses.
import { execFileSync } from 'node:child_process';
import { rmSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { build } from 'esbuild';

const root = new URL('../', import.meta.url);
rmSync(new URL('dist', root), { recursive: true, force: true });
execFileSync(process.execPath, ['node_modules/typescript/bin/tsc', '-p', 'tsconfig.json'], {
  stdio: 'inherit',
  cwd: fileURLToPath(root),
});
await build({
  entryPoints: [fileURLToPath(new URL('src/web/lipsync.worklet.ts', root))],
  outfile: fileURLToPath(new URL('dist/web/lipsync.worklet.js', root)),
  bundle: true,
  format: 'esm',
  platform: 'browser',
  target: 'es2022',
  sourcemap: true,
  logLevel: 'warning',
});
