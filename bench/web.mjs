// `npm run bench:web`: the live browser path measured in headless Chromium, in one run.
//   1. onset latency in audio time (a synthetic vowel after silence, time to 50 % of the steady
//      mouthOpen) for the paper's AnalyserNode path and for the worklet;
//   2. a realtime run at hop 128 with message transport: missing frames, playback underruns
//      (late render quanta), frame age at delivery and the main-thread cost per animation frame.
//      Default 10 minutes; LIPSYNC_BENCH_LIVE_SECONDS=60 shortens it;
//   3. the same over a SharedArrayBuffer (LIPSYNC_BENCH_SHARED_SECONDS, default 60 s);
//   4. the machine's baseline: underruns with no lip-sync node (LIPSYNC_BENCH_BASELINE_SECONDS, default 120 s).
// Needs a build (dist/web/lipsync.worklet.js): the npm script builds first.
import { build } from 'esbuild';
import { envSeconds as seconds, launchChromium, readBuiltWorklet, root, servePage } from './browser-bench.mjs';

const worklet = readBuiltWorklet();
const liveSeconds = seconds('LIPSYNC_BENCH_LIVE_SECONDS', 600);
const sharedSeconds = seconds('LIPSYNC_BENCH_SHARED_SECONDS', 60);
const baselineSeconds = seconds('LIPSYNC_BENCH_BASELINE_SECONDS', 120);

const bundled = await build({
  entryPoints: [`${root}bench/web-page.ts`],
  bundle: true,
  format: 'esm',
  platform: 'browser',
  target: 'es2022',
  write: false,
  logLevel: 'warning',
});
const pageScript = bundled.outputFiles[0].text;
// Cross-origin isolation gives performance.now() its fine (5 µs) resolution for the main-thread figures.
const headers = { 'cross-origin-opener-policy': 'same-origin', 'cross-origin-embedder-policy': 'require-corp' };
const { server, origin } = await servePage({ title: 'bench', script: pageScript, worklet, headers });

const browser = await launchChromium();
try {
  const page = await browser.newPage();
  page.on('pageerror', (error) => console.error('page error:', error.message));
  await page.goto(origin);
  await page.waitForFunction(() => globalThis.document.documentElement.dataset.ready === 'true');

  console.log('Onset latency in audio time (vowel after silence -> 50 % of steady mouthOpen; 16 onset phases, 48 kHz)');
  const latencies = await page.evaluate(() => globalThis.Bench.measureOnsetLatency());
  for (const each of latencies) {
    console.log(
      `  ${each.name.padEnd(66)} mean ${each.meanMs.toFixed(1).padStart(5)} ms  (min ${each.minMs.toFixed(1)}, max ${each.maxMs.toFixed(1)})`,
    );
  }
  const paper = latencies[0];
  const worklet = latencies[2];
  console.log(
    `  ratio paper-analyser / worklet (paper preset, hop 256): ${(paper.meanMs / worklet.meanMs).toFixed(2)}x`,
  );

  const perMinute = (events, duration) => (events === null ? 'n/a' : ((events * 60) / duration).toFixed(2));
  for (const [transport, duration] of [
    ['message', liveSeconds],
    ['shared', sharedSeconds],
  ]) {
    console.log(
      `\nRealtime run: worklet at hop 128, ${transport} transport, ${duration} s (headless Chromium, fake audio output)`,
    );
    const live = await page.evaluate(([s, hop, t]) => globalThis.Bench.liveRun(s, hop, t), [duration, 128, transport]);
    console.log(`  context ${live.sampleRate} Hz, transport ${live.transport}, ${live.messages} messages`);
    console.log(
      `  frames: expected ${live.framesExpected}, received ${live.framesReceived}, missing ${live.framesMissing}, timeline gaps ${live.discontinuities}`,
    );
    console.log(
      `  playback underruns (late render quanta): ${live.underrunEvents ?? 'n/a'} events (${perMinute(live.underrunEvents, duration)}/min), ${live.underrunSeconds === null ? 'n/a' : (live.underrunSeconds * 1000).toFixed(1) + ' ms'}`,
    );
    console.log(
      `  frame age at delivery (context time - frame end): p50 ${live.ageAtDeliveryMs.p50.toFixed(1)} ms, p99 ${live.ageAtDeliveryMs.p99.toFixed(1)} ms, max ${live.ageAtDeliveryMs.max.toFixed(1)} ms; p50 per tenth of the run: ${live.ageAtDeliveryMs.p50ByTenth.map((value) => value.toFixed(0)).join(' ')} ms`,
    );
    console.log(
      `  frame arrival before its audio is heard (getOutputTimestamp; base+output latency ${live.outputLatencyMs.toFixed(1)} ms): p1 ${live.arrivalBeforeHeardMs.p1.toFixed(1)} ms, p50 ${live.arrivalBeforeHeardMs.p50.toFixed(1)} ms, p99 ${live.arrivalBeforeHeardMs.p99.toFixed(1)} ms`,
    );
    console.log(
      `  main thread per animation frame (${live.animationFrames} frames): message handling ${live.perAnimationFrameUs.messages.toFixed(1)} µs, reading weights ${live.perAnimationFrameUs.weightsRead.toFixed(2)} µs (timer resolution 5 µs); one weights read ${live.weightsReadNs.toFixed(1)} ns`,
    );
  }
  console.log(`\nBaseline: the same context with no lip-sync node, ${baselineSeconds} s`);
  const baseline = await page.evaluate((s) => globalThis.Bench.baselineRun(s), baselineSeconds);
  console.log(
    `  playback underruns: ${baseline.underrunEvents ?? 'n/a'} events (${perMinute(baseline.underrunEvents, baselineSeconds)}/min), ${baseline.underrunSeconds === null ? 'n/a' : (baseline.underrunSeconds * 1000).toFixed(1) + ' ms'}`,
  );
} finally {
  await browser.close();
  server.close();
}
