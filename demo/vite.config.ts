import { readFileSync } from 'node:fs';
import type { Server } from 'node:http';
import { fileURLToPath } from 'node:url';
import { defineConfig, type Plugin } from 'vite';
import { decodeWavBuffer } from '../src/cli/wav-parser.js';
import { resamplePcm } from '../src/core/resampler.js';
import { attachPcmSocket, sendPcm, toPcm16 } from './pcm-socket.js';

const root = fileURLToPath(new URL('.', import.meta.url));
const repository = fileURLToPath(new URL('..', import.meta.url));

/**
 * The demo's "stream" source: a WebSocket at /pcm-stream on the page's own origin that sends the bundled speech
 * sample as a voice agent would (24 kHz PCM16, base64 in JSON events, 40 ms chunks, 20–200 ms of arrival jitter),
 * in the dev server and in `vite preview` alike.
 */
function pcmStreamSocket(): Plugin {
  const speech = decodeWavBuffer(readFileSync(new URL('../test/fixtures/speech-48000.wav', import.meta.url)));
  const pcm = toPcm16(resamplePcm(speech.samples, speech.format.sampleRate, 24000));
  let seed = 1;
  const attach = (server: Server | null) => {
    if (!server) return;
    const close = attachPcmSocket(server, '/pcm-stream', (socket) => {
      void sendPcm(socket, pcm, { sampleRate: 24000, seed: seed++ });
    });
    server.on('close', close);
  };
  return {
    name: 'lipsync-live-pcm-stream',
    configureServer: (server) => attach(server.httpServer as Server | null),
    configurePreviewServer: (server) => attach(server.httpServer as Server),
  };
}

// The demo serves on the loopback address only; it reads the library's sources and the bundled
// speech sample from the repository, nothing from the network.
export default defineConfig({
  root,
  plugins: [pcmStreamSocket()],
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
