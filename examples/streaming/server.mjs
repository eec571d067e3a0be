// A stand-in for a streaming TTS service or voice agent: `node server.mjs speech.wav [port]` sends the file to each
// client that connects, as 24 kHz 16-bit mono PCM in 40 ms chunks, base64 inside JSON events
// ({"type":"audio","delta":"…"}, then {"type":"done"}), each chunk 20–200 ms late, and stops on {"type":"cancel"}.
// Port 0 picks a free one; the address is printed on stdout.
import { readFileSync } from 'node:fs';
import { resamplePcm } from 'lipsync-live/dsp';
import { WebSocketServer } from 'ws';

const [file, port = '8787'] = process.argv.slice(2);
if (!file) {
  console.error('usage: node server.mjs FILE.wav [PORT]');
  process.exit(2);
}

/** The samples of a 16-bit PCM WAV, mixed to mono, and its rate. */
function readWav16(bytes) {
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  let rate = 0;
  let channels = 1;
  for (let at = 12; at + 8 <= view.byteLength;) {
    const id = String.fromCharCode(...bytes.subarray(at, at + 4));
    const size = view.getUint32(at + 4, true);
    if (id === 'fmt ') [channels, rate] = [view.getUint16(at + 10, true), view.getUint32(at + 12, true)];
    if (id === 'data') {
      const frames = Math.floor(size / 2 / channels);
      const mono = new Float32Array(frames);
      for (let i = 0; i < frames; i++) {
        for (let c = 0; c < channels; c++)
          mono[i] += view.getInt16(at + 8 + (i * channels + c) * 2, true) / 32768 / channels;
      }
      return { rate, mono };
    }
    at += 8 + size + (size % 2);
  }
  throw new Error(`${file}: no 16-bit PCM data chunk`);
}

const { rate, mono } = readWav16(readFileSync(file));
const speech = resamplePcm(mono, rate, 24000);
const pcm = Int16Array.from(speech, (value) => Math.max(-32768, Math.min(32767, Math.round(value * 32768))));
const chunk = 960; // 40 ms at 24 kHz

const server = new WebSocketServer({ host: '127.0.0.1', port: Number(port) });
server.on('listening', () => console.log(`voice agent on ws://127.0.0.1:${server.address().port}/`));
server.on('connection', (socket) => {
  let cancelled = false;
  socket.on('message', (data) => (cancelled ||= JSON.parse(String(data)).type === 'cancel'));
  const start = performance.now();
  const send = (index) => {
    if (cancelled || socket.readyState !== socket.OPEN) return;
    if (index * chunk >= pcm.length) return socket.send(JSON.stringify({ type: 'done' }));
    const samples = pcm.subarray(index * chunk, (index + 1) * chunk);
    const delta = Buffer.from(samples.buffer, samples.byteOffset, samples.byteLength).toString('base64');
    socket.send(JSON.stringify({ type: 'audio', delta }));
    const due = (index + 1) * 40 + 20 + Math.random() * 180; // real time, 20–200 ms late
    setTimeout(() => send(index + 1), Math.max(0, due - (performance.now() - start)));
  };
  send(0);
});
