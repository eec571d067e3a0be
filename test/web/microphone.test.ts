import { mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import type { Browser, CDPSession, Page } from 'playwright-core';
import { launchChromium, type TestServer } from '../helpers/browser.js';
import { encodeWav16, readWav } from '../helpers/wav.js';
import { openPage, serveWebPage } from './harness.js';
import type { PlainFrame } from './page.js';

const SILENCE_SECONDS = 1.5;
const speech = readWav(new URL('../fixtures/speech-48000.wav', import.meta.url));
const pad = new Float32Array(SILENCE_SECONDS * speech.sampleRate);
const padded = new Float32Array(pad.length * 2 + speech.samples.length);
padded.set(speech.samples, pad.length);
const wav = Buffer.from(encodeWav16(padded, speech.sampleRate));
const directory = mkdtempSync(join(tmpdir(), 'lipsync-web-'));
const wavPath = join(directory, 'speech-padded-48000.wav');
writeFileSync(wavPath, wav);

/** Every Web Audio node and every connection ever made, as Chromium's DevTools protocol reports them. */
interface Graph {
  types: Map<string, string>;
  edges: Set<string>;
}

async function watchGraph(cdp: CDPSession): Promise<Graph> {
  const graph: Graph = { types: new Map(), edges: new Set() };
  cdp.on('WebAudio.audioNodeCreated', (event) => graph.types.set(event.node.nodeId, event.node.nodeType));
  cdp.on('WebAudio.nodesConnected', (event) => graph.edges.add(`${event.sourceId}>${event.destinationId}`));
  await cdp.send('WebAudio.enable');
  return graph;
}

/** Types of every node reachable downstream from nodes of type `from`. */
function reachableFrom(graph: Graph, from: string): Set<string> {
  const start = [...graph.types].filter(([, type]) => type === from).map(([id]) => id);
  const seen = new Set<string>(start);
  const queue = [...start];
  while (queue.length > 0) {
    const id = queue.shift() as string;
    for (const edge of graph.edges) {
      const [source, destination] = edge.split('>') as [string, string];
      if (source === id && !seen.has(destination)) {
        seen.add(destination);
        queue.push(destination);
      }
    }
  }
  return new Set([...seen].map((id) => graph.types.get(id) ?? '?'));
}

/** Longest run, in seconds, of frames whose weights are all below `rest`. */
function longestRest(frames: PlainFrame[], rest: number, hopSeconds: number): number {
  let best = 0;
  let run = 0;
  for (const frame of frames) {
    if (frame.kiss < rest && frame.lipsClosed < rest && frame.mouthOpen < rest) best = Math.max(best, ++run);
    else run = 0;
  }
  return best * hopSeconds;
}

let browser: Browser;
let server: TestServer;
let page: Page;
let graph: Graph;

beforeAll(async () => {
  server = await serveWebPage();
  server.route('/speech-padded.wav', wav);
  browser = await launchChromium([`--use-file-for-fake-audio-capture=${wavPath}`]);
  page = await openPage(browser, `${server.origin}/page.html`);
  graph = await watchGraph(await page.context().newCDPSession(page));
}, 60_000);

afterAll(async () => {
  await browser?.close();
  await server?.close();
  rmSync(directory, { recursive: true, force: true });
});

describe('fake microphone (a speech WAV with silences) through the worklet node', () => {
  let result: Awaited<ReturnType<typeof window.T.microphoneAndFile>>;
  const loopSeconds = padded.length / speech.sampleRate;

  beforeAll(async () => {
    result = await page.evaluate(
      (ms) => window.T.microphoneAndFile('/speech-padded.wav', ms),
      Math.round((loopSeconds + 1.5) * 1000),
    );
  }, 60_000);

  it('opens the microphone with echo cancellation, noise suppression and gain control off', () => {
    expect(result.settings).toEqual({ echoCancellation: false, noiseSuppression: false, autoGainControl: false });
    expect(result.devices).toBeGreaterThan(0);
  });

  it('moves the weights during speech and rests in silence', () => {
    const hop = 256 / result.sampleRate;
    expect(result.mic.length).toBeGreaterThan(loopSeconds / hop);
    const open = result.mic.map((frame) => frame.mouthOpen);
    expect(Math.max(...open)).toBeGreaterThan(0.15);
    const kiss = result.mic.map((frame) => frame.kiss);
    expect(Math.max(...kiss)).toBeGreaterThan(0.1);
    // The padding is 1.5 s at either end, so looping gives 3 s of silence; the smoothing takes a little of it.
    expect(longestRest(result.mic, 0.01, hop)).toBeGreaterThan(2);
    for (const frame of result.mic) {
      for (const value of [frame.kiss, frame.lipsClosed, frame.mouthOpen]) {
        expect(value).toBeGreaterThanOrEqual(0);
        expect(value).toBeLessThanOrEqual(1);
      }
    }
  });

  it('gives the same frames as the same WAV played as a file source (segment by segment)', () => {
    // Chromium's fake capture device glitches under load (dropped or repeated 10 ms chunks), which
    // shifts the microphone's timeline by a few frames now and then; so align each quarter second on its own.
    const mic = result.mic.map((frame) => frame.mouthOpen);
    const file = result.file.map((frame) => frame.mouthOpen);
    const segment = Math.round((0.25 * result.sampleRate) / 256);
    const lags: number[] = [];
    let speechSegments = 0;
    let matched = 0;
    for (let start = 0; start + segment <= mic.length; start += segment) {
      const part = mic.slice(start, start + segment);
      if (Math.max(...part) < 0.05) continue;
      speechSegments++;
      let best = { lag: 0, difference: Infinity };
      for (let at = 0; at + segment <= file.length; at++) {
        let sum = 0;
        for (let i = 0; i < segment; i++) sum += Math.abs((part[i] as number) - (file[at + i] as number));
        if (sum / segment < best.difference) best = { lag: at - start, difference: sum / segment };
      }
      if (best.difference < 0.02) {
        matched++;
        lags.push(best.lag);
      }
    }
    lags.sort((a, b) => a - b);
    const medianLag = lags[Math.floor(lags.length / 2)] as number;
    // The file loops, so a lag and the same lag plus one loop are the same alignment.
    const loopFrames = (loopSeconds * result.sampleRate) / 256;
    const consistent = lags.filter((lag) => {
      const distance = (((lag - medianLag) % loopFrames) + loopFrames) % loopFrames;
      return Math.min(distance, loopFrames - distance) <= 20;
    }).length;
    console.log(
      `mic vs file: ${matched}/${speechSegments} speech segments match (mean |Δ mouthOpen| < 0.02), ${consistent} within ±20 frames of the median lag ${medianLag}`,
    );
    expect(speechSegments).toBeGreaterThan(8);
    expect(matched / speechSegments).toBeGreaterThan(0.75);
    expect(consistent / matched).toBeGreaterThan(0.9);
  });

  it('never connects the microphone to the destination, at any moment (graph from the DevTools protocol)', () => {
    const fromMic = reachableFrom(graph, 'MediaStreamAudioSource');
    const fromFiles = reachableFrom(graph, 'AudioBufferSource');
    expect(graph.types.size).toBeGreaterThan(0);
    expect([...fromMic]).toContain('AudioWorklet');
    expect(fromMic.has('AudioDestination')).toBe(false);
    // The heard file source does reach the speakers, through the visual-lead delay: the check can see a path.
    expect(fromFiles.has('AudioDestination')).toBe(true);
    expect(fromFiles.has('Delay')).toBe(true);
    expect(fromFiles.has('Gain')).toBe(true);
    expect(result.leadSeconds).toBeCloseTo(0.03, 6);
    expect(result.heardGain).toBeCloseTo(0.5, 6);
  });
});
