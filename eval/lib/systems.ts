import { analyzeBuffer, type AnalyzeOptions } from '../../src/core/index.js';
import type { Track } from './score.js';
import { VOWEL_CLASSES, type VowelClass } from './vowel-score.js';

/** Mono audio to analyse. */
export interface Audio {
  /** Sample rate in Hz. */
  readonly sampleRate: number;
  /** Samples, full scale ±1. */
  readonly samples: Float32Array;
}

/**
 * Runs the project's engine over the file ({@link analyzeBuffer}) and returns its frames as a track: the live
 * (causal) frames unless `causal: false` is given, which gives the offline bake (aligned with the audio).
 */
export function engineTrack(audio: Audio, options: AnalyzeOptions): Track {
  return engineRun(audio, options).track;
}

/**
 * {@link engineTrack}, plus the vocal-tract factor γ in use at the last frame (the default model's estimate
 * when γ is automatic; NaN for the paper model, which reports no γ).
 */
export function engineRun(audio: Audio, options: AnalyzeOptions): { track: Track; finalGamma: number } {
  const frames = analyzeBuffer(audio.samples, audio.sampleRate, { causal: true, ...options, includeEnergies: true });
  const last = frames[frames.length - 1];
  const finalGamma = last?.features?.vocalTract ?? Number.NaN;
  const track: Track = {
    times: Float64Array.from(frames, (f) => f.time),
    kiss: Float64Array.from(frames, (f) => f.kiss),
    lipsClosed: Float64Array.from(frames, (f) => f.lipsClosed),
    mouthOpen: Float64Array.from(frames, (f) => f.mouthOpen),
  };
  const withVowels = frames.length > 0 && frames.every((f) => f.vowels);
  return {
    track: withVowels
      ? { ...track, vowels: vowelChannels((c) => Float64Array.from(frames, (f) => f.vowels![c])) }
      : track,
    finalGamma,
  };
}

/** Builds the five vowel channels of a track, one per class. */
export function vowelChannels(channel: (name: VowelClass) => Float64Array): Record<VowelClass, Float64Array> {
  return Object.fromEntries(VOWEL_CLASSES.map((name) => [name, channel(name)])) as Record<VowelClass, Float64Array>;
}

/**
 * The VRM rig as it was before issue 14: each of the five mouth expressions a clamped linear mix of the three
 * weights (kiss, lipsClosed, mouthOpen). The baseline the vowel weights are compared with.
 */
export const LINEAR_MIX_VRM: Readonly<
  Record<VowelClass, { readonly kiss: number; readonly lipsClosed: number; readonly mouthOpen: number }>
> = {
  a: { kiss: -0.6, lipsClosed: 0, mouthOpen: 1 }, // aa
  i: { kiss: -0.5, lipsClosed: 0.5, mouthOpen: 0 }, // ih
  u: { kiss: 0.9, lipsClosed: 0, mouthOpen: -0.3 }, // ou
  e: { kiss: -0.4, lipsClosed: 0.3, mouthOpen: 0.4 }, // ee
  o: { kiss: 0.6, lipsClosed: 0, mouthOpen: 0.5 }, // oh
};

/** A track with its vowel channels replaced by {@link LINEAR_MIX_VRM} of its three weights. */
export function linearMixTrack(track: Track): Track {
  const clamp = (v: number) => Math.min(1, Math.max(0, v));
  return {
    ...track,
    vowels: vowelChannels((name) => {
      const m = LINEAR_MIX_VRM[name];
      return Float64Array.from(track.times, (_, i) =>
        clamp(
          m.kiss * clamp(track.kiss[i] as number) +
            m.lipsClosed * clamp(track.lipsClosed[i] as number) +
            m.mouthOpen * clamp(track.mouthOpen[i] as number),
        ),
      );
    }),
  };
}

/** Update rate of the volume baseline in Hz (one requestAnimationFrame at 60 frames/s). */
export const VOLUME_BASELINE_RATE_HZ = 60;
/** Samples the volume baseline looks back over (the AnalyserNode's default fftSize). */
export const VOLUME_BASELINE_WINDOW = 2048;

/**
 * The volume mouth of ChatVRM and its forks: every 1/60 s the peak |x| of the last 2048 samples,
 * s = 1 / (1 + e^(−45·v + 5)), mouthOpen = s where s ≥ 0.1, else 0; kiss and lipsClosed stay 0.
 * Frame i ends at sample round(i·sampleRate/60); samples before the start count as silence.
 */
export function volumeBaselineTrack(audio: Audio): Track {
  const { samples, sampleRate } = audio;
  const count = Math.floor((samples.length * VOLUME_BASELINE_RATE_HZ) / sampleRate);
  const times = new Float64Array(count);
  const mouthOpen = new Float64Array(count);
  for (let i = 0; i < count; i++) {
    const end = Math.round(((i + 1) * sampleRate) / VOLUME_BASELINE_RATE_HZ);
    let peak = 0;
    for (let j = Math.max(0, end - VOLUME_BASELINE_WINDOW); j < end; j++)
      peak = Math.max(peak, Math.abs(samples[j] as number));
    const s = 1 / (1 + Math.exp(-45 * peak + 5));
    times[i] = end / sampleRate;
    mouthOpen[i] = s >= 0.1 ? s : 0;
  }
  // ChatVRM drives the VRM expression `aa` alone from this value: the other four vowels stay 0.
  const vowels = vowelChannels((name) => (name === 'a' ? mouthOpen : new Float64Array(count)));
  return { times, kiss: new Float64Array(count), lipsClosed: new Float64Array(count), mouthOpen, vowels };
}

/** The wawa-lipsync visemes (Oculus names) and the three weights each is mapped to. */
export const WAWA_VISEME_WEIGHTS: Readonly<Record<string, { kiss: number; lipsClosed: number; mouthOpen: number }>> = {
  // Each viseme takes the corpus target of the class of the phone it is named after (eval/visemes.json).
  viseme_sil: { kiss: 0, lipsClosed: 0, mouthOpen: 0 }, // silence → sil
  viseme_PP: { kiss: 0, lipsClosed: 1, mouthOpen: 0 }, // p b m → closed
  viseme_FF: { kiss: 0, lipsClosed: 0.5, mouthOpen: 0.1 }, // f v → labiodental
  viseme_TH: { kiss: 0, lipsClosed: 0, mouthOpen: 0.35 }, // th dh → other
  viseme_DD: { kiss: 0, lipsClosed: 0, mouthOpen: 0.35 }, // t d → other
  viseme_kk: { kiss: 0, lipsClosed: 0, mouthOpen: 0.35 }, // k g → other
  viseme_CH: { kiss: 1, lipsClosed: 0, mouthOpen: 0.2 }, // ch jh sh → round
  viseme_SS: { kiss: 0, lipsClosed: 0, mouthOpen: 0.35 }, // s z → other
  viseme_nn: { kiss: 0, lipsClosed: 0, mouthOpen: 0.35 }, // n l → other
  viseme_RR: { kiss: 0, lipsClosed: 0, mouthOpen: 0.35 }, // r → other
  viseme_aa: { kiss: 0, lipsClosed: 0, mouthOpen: 1 }, // a (father) → open
  viseme_E: { kiss: 0, lipsClosed: 0, mouthOpen: 1 }, // E (bed) → open
  viseme_I: { kiss: 0, lipsClosed: 0, mouthOpen: 0.35 }, // I (bit) → other
  viseme_O: { kiss: 0.5, lipsClosed: 0, mouthOpen: 0.7 }, // O (thought) → open_round
  viseme_U: { kiss: 1, lipsClosed: 0, mouthOpen: 0.2 }, // u (boot) → round
};

/** The vowel class each of wawa-lipsync's five Oculus vowel visemes names. */
export const WAWA_VOWEL_VISEMES: Readonly<Record<string, VowelClass>> = {
  viseme_aa: 'a',
  viseme_I: 'i',
  viseme_U: 'u',
  viseme_E: 'e',
  viseme_O: 'o',
};

/**
 * Turns a sequence of wawa-lipsync visemes at frame times (s) into a track; its vowel channels are 1 on the frames
 * of the matching Oculus vowel viseme and 0 elsewhere.
 */
export function wawaTrack(times: readonly number[], visemes: readonly string[]): Track {
  const weights = visemes.map((name) => {
    const weight = WAWA_VISEME_WEIGHTS[name];
    if (!weight) throw new Error(`lipsync-live: unknown wawa-lipsync viseme "${name}"`);
    return weight;
  });
  return {
    times: Float64Array.from(times),
    kiss: Float64Array.from(weights, (w) => w.kiss),
    lipsClosed: Float64Array.from(weights, (w) => w.lipsClosed),
    mouthOpen: Float64Array.from(weights, (w) => w.mouthOpen),
    vowels: vowelChannels((name) => Float64Array.from(visemes, (v) => (WAWA_VOWEL_VISEMES[v] === name ? 1 : 0))),
  };
}
