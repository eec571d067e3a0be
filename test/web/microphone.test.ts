import { mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import type { CDPSession } from 'playwright-core';
import { BROWSERS, launchBrowser, type TestBrowser, type TestPage, type TestServer } from '../helpers/browser.js';
import { playIntoPulseMicrophone, type PulseMicrophone } from '../helpers/firefox.js';
import { encodeWav16, readWav } from '../helpers/wav.js';
import { openTestPage, serveWebPage } from './harness.js';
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

let server: TestServer;

beforeAll(async () => {
  server = await serveWebPage();
  server.route('/speech-padded.wav', wav);
}, 60_000);

afterAll(async () => {
  await server?.close();
  rmSync(directory, { recursive: true, force: true });
});

/**
 * The microphone hears the padded WAV. Chromium: its fake capture device plays the file
 * (--use-file-for-fake-audio-capture). Firefox: its fake device is a fixed tone, so the file plays in a loop into a
 * PulseAudio null sink whose monitor Firefox opens as a real input device (its capture path, cubeb and PulseAudio).
 */
describe.each(BROWSERS)('%s', (name) => {
  let browser: TestBrowser;
  let page: TestPage;
  let graph: Graph | null = null;
  let microphone: PulseMicrophone | null = null;

  beforeAll(async () => {
    if (name === 'chromium') {
      browser = await launchBrowser(name, { chromiumArgs: [`--use-file-for-fake-audio-capture=${wavPath}`] });
    } else {
      microphone = playIntoPulseMicrophone(padded, speech.sampleRate);
      browser = await launchBrowser(name, { firefoxPrefs: { 'media.navigator.streams.fake': false } });
    }
    page = await openTestPage(browser, `${server.origin}/page.html`);
    const chromiumPage = page.chromium;
    if (chromiumPage) graph = await watchGraph(await chromiumPage.context().newCDPSession(chromiumPage));
  }, 60_000);

  afterAll(async () => {
    await browser?.close();
    await microphone?.stop();
  });

  describe('a microphone that plays a speech WAV with silences, through the worklet node', () => {
    let result: Awaited<ReturnType<typeof window.T.microphoneAndFile>>;
    const loopSeconds = padded.length / speech.sampleRate;

    beforeAll(async () => {
      result = await page.evaluate(([ms, label]) => window.T.microphoneAndFile('/speech-padded.wav', ms, label), [
        Math.round((loopSeconds + 1.5) * 1000),
        microphone?.label,
      ] as const);
    }, 60_000);

    it('opens the microphone with echo cancellation, noise suppression and gain control off', () => {
      expect(result.settings).toEqual({ echoCancellation: false, noiseSuppression: false, autoGainControl: false });
      expect(result.devices).toBeGreaterThan(0);
      if (microphone) expect(result.microphoneLabel).toBe(microphone.label);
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
      // Firefox's capture path (PulseAudio, cubeb, its graph's drift correction) puts the microphone's samples at
      // any fraction of a hop from the file's and its timeline drifts a little, so a matching segment differs more
      // (measured: mostly 0.000–0.013, up to about 0.028 on a loaded machine; a glitched one 0.06–0.08).
      const tolerance = name === 'firefox' ? 0.03 : 0.02;
      const mic = result.mic.map((frame) => frame.mouthOpen);
      const file = result.file.map((frame) => frame.mouthOpen);
      const segment = Math.round((0.25 * result.sampleRate) / 256);
      // The same speech backwards: as loud and as busy as the file, but not the same frames (the control).
      const reversed = [...file].reverse();
      /** The lag at which `part` (from frame `start`) best matches `track`, and its mean |Δ mouthOpen| there. */
      const bestMatch = (part: number[], start: number, track: number[]) => {
        let best = { lag: 0, difference: Infinity };
        for (let at = 0; at + segment <= track.length; at++) {
          let sum = 0;
          for (let i = 0; i < segment; i++) sum += Math.abs((part[i] as number) - (track[at + i] as number));
          if (sum / segment < best.difference) best = { lag: at - start, difference: sum / segment };
        }
        return best;
      };
      const lags: number[] = [];
      const differences: number[] = [];
      const controlDifferences: number[] = [];
      let speechSegments = 0;
      let matched = 0;
      for (let start = 0; start + segment <= mic.length; start += segment) {
        const part = mic.slice(start, start + segment);
        if (Math.max(...part) < 0.05) continue;
        speechSegments++;
        const best = bestMatch(part, start, file);
        differences.push(best.difference);
        controlDifferences.push(bestMatch(part, start, reversed).difference);
        if (best.difference < tolerance) {
          matched++;
          lags.push(best.lag);
        }
      }

      const median = (values: number[]) => [...values].sort((a, b) => a - b)[values.length >> 1] as number;
      const medianLag = median(lags);
      // The file loops, so a lag and the same lag plus one loop are the same alignment.
      const loopFrames = (loopSeconds * result.sampleRate) / 256;
      const consistent = lags.filter((lag) => {
        const distance = (((lag - medianLag) % loopFrames) + loopFrames) % loopFrames;
        return Math.min(distance, loopFrames - distance) <= 20;
      }).length;
      console.log(
        `${name}: mic vs file: ${matched}/${speechSegments} speech segments match (mean |Δ mouthOpen| < ${tolerance}), ${consistent} within ±20 frames of the median lag ${medianLag}; median |Δ| ${median(differences).toFixed(3)}; the reversed file: ${controlDifferences.filter((d) => d < tolerance).length} match, median |Δ| ${median(controlDifferences).toFixed(3)}`,
      );
      expect(speechSegments).toBeGreaterThan(8);
      // A segment that straddles one of Firefox's input dropouts matches at no lag. Over nine runs on this machine
      // (2026-12-16/17) Firefox matched 0.65–1.00 of its segments (the lowest in CI runs on a loaded machine), while
      // Chromium always matched all but one. So in Firefox more than half of the segments must match. The same
      // speech backwards, as loud and as busy but not the same frames, stays under that bar (logged: 3–8 of 16–21
      // segments, 0.18–0.38, median |Δ| 0.04–0.05 against 0.004–0.010 for the file), so it still tells the speech
      // the microphone carried from any other.
      if (name === 'firefox') {
        expect(matched / speechSegments).toBeGreaterThan(0.5);
      } else {
        expect(matched / speechSegments).toBeGreaterThan(0.75);
      }
      // Firefox's input loses audio on a loaded machine (measured at load 19 on 2 cores: its timeline jumped by up
      // to 0.75 s within one run), so only Chromium's lags must agree; in Firefox each segment matching the file at
      // some lag is what shows the microphone carries the same speech.
      if (name === 'chromium') expect(consistent / matched).toBeGreaterThan(0.9);
    });

    // Chromium only: the graph comes from its DevTools protocol's WebAudio domain.
    it.runIf(name === 'chromium')(
      'never connects the microphone to the destination, at any moment (graph from the DevTools protocol)',
      () => {
        const seen = graph as Graph;
        const fromMic = reachableFrom(seen, 'MediaStreamAudioSource');
        const fromFiles = reachableFrom(seen, 'AudioBufferSource');
        expect(seen.types.size).toBeGreaterThan(0);
        expect([...fromMic]).toContain('AudioWorklet');
        expect(fromMic.has('AudioDestination')).toBe(false);
        // The heard file source does reach the speakers, through the visual-lead delay: the check can see a path.
        expect(fromFiles.has('AudioDestination')).toBe(true);
        expect(fromFiles.has('Delay')).toBe(true);
        expect(fromFiles.has('Gain')).toBe(true);
      },
    );

    it('plays the heard file through the visual-lead delay at the volume set', () => {
      expect(result.leadSeconds).toBeCloseTo(0.03, 6);
      expect(result.heardGain).toBeCloseTo(0.5, 6);
    });
  });
});
