// The streaming source (createPcmStream) measured in headless Chromium: a WebSocket in this process sends the speech
// fixture, looped, as 24 kHz PCM16 in 40 ms chunks (base64 in JSON events) paced at real time with 20–200 ms of
// arrival jitter, into a 48 kHz context (so the player resamples).
//   1. underrun behaviour at the default start threshold (100 ms, less than the jitter): underruns per minute and
//      time starved (LIPSYNC_BENCH_STREAM_SHORT_SECONDS, default 60 s);
//   2. a long run at a 250 ms threshold (LIPSYNC_BENCH_STREAM_SECONDS, default 600 s = 10 minutes): underruns,
//      latency from a chunk's arrival to the first frame that analysed it (audio time and wall time), and memory
//      every 30 s: the renderer process's resident set (it holds the page, the audio thread and the worklet) and
//      the page's JS heap after a forced garbage collection, with the slope over the run's second half.
// Needs a build (dist/web/lipsync.worklet.js): `npm run bench` builds first.
import { mkdirSync, readFileSync, readdirSync } from 'node:fs';
import { setTimeout as delay } from 'node:timers/promises';
import { pathToFileURL } from 'node:url';
import { build } from 'esbuild';
import { envSeconds as seconds, launchChromium, readBuiltWorklet, root, servePage } from './browser-bench.mjs';

const worklet = readBuiltWorklet();
const shortSeconds = seconds('LIPSYNC_BENCH_STREAM_SHORT_SECONDS', 60);
const longSeconds = seconds('LIPSYNC_BENCH_STREAM_SECONDS', 600);

// The Node side (the sender, the WAV reader, the resampler) is TypeScript: bundled once into .tmp/.
mkdirSync(`${root}.tmp`, { recursive: true });
const nodeBundle = `${root}.tmp/stream-bench-node.mjs`;
await build({
  stdin: {
    contents: `export * from './demo/pcm-socket.ts';
export { decodeWavBuffer } from './src/cli/wav-parser.ts';
export { resamplePcm } from './src/core/resampler.ts';`,
    resolveDir: root,
    loader: 'ts',
  },
  bundle: true,
  platform: 'node',
  format: 'esm',
  packages: 'external',
  outfile: nodeBundle,
  logLevel: 'warning',
});
const { attachPcmSocket, sendPcm, toPcm16, decodeWavBuffer, resamplePcm } = await import(
  pathToFileURL(nodeBundle).href
);
const speech = decodeWavBuffer(readFileSync(`${root}test/fixtures/speech-48000.wav`));
const once = toPcm16(resamplePcm(speech.samples, speech.format.sampleRate, 24000));
/** The fixture looped to `duration` seconds at 24 kHz. */
function looped(duration) {
  const out = new Int16Array(Math.round(duration * 24000));
  for (let at = 0; at < out.length; at += once.length)
    out.set(once.subarray(0, Math.min(once.length, out.length - at)), at);
  return out;
}

const page = (
  await build({
    entryPoints: [`${root}bench/stream-page.ts`],
    bundle: true,
    format: 'esm',
    platform: 'browser',
    target: 'es2022',
    write: false,
    logLevel: 'warning',
  })
).outputFiles[0].text;
const { server, origin } = await servePage({ title: 'stream bench', script: page, worklet });
attachPcmSocket(server, '/tts', (socket, request) => {
  const duration = Number(new URL(request.url, 'http://x').searchParams.get('seconds'));
  void sendPcm(socket, looped(duration), { sampleRate: 24000, chunkMs: 40, jitterMs: [20, 200], seed: 3 });
});

/** Resident set of this process's Chromium renderers, in MB (from /proc: every descendant with --type=renderer). */
function rendererRssMb() {
  const parent = new Map();
  const renderers = [];
  for (const name of readdirSync('/proc')) {
    if (!/^\d+$/.test(name)) continue;
    try {
      const stat = readFileSync(`/proc/${name}/stat`, 'utf8');
      parent.set(Number(name), Number(stat.slice(stat.lastIndexOf(')') + 2).split(' ')[1]));
      if (readFileSync(`/proc/${name}/cmdline`, 'utf8').includes('--type=renderer')) renderers.push(Number(name));
    } catch {
      // The process ended meanwhile.
    }
  }
  const ours = (pid) => {
    for (let at = pid; at > 1; at = parent.get(at) ?? 0) if (at === process.pid) return true;
    return false;
  };
  let kb = 0;
  for (const pid of renderers.filter(ours)) {
    const status = readFileSync(`/proc/${pid}/status`, 'utf8');
    kb += Number(/VmRSS:\s+(\d+)/.exec(status)?.[1] ?? 0);
  }
  return kb / 1024;
}

/** Least-squares slope of y over x. */
function slope(xs, ys) {
  const n = xs.length;
  const mx = xs.reduce((a, b) => a + b, 0) / n;
  const my = ys.reduce((a, b) => a + b, 0) / n;
  let num = 0;
  let den = 0;
  for (let i = 0; i < n; i++) {
    num += (xs[i] - mx) * (ys[i] - my);
    den += (xs[i] - mx) ** 2;
  }
  return den ? num / den : 0;
}

const browser = await launchChromium({
  // No PulseAudio: Chromium renders into its fake output at once (see test/helpers/browser.ts).
  env: { ...process.env, PULSE_SERVER: 'unix:/nonexistent/lipsync-live-bench-no-pulseaudio' },
});
try {
  const tab = await browser.newPage();
  tab.on('pageerror', (error) => console.error('page error:', error.message));
  await tab.goto(origin);
  await tab.waitForFunction(() => globalThis.document.documentElement.dataset.ready === 'true');
  const cdp = await tab.context().newCDPSession(tab);
  await cdp.send('Performance.enable');
  const heapMb = async () => {
    await cdp.send('HeapProfiler.collectGarbage');
    const { metrics } = await cdp.send('Performance.getMetrics');
    return metrics.find((metric) => metric.name === 'JSHeapUsedSize').value / 2 ** 20;
  };
  const run = (duration, threshold) =>
    tab.evaluate(
      ([url, threshold, chunks]) => globalThis.Bench.streamRun(url, threshold, chunks),
      [`${origin.replace('http', 'ws')}/tts?seconds=${duration}`, threshold, Math.ceil(duration / 0.04) + 16],
    );
  const describe = (result, duration) => {
    console.log(
      `  ${result.chunks} chunks, ${result.seconds.toFixed(1)} s played, ${result.frames} frames; underruns ${result.underruns} (${((result.underruns * 60) / duration).toFixed(1)}/min), starved ${(result.starvedSeconds * 1000).toFixed(0)} ms in all; most buffered ${(result.maxBufferedSeconds * 1000).toFixed(0)} ms`,
    );
    for (const [name, figure] of [
      ['audio time', result.audioLatencyMs],
      ['wall time', result.wallLatencyMs],
    ]) {
      console.log(
        `  arrival -> first frame of the chunk, ${name}: p50 ${figure.p50.toFixed(1)} ms, p95 ${figure.p95.toFixed(1)} ms, max ${figure.max.toFixed(1)} ms (${figure.count} chunks); heard 50 ms (the lead) after that`,
      );
    }
  };

  console.log(
    `Default start threshold (100 ms) against 20-200 ms jitter, ${shortSeconds} s, 24 kHz stream into 48 kHz`,
  );
  describe(await run(shortSeconds, 100), shortSeconds);

  console.log(`\nLong run: start threshold 250 ms, ${longSeconds} s, memory every 30 s`);
  const samples = [];
  const started = Date.now();
  const sampling = (async () => {
    const done = { value: false };
    const long = run(longSeconds, 250).finally(() => (done.value = true));
    while (!done.value) {
      const elapsed = (Date.now() - started) / 1000;
      samples.push({ t: elapsed, rss: rendererRssMb(), heap: await heapMb() });
      for (let waited = 0; waited < 30_000 && !done.value; waited += 500) await delay(500);
    }
    return long;
  })();
  const result = await sampling;
  describe(result, longSeconds);
  console.log(
    `  memory (t s: renderer RSS MB / page JS heap MB): ${samples.map((s) => `${s.t.toFixed(0)}: ${s.rss.toFixed(1)}/${s.heap.toFixed(2)}`).join(', ')}`,
  );
  const late = samples.filter((s) => s.t >= longSeconds / 2);
  if (late.length >= 3) {
    const minutes = late.map((s) => s.t / 60);
    console.log(
      `  slope over the second half: renderer RSS ${slope(
        minutes,
        late.map((s) => s.rss),
      ).toFixed(3)} MB/min, JS heap ${slope(
        minutes,
        late.map((s) => s.heap),
      ).toFixed(4)} MB/min`,
    );
  }
} finally {
  await browser.close();
  server.close();
}
