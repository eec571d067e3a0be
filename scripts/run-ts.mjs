// Runs a TypeScript entry point (e.g. eval/run.ts) in Node: esbuild bundles it with the project's
// sources into .tmp/ (packages stay external), then Node imports the bundle with the given arguments.
// Each source file keeps its own import.meta.url, so paths relative to a module still work.
import { build } from 'esbuild';
import { mkdirSync, readFileSync } from 'node:fs';
import { basename, join, resolve } from 'node:path';
import { pathToFileURL } from 'node:url';

const [entry, ...rest] = process.argv.slice(2);
if (!entry) {
  process.stderr.write('lipsync-live: usage: node scripts/run-ts.mjs FILE.ts [ARGS...]\n');
  process.exit(2);
}
const outDir = resolve('.tmp');
mkdirSync(outDir, { recursive: true });
const outfile = join(outDir, `${basename(entry, '.ts')}.bundle.mjs`);
await build({
  entryPoints: [entry],
  bundle: true,
  platform: 'node',
  format: 'esm',
  target: 'node20',
  packages: 'external',
  outfile,
  logLevel: 'warning',
  plugins: [
    {
      name: 'own-import-meta-url',
      setup(context) {
        context.onLoad({ filter: /\.[cm]?[jt]s$/ }, (file) => ({
          contents: readFileSync(file.path, 'utf8').replaceAll(
            'import.meta.url',
            JSON.stringify(pathToFileURL(file.path).href),
          ),
          loader: file.path.endsWith('.ts') ? 'ts' : 'js',
        }));
      },
    },
  ],
});
process.argv = [process.argv[0], resolve(entry), ...rest];
await import(pathToFileURL(outfile).href);
