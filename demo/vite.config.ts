import { fileURLToPath } from 'node:url';
import { defineConfig } from 'vite';

const root = fileURLToPath(new URL('.', import.meta.url));
const repository = fileURLToPath(new URL('..', import.meta.url));

// The demo serves on the loopback address only; it reads the library's sources and the bundled
// speech sample from the repository, nothing from the network.
export default defineConfig({
  root,
  base: './',
  // Its own dependency cache, so that other Vite or Vitest runs in the repository (other configs, other hashes)
  // never re-optimise the files a running demo serves.
  cacheDir: fileURLToPath(new URL('../.tmp/vite-demo', import.meta.url)),
  server: {
    host: '127.0.0.1',
    port: 5173,
    strictPort: false,
    fs: { allow: [repository] },
    // LIPSYNC_DEMO_WATCH=0: no file watching, so no reload when a file changes (test/demo.test.ts, whose page
    // must not reload under it while other work goes on in the tree).
    ...(process.env['LIPSYNC_DEMO_WATCH'] === '0' ? { watch: null } : {}),
  },
  preview: { host: '127.0.0.1', port: 4173 },
  build: {
    outDir: fileURLToPath(new URL('../.tmp/demo-build', import.meta.url)),
    emptyOutDir: true,
    target: 'es2022',
    // The worklet must stay a file: the page's CSP allows scripts from its own origin only, not data: URLs.
    assetsInlineLimit: 0,
    chunkSizeWarningLimit: 1024,
  },
});
