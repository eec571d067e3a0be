// Builds dist/: tsc emits the ESM modules and their declarations; esbuild then
// - converts fft.js (a CommonJS package, the core's one runtime dependency) into an ES module inside dist/,
//   and the core imports that file by a relative path, so every entry loads in a browser without a bundler
//   (a page with an import map naming only lipsync-live/*) as well as in Node and through bundlers;
// - bundles the AudioWorklet processor self-contained, because a worklet module is loaded by URL alone.
// Before that, scripts/tables.mjs derives src/core/tables/*.ts and python/lipsync_live/tables/*.json from the
// tables' JSON (src/core/tables/*.json), the one place they are written.
// No source maps are written: they would point to src/, which the package does not ship.
import { execFileSync } from 'node:child_process';
import { readFileSync, rmSync, writeFileSync } from 'node:fs';
import { createRequire } from 'node:module';
import { fileURLToPath } from 'node:url';
import { build } from 'esbuild';

const root = new URL('../', import.meta.url);
const path = (relative) => fileURLToPath(new URL(relative, root));
rmSync(path('dist'), { recursive: true, force: true });
execFileSync(process.execPath, ['scripts/tables.mjs'], { stdio: 'inherit', cwd: path('.') });
execFileSync(process.execPath, ['node_modules/typescript/bin/tsc', '-p', 'tsconfig.json'], {
  stdio: 'inherit',
  cwd: path('.'),
});

const fftPackage = JSON.parse(readFileSync(createRequire(import.meta.url).resolve('fft.js/package.json'), 'utf8'));
await build({
  stdin: { contents: "import FFT from 'fft.js';\nexport default FFT;\n", resolveDir: path('.'), loader: 'js' },
  outfile: path('dist/vendor/fft.js'),
  bundle: true,
  format: 'esm',
  platform: 'neutral',
  mainFields: ['main'],
  target: 'es2022',
  banner: {
    js: `// fft.js ${fftPackage.version} by ${fftPackage.author}, ${fftPackage.license} licence, converted to ESM.`,
  },
  logLevel: 'warning',
});
const fftModule = path('dist/core/fft.js');
const importer = readFileSync(fftModule, 'utf8');
const bare = /from 'fft\.js';/g;
if ((importer.match(bare) ?? []).length !== 1) throw new Error('build: dist/core/fft.js no longer imports fft.js once');
writeFileSync(fftModule, importer.replace(bare, "from '../vendor/fft.js';"));

await build({
  entryPoints: [path('src/web/lipsync.worklet.ts')],
  outfile: path('dist/web/lipsync.worklet.js'),
  bundle: true,
  format: 'esm',
  platform: 'browser',
  target: 'es2022',
  logLevel: 'warning',
});
