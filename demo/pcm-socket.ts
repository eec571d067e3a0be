// A stand-in for a streaming TTS service or voice agent: sends 16-bit PCM over a WebSocket in chunks, paced at real
// time with random arrival jitter, as JSON events carrying base64 (the shape of realtime voice APIs) or as binary
// messages. Node only: the demo's dev server (vite.config.ts), the browser tests and the streaming bench use it.
import type { IncomingMessage, Server } from 'node:http';
import type { Duplex } from 'node:stream';
import { WebSocketServer, type WebSocket } from 'ws';

/** How {@link sendPcm} sends. */
export interface PcmSendPlan {
  /** Rate of the samples in Hz. */
  sampleRate: number;
  /** Audio per chunk in ms; default 40. */
  chunkMs?: number;
  /** Each chunk arrives this much after its real-time moment, drawn uniformly, in ms; default [20, 200]. */
  jitterMs?: readonly [number, number];
  /** `json`: `{"type":"audio","delta":"<base64>"}` text messages; `binary`: the raw bytes. Default `json`. */
  encoding?: 'json' | 'binary';
  /** Hold back every chunk after `afterSeconds` of audio by a further `ms` (a stalled network); default none. */
  pause?: { afterSeconds: number; ms: number };
  /** Send this much faster than real time (2 = twice as fast); default 1. */
  speed?: number;
  /** Seed of the jitter; default 1 (the same jitter every run). */
  seed?: number;
}

/** What was sent, for the receiver's checks. */
export interface PcmSendLog {
  /** Samples per chunk, in order. */
  chunkFrames: number[];
  /** When each chunk was sent, ms after the first. */
  sentAtMs: number[];
  /** Whether the receiver cancelled (a `{"type":"cancel"}` message) before the end. */
  cancelled: boolean;
}

/** A small deterministic generator (mulberry32), so that a run's jitter can be repeated. */
export function seededRandom(seed: number): () => number {
  let state = seed >>> 0;
  return () => {
    state = (state + 0x6d2b79f5) >>> 0;
    let t = state;
    t = Math.imul(t ^ (t >>> 15), t | 1);
    t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
}

/** Float samples to 16-bit PCM, rounded and clipped. */
export function toPcm16(samples: Float32Array): Int16Array {
  const out = new Int16Array(samples.length);
  for (let i = 0; i < samples.length; i++) {
    out[i] = Math.max(-32768, Math.min(32767, Math.round((samples[i] as number) * 32768)));
  }
  return out;
}

const sleep = (ms: number) => new Promise<void>((resolve) => setTimeout(resolve, Math.max(0, ms)));

/**
 * Sends `pcm` over `socket` chunk by chunk: chunk `i` leaves at `i × chunkMs / speed` plus its jitter (never before
 * the one before it), then `{"type":"done"}`. A `{"type":"cancel"}` from the client stops it (barge-in).
 */
export async function sendPcm(socket: WebSocket, pcm: Int16Array, plan: PcmSendPlan): Promise<PcmSendLog> {
  const chunkMs = plan.chunkMs ?? 40;
  const [low, high] = plan.jitterMs ?? [20, 200];
  const speed = plan.speed ?? 1;
  const random = seededRandom(plan.seed ?? 1);
  const chunkFrames = Math.max(1, Math.round((plan.sampleRate * chunkMs) / 1000));
  const log: PcmSendLog = { chunkFrames: [], sentAtMs: [], cancelled: false };
  socket.on('message', (data, binary) => {
    if (!binary && JSON.parse(String(data)).type === 'cancel') log.cancelled = true;
  });
  const start = performance.now();
  let previous = 0;
  for (let at = 0, i = 0; at < pcm.length && !log.cancelled; at += chunkFrames, i++) {
    const chunk = pcm.subarray(at, Math.min(pcm.length, at + chunkFrames));
    const audioSeconds = at / plan.sampleRate;
    const held = plan.pause && audioSeconds >= plan.pause.afterSeconds ? plan.pause.ms : 0;
    const due = Math.max(previous, (i * chunkMs) / speed + low + random() * (high - low) + held);
    await sleep(due - (performance.now() - start));
    if (log.cancelled || socket.readyState !== socket.OPEN) break;
    previous = due;
    const bytes = Buffer.from(chunk.buffer, chunk.byteOffset, chunk.byteLength);
    if ((plan.encoding ?? 'json') === 'json')
      socket.send(JSON.stringify({ type: 'audio', delta: bytes.toString('base64') }));
    else socket.send(bytes);
    log.chunkFrames.push(chunk.length);
    log.sentAtMs.push(performance.now() - start);
  }
  if (socket.readyState === socket.OPEN && !log.cancelled) socket.send(JSON.stringify({ type: 'done' }));
  return log;
}

/**
 * Answers WebSocket upgrades to `path` on an existing HTTP server (other upgrades, such as Vite's hot reload, are
 * left to their owners) and calls `onSocket` for each connection.
 *
 * @returns A function that closes the sockets and stops answering.
 */
export function attachPcmSocket(
  server: Server,
  path: string,
  onSocket: (socket: WebSocket, request: IncomingMessage) => void,
): () => void {
  const sockets = new WebSocketServer({ noServer: true });
  const onUpgrade = (request: IncomingMessage, stream: Duplex, head: Buffer) => {
    if (new URL(request.url ?? '/', 'http://localhost').pathname !== path) return;
    sockets.handleUpgrade(request, stream, head, (socket) => onSocket(socket, request));
  };
  server.on('upgrade', onUpgrade);
  return () => {
    server.off('upgrade', onUpgrade);
    for (const client of sockets.clients) client.terminate();
    sockets.close();
  };
}
