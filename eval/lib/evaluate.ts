import {
  DEFAULT_PRESET,
  LipSyncEngine,
  PRESETS,
  PRESET_NAMES,
  type LipSyncOptions,
  type PresetName,
} from '../../src/core/index.js';
import { DEFAULT_MODEL_TUNING } from '../../src/core/dsp.js';
import type { CorpusItem } from './corpus.js';
import { engineRun, engineTrack, linearMixTrack, volumeBaselineTrack } from './systems.js';
import { poolVowelSegments, scoreVowelItem, type VowelScore, type VowelSegment } from './vowel-score.js';
import {
  poolScores,
  scoreItem,
  type ItemScore,
  type PooledScore,
  type Track,
  type VisemeClass,
  type VisemeTarget,
} from './score.js';
import {
  addNoise,
  convolve,
  FAST_TEMPO,
  filterCascade,
  laptopMicrophoneFilters,
  LAPTOP_MICROPHONE,
  leadInFor,
  LEAD_IN_SECONDS,
  mixSecondTalker,
  resample,
  roomImpulseResponse,
  ROOM,
  HALL,
  SECOND_TALKER_DB,
  TELEPHONE_LINE,
  secondTalkerIndex,
  seedFor,
  speechPower,
  speechShapedNoise,
  stretchedTime,
  telephoneLineFilters,
  timeStretch,
  whiteNoise,
} from './variants.js';

/**
 * Vocal-tract factors tried for "paper, best γ per voice": ±40 % around the paper's female value,
 * the range a user tuning by hand would try. Larger γ keep raising open_r on 16 kHz voices only
 * because the subtracted top band moves up against Nyquist, where synthetic speech has almost no
 * energy, which is no vocal-tract fit.
 */
export const GAMMA_GRID = [0.6, 0.7, 0.8, 0.9, 1, 1.1, 1.2, 1.3, 1.4] as const;
/** Signal-to-noise ratio of the noisy variants, in dB (speech power over noise power). */
export const NOISE_SNR_DB = 20;

// The microphone, line, room, session and speaking-rate variants: the last of VARIANT_NAMES, and MIC_VARIANTS.
const MIC_VARIANT_NAMES = [
  'laptop',
  'reverb',
  'hall',
  'talker20',
  'up44k1',
  'up48k',
  'down8k',
  'fast130',
  'warm20',
] as const;
/** The variants the harness derives from a corpus. */
export const VARIANT_NAMES = [
  'orig',
  '44k1',
  '48k',
  'white20',
  'speech20',
  'formants85',
  'formants120',
  ...MIC_VARIANT_NAMES,
] as const;
/** One of {@link VARIANT_NAMES}. */
export type VariantName = (typeof VARIANT_NAMES)[number];

/** What each variant is. */
export const VARIANT_DOC: Readonly<Record<VariantName, string>> = {
  orig: 'the files as they are (the voice’s own rate)',
  '44k1': 'resampled to 44100 Hz (windowed sinc)',
  '48k': 'resampled to 48000 Hz (windowed sinc)',
  white20: `seeded Gaussian white noise at ${NOISE_SNR_DB} dB SNR (speech power over the labelled speech)`,
  speech20: `seeded speech-shaped noise (the item's long-term spectrum) at ${NOISE_SNR_DB} dB SNR`,
  formants85:
    'every frequency × 0.85 (played 15 % slower, resampled back to the file’s rate, labels stretched): a longer vocal tract, a deep voice',
  formants120:
    'every frequency × 1.2 (played 20 % faster, resampled back, labels compressed): a shorter vocal tract, a child-like voice',
  laptop: `a laptop microphone: ${LAPTOP_MICROPHONE.highPassHz} Hz high-pass and ${LAPTOP_MICROPHONE.lowPassHz / 1000} kHz low-pass (2nd-order Butterworth each; no low-pass where the file has no such band), +${LAPTOP_MICROPHONE.shelfDb} dB high shelf at ${LAPTOP_MICROPHONE.shelfHz / 1000} kHz`,
  reverb: `room reverberation: convolved with a generated impulse response (direct sound + seeded exponentially decaying noise, RT60 ${ROOM.rt60} s, direct-to-reverberant ratio ${ROOM.drrDb} dB)`,
  hall: `a hall: the same generated impulse response with RT60 ${HALL.rt60} s and a direct-to-reverberant ratio of ${HALL.drrDb} dB (a public speech recorded from the room)`,
  talker20: `a second talker ${SECOND_TALKER_DB} dB below the speech: another item of the corpus (another voice where there is one), resampled, repeated to the item's length, mixed`,
  up44k1:
    'only the items below 44.1 kHz (8/16 kHz recordings), resampled to 44100 Hz: what a browser’s 44.1 kHz context makes of them',
  up48k: 'only the items below 44.1 kHz, resampled to 48000 Hz',
  fast130: `fast speech: played ${FAST_TEMPO}× as fast with its pitch and formants kept (WSOLA time-compression, labels through its time map), so every phone, closures included, lasts ${Math.round(100 - 100 / FAST_TEMPO)} % less`,
  down8k: `only the items above 8 kHz (16–48 kHz recordings), resampled to 8000 Hz and band-passed ${TELEPHONE_LINE.highPassHz}–${TELEPHONE_LINE.lowPassHz} Hz: the same voices through a telephone line`,
  warm20: `a long session: each item heard after up to ${LEAD_IN_SECONDS} s of the same voice (its other items at the same rate, in corpus order, joined; none for a voice of one item), only the item scored`,
};

/** The variants of a user's microphone, line, room, session and speaking rate (recorded-speech conditions), scored on the core systems only. */
export const MIC_VARIANTS: readonly VariantName[] = MIC_VARIANT_NAMES;

/** Sample rate of the `down8k` variant (a telephone line), in Hz. */
export const TELEPHONE_RATE = 8000;

/** Frequency factor of each formant-scaling variant. */
export const FORMANT_SCALE: Readonly<Partial<Record<VariantName, number>>> = { formants85: 0.85, formants120: 1.2 };

/**
 * Makes one variant of every item (of the items below 44.1 kHz for `up44k1` and `up48k`, of those above 8 kHz for
 * `down8k`); labels are unchanged except for the formant-scaling variants.
 */
export function makeVariant(items: readonly CorpusItem[], variant: VariantName): CorpusItem[] {
  if (variant === 'down8k') {
    const line = telephoneLineFilters(TELEPHONE_RATE);
    return items
      .filter((item) => item.sampleRate > TELEPHONE_RATE)
      .map((item) => ({
        ...item,
        samples: filterCascade(resample(item.samples, item.sampleRate, TELEPHONE_RATE), line),
        sampleRate: TELEPHONE_RATE,
        variant,
      }));
  }
  if (variant === 'up44k1' || variant === 'up48k') {
    const rate = variant === 'up44k1' ? 44100 : 48000;
    return items
      .filter((item) => item.sampleRate < 44100)
      .map((item) => ({ ...item, samples: resample(item.samples, item.sampleRate, rate), sampleRate: rate, variant }));
  }
  const voices = items.map((item) => item.voice);
  return items.map((item, index) => {
    let { samples, sampleRate } = item;
    const scale = FORMANT_SCALE[variant];
    if (scale !== undefined) {
      // Read at `scale` times the rate, every frequency (F0 and formants alike) and every duration scale with it.
      samples = resample(samples, sampleRate * scale, sampleRate);
      const labels = item.labels.map((phone) => ({ ...phone, start: phone.start / scale, end: phone.end / scale }));
      return { ...item, samples, sampleRate, variant, labels, duration: item.duration / scale };
    }
    if (variant === 'fast130') {
      const stretched = timeStretch(samples, sampleRate, FAST_TEMPO);
      // The labels through the frames' own time map: WSOLA moves events by up to 8 ms against t / tempo.
      const duration = item.duration / FAST_TEMPO;
      const moved = (seconds: number) =>
        seconds >= item.duration
          ? duration
          : Math.min(duration, stretchedTime(stretched, seconds, sampleRate, FAST_TEMPO));
      const labels = item.labels.map((phone) => ({ ...phone, start: moved(phone.start), end: moved(phone.end) }));
      return { ...item, samples: stretched.samples, sampleRate, variant, labels, duration };
    }
    if (variant === '44k1' || variant === '48k') {
      const rate = variant === '44k1' ? 44100 : 48000;
      samples = resample(samples, sampleRate, rate);
      sampleRate = rate;
    } else if (variant === 'white20' || variant === 'speech20') {
      const seed = seedFor(`${item.id}/${variant}`);
      const noise =
        variant === 'white20'
          ? whiteNoise(samples.length, seed)
          : speechShapedNoise(samples, sampleRate, item.labels, seed);
      samples = addNoise(samples, noise, speechPower(samples, sampleRate, item.labels), NOISE_SNR_DB);
    } else if (variant === 'laptop') {
      samples = filterCascade(samples, laptopMicrophoneFilters(sampleRate));
    } else if (variant === 'reverb' || variant === 'hall') {
      const room = variant === 'reverb' ? ROOM : HALL;
      const seed = seedFor(`${item.id}/${variant}`);
      samples = convolve(samples, roomImpulseResponse(sampleRate, room.rt60, seed, room.drrDb));
    } else if (variant === 'warm20') {
      const leadIn = leadInFor(items, index);
      const joined = new Float32Array(leadIn.length + samples.length);
      joined.set(leadIn, 0);
      joined.set(samples, leadIn.length);
      return { ...item, samples: joined, variant, leadInSeconds: leadIn.length / sampleRate };
    } else if (variant === 'talker20') {
      const other = secondTalkerIndex(voices, index);
      if (other !== null) samples = mixSecondTalker(samples, sampleRate, item.labels, items[other] as CorpusItem);
    }
    return { ...item, samples, sampleRate, variant, duration: item.duration };
  });
}

/** Scores of one system on one set of items, pooled overall and by group. */
export interface SystemResult {
  /** System name as printed. */
  readonly system: string;
  /** What it is, with its parameters. */
  readonly description: string;
  /** Pooled over all items. */
  readonly pooled: PooledScore;
  /** Pooled per language, per sex and per voice (keys `lang:en`, `sex:F`, `voice:fslt`). */
  readonly groups: Record<string, PooledScore>;
  /** Per item. */
  readonly items: ItemScore[];
  /** The chosen γ per voice, for the best-γ system. */
  readonly gammaPerVoice?: Record<string, number>;
  /** For a preset that estimates γ: per voice, the median over its items of the γ in use at each item's end. */
  readonly estimatedGammaPerVoice?: Record<string, number>;
  /** The track of every item, for plots (not written to JSON). */
  readonly tracks: Track[];
  /** The vowel-identity score (issue 14), pooled and per language and sex; absent when the tracks have no vowels. */
  readonly vowels?: VowelResult;
  /** A row that only the vowel table shows (its three weights are another row's). */
  readonly vowelOnly?: boolean;
}

/** Vowel-identity scores of one system. */
export interface VowelResult {
  /** Over all items. */
  readonly pooled: VowelScore;
  /** Per language and per sex (keys `lang:en`, `sex:F`). */
  readonly groups: Record<string, VowelScore>;
}

/**
 * The vowel-identity score of a system's tracks, pooled and per language and sex, or undefined when any track has
 * no vowel channels.
 */
export function scoreVowels(items: readonly CorpusItem[], tracks: readonly Track[]): VowelResult | undefined {
  if (!tracks.every((track) => track.vowels)) return undefined;
  const perItem: VowelSegment[][] = items.map((item, index) => scoreVowelItem(item, tracks[index] as Track));
  const groups: Record<string, VowelScore> = {};
  const keysOf = (item: CorpusItem) => [`lang:${item.lang}`, `sex:${item.sex}`];
  for (const key of [...new Set(items.flatMap(keysOf))].sort()) {
    groups[key] = poolVowelSegments(perItem.filter((_, i) => keysOf(items[i] as CorpusItem).includes(key)).flat());
  }
  return { pooled: poolVowelSegments(perItem.flat()), groups };
}

/** Pools the item scores overall and per language, sex and voice. */
export function summarise(
  items: readonly CorpusItem[],
  scores: ItemScore[],
): { pooled: PooledScore; groups: Record<string, PooledScore> } {
  const groups: Record<string, PooledScore> = {};
  const keysOf = (item: CorpusItem) => [`lang:${item.lang}`, `sex:${item.sex}`, `voice:${item.voice}`];
  const keys = [...new Set(items.flatMap(keysOf))].sort();
  for (const key of keys) {
    groups[key] = poolScores(scores.filter((_, index) => keysOf(items[index] as CorpusItem).includes(key)));
  }
  return { pooled: poolScores(scores), groups };
}

/** Scores tracks (one per item) as one system. */
export function scoreSystem(
  system: string,
  description: string,
  items: readonly CorpusItem[],
  tracks: Track[],
  targets: Readonly<Record<VisemeClass, VisemeTarget>>,
): SystemResult {
  const scores = items.map((item, index) => scoreItem(item, tracks[index] as Track, targets));
  const vowels = scoreVowels(items, tracks);
  return { system, description, ...summarise(items, scores), items: scores, tracks, ...(vowels ? { vowels } : {}) };
}

function describeOptions(options: LipSyncOptions): string {
  const preset = PRESETS[options.preset ?? 'paper'];
  const gamma = options.vocalTract ?? preset.vocalTract;
  return `δ ${preset.sensitivity}, τ ${preset.smoothing}, γ ${gamma}, fftSize ${preset.fftSize}, ${preset.frameRate} frames/s`;
}

/**
 * Presets also scored as the offline bake (`causal: false`: frames shifted earlier by the model's group delay),
 * in a row `NAME (offline)` after the preset's own row, which is the live (causal) engine.
 */
export const OFFLINE_PRESETS: readonly PresetName[] = [...new Set<PresetName>([DEFAULT_PRESET, 'paper'])];

/**
 * An alternative offline bake, for comparison with the shift (`--zero-phase`): the default model's causal frames
 * run through its attack/release smoother a second time, backwards in time, so that the smoothing's delay cancels
 * (a forward-backward, zero-phase pass; it smooths twice as much), then shifted earlier by half the window only.
 */
export function zeroPhaseTrack(item: CorpusItem): Track {
  const preset = PRESETS[DEFAULT_PRESET];
  const engine = new LipSyncEngine(item.sampleRate, { preset: DEFAULT_PRESET });
  const hop = engine.hopSeconds;
  const releaseS = -1 / 60 / Math.log(preset.smoothing);
  const attackS = releaseS * DEFAULT_MODEL_TUNING.attackRatio;
  const attack = 1 - Math.exp(-hop / attackS);
  const release = 1 - Math.exp(-hop / releaseS);
  // Half the window: the full delay minus the smoothing's (the delay with τ = 0 is the window's alone).
  const window = new LipSyncEngine(item.sampleRate, { preset: DEFAULT_PRESET, smoothing: 0 }).delaySeconds;
  const causal = engineTrack(item, { preset: DEFAULT_PRESET });
  const backward = (values: ArrayLike<number>) => {
    const out = new Float64Array(values.length);
    let state = 0;
    for (let i = values.length - 1; i >= 0; i--) {
      const target = values[i] as number;
      state += (target - state) * (target > state ? attack : release);
      out[i] = state;
    }
    return out;
  };
  // Shift by whole hops and a linear interpolation, as the bake does.
  const shift = (values: ArrayLike<number>) =>
    Float64Array.from({ length: values.length }, (_, i) => {
      const position = i + window / hop;
      const j = Math.floor(position);
      const f = position - j;
      const a = values[Math.min(j, values.length - 1)] as number;
      const b = values[Math.min(j + 1, values.length - 1)] as number;
      return a + (b - a) * f;
    });
  return {
    times: causal.times,
    kiss: shift(backward(causal.kiss)),
    lipsClosed: shift(backward(causal.lipsClosed)),
    mouthOpen: shift(backward(causal.mouthOpen)),
  };
}

/** Which systems {@link runNodeSystems} runs. */
export interface SystemChoice {
  /**
   * `all` (default): every preset, `default γ1`, the offline rows, paper with the best γ per voice, the volume
   * baseline; `core`: the default preset live and offline, `paper` and the volume baseline (the microphone variants).
   */
  readonly systems?: 'all' | 'core';
  /** Also the forward-backward alternative to the offline shift, `default (zero-phase)`. */
  readonly zeroPhase?: boolean;
}

/** The engine-based and baseline systems (everything that runs in Node). */
export function runNodeSystems(
  items: readonly CorpusItem[],
  targets: Readonly<Record<VisemeClass, VisemeTarget>>,
  choice: SystemChoice = {},
): SystemResult[] {
  const results: SystemResult[] = [];
  const core = choice.systems === 'core';
  const volume = () =>
    scoreSystem(
      'volume (ChatVRM)',
      'peak |x| of the last 2048 samples every 1/60 s, s = 1/(1+e^(−45v+5)), mouthOpen = s if s ≥ 0.1 else 0',
      items,
      items.map((item) => volumeBaselineTrack(item)),
      targets,
    );
  for (const name of PRESET_NAMES) {
    if (core && name !== DEFAULT_PRESET && name !== 'paper') continue;
    const runs = items.map((item) => engineRun(item, { preset: name }));
    const tracks = runs.map((run) => run.track);
    const result = scoreSystem(
      name,
      `preset "${name}", live (causal) frames (${describeOptions({ preset: name })})`,
      items,
      tracks,
      targets,
    );
    const offline =
      OFFLINE_PRESETS.includes(name) && !(core && name !== DEFAULT_PRESET)
        ? [
            scoreSystem(
              `${name} (offline)`,
              `preset "${name}", offline bake (frames aligned with the audio: shifted by the analysis delay)`,
              items,
              items.map((item) => engineTrack(item, { preset: name, causal: false })),
              targets,
            ),
            ...(choice.zeroPhase && name === DEFAULT_PRESET
              ? [
                  scoreSystem(
                    `${name} (zero-phase)`,
                    `preset "${name}": its smoothing run again backwards (forward-backward) and half the window shifted, an alternative to the offline shift`,
                    items,
                    items.map((item) => zeroPhaseTrack(item)),
                    targets,
                  ),
                ]
              : []),
          ]
        : [];
    if (name === DEFAULT_PRESET) {
      offline.push({
        ...scoreSystem(
          'linear mix (vrm)',
          `the VRM rig before issue 14 (each vowel expression a clamped linear mix of kiss, lipsClosed and mouthOpen) on preset "${name}"'s live frames`,
          items,
          tracks.map(linearMixTrack),
          targets,
        ),
        vowelOnly: true,
      });
    }
    if (PRESETS[name].vocalTract !== 'auto' || core) {
      results.push(result, ...offline);
      continue;
    }
    const estimatedGammaPerVoice: Record<string, number> = {};
    for (const voice of [...new Set(items.map((item) => item.voice))]) {
      const gammas = runs
        .filter((_, index) => (items[index] as CorpusItem).voice === voice)
        .map((run) => run.finalGamma);
      gammas.sort((a, b) => a - b);
      const middle = gammas.length >> 1;
      estimatedGammaPerVoice[voice] =
        gammas.length % 2
          ? (gammas[middle] as number)
          : ((gammas[middle - 1] as number) + (gammas[middle] as number)) / 2;
    }
    results.push({ ...result, estimatedGammaPerVoice }, ...offline);
    const fixedTracks = items.map((item) => engineTrack(item, { preset: name, vocalTract: 1 }));
    const options = { preset: name, vocalTract: 1 };
    results.push(
      scoreSystem(
        `${name} γ1`,
        `preset "${name}" with γ fixed at 1 instead of estimated (${describeOptions(options)})`,
        items,
        fixedTracks,
        targets,
      ),
    );
  }
  if (core) return [...results, volume()];
  const paper = PRESETS.paper;
  const sameAsPaperAt = (gamma: number) =>
    PRESET_NAMES.some((name) => {
      const preset = PRESETS[name];
      return (
        preset.model === paper.model &&
        preset.sensitivity === paper.sensitivity &&
        preset.smoothing === paper.smoothing &&
        preset.fftSize === paper.fftSize &&
        preset.frameRate === paper.frameRate &&
        preset.vocalTract === gamma &&
        preset.bandEdges.join() === paper.bandEdges.join()
      );
    });
  const byGamma = new Map<number, { tracks: Track[]; scores: ItemScore[] }>();
  for (const gamma of GAMMA_GRID) {
    const tracks = items.map((item) => engineTrack(item, { preset: 'paper', vocalTract: gamma }));
    byGamma.set(gamma, {
      tracks,
      scores: items.map((item, index) => scoreItem(item, tracks[index] as Track, targets)),
    });
  }
  if (!sameAsPaperAt(0.8)) {
    const { tracks } = byGamma.get(0.8) as { tracks: Track[] };
    results.push(
      scoreSystem(
        'paper γ0.8',
        `preset "paper" with γ 0.8 (${describeOptions({ preset: 'paper', vocalTract: 0.8 })})`,
        items,
        tracks,
        targets,
      ),
    );
  }
  const gammaPerVoice: Record<string, number> = {};
  for (const voice of [...new Set(items.map((item) => item.voice))]) {
    let best = 1;
    let bestR = -Infinity;
    for (const gamma of GAMMA_GRID) {
      const { scores } = byGamma.get(gamma) as { scores: ItemScore[] };
      const r = poolScores(scores.filter((_, index) => (items[index] as CorpusItem).voice === voice)).openR;
      if (r > bestR) {
        bestR = r;
        best = gamma;
      }
    }
    gammaPerVoice[voice] = best;
  }
  const bestTracks = items.map(
    (item, index) => (byGamma.get(gammaPerVoice[item.voice] as number) as { tracks: Track[] }).tracks[index] as Track,
  );
  results.push({
    ...scoreSystem(
      'paper best γ',
      `preset "paper" with the γ of [${GAMMA_GRID.join(', ')}] that maximises each voice's pooled open_r`,
      items,
      bestTracks,
      targets,
    ),
    gammaPerVoice,
  });
  results.push(volume());
  return results;
}
