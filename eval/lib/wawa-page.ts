// Browser side of the wawa-lipsync run (bundled by eval/lib/wawa.ts): plays one WAV into the
// library's AnalyserNode and records its viseme once per animation frame.
import { Lipsync } from 'wawa-lipsync';

interface WawaInternals {
  audioContext: AudioContext;
  analyser: AnalyserNode;
}

/** Delay before playback starts, in s, so the first animation frames see the start of the file. */
const START_DELAY_S = 0.1;
/** Frames recorded after the end of the file, in s. */
const TAIL_S = 0.05;

async function runWawaItem(url: string): Promise<{ times: number[]; visemes: string[]; contextRate: number }> {
  const lipsync = new Lipsync();
  // connectAudio() only accepts a media element; a buffer source gives sample-exact start times.
  // It feeds the same AnalyserNode that connectAudio() would.
  const { audioContext, analyser } = lipsync as unknown as WawaInternals;
  await audioContext.resume();
  const buffer = await audioContext.decodeAudioData(await (await fetch(url)).arrayBuffer());
  const source = audioContext.createBufferSource();
  source.buffer = buffer;
  source.connect(analyser);
  const startAt = audioContext.currentTime + START_DELAY_S;
  source.start(startAt);
  const times: number[] = [];
  const visemes: string[] = [];
  await new Promise<void>((resolve) => {
    const step = () => {
      const time = audioContext.currentTime - startAt;
      if (time > buffer.duration + TAIL_S) return resolve();
      lipsync.processAudio();
      if (time >= 0) {
        times.push(time);
        visemes.push(lipsync.viseme);
      }
      requestAnimationFrame(step);
    };
    requestAnimationFrame(step);
  });
  const contextRate = audioContext.sampleRate;
  await audioContext.close();
  return { times, visemes, contextRate };
}

(window as unknown as { runWawaItem: typeof runWawaItem }).runWawaItem = runWawaItem;
