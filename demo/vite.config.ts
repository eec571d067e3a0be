import { fileURLToPath } from 'node:url';
import { defineConfig } from 'vite';

const root = fileURLToPath(new URL('.', import.meta.url));
const repository = fileURLToPath(new URL('..', import.meta.url));

// The demo serves on the loopback address only; it reads the library's sources and the bundled
// speech sample from the repository, nothing from the network.
export default defineConfig({
  root,
  base: './',
  server: { host: '127.0.0.1', port: 5173, strictPort: false, fs: { allow: [repository] } },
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
