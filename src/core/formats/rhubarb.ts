import type { RigWeights } from '../rigs.js';
import { PRESETS, type ModelName, type PresetName } from '../presets.js';
import type { LipWeights } from '../rules.js';
import type { Exporter } from './exporter.js';
import { frameWeights, type LipTrack } from './track.js';

/**
 * Rhubarb Lip Sync's mouth shapes: A–F are the basic six, G, H and X the extended ones.
 * See https://github.com/DanielSWolf/rhubarb-lip-sync#mouth-shapes.
 */
export const MOUTH_SHAPES = ['A', 'B', 'C', 'D', 'E', 'F', 'G', 'H', 'X'] as const;
/** One of {@link MOUTH_SHAPES}. */
export type MouthShape = (typeof MOUTH_SHAPES)[number];

/** One mouth cue: a shape held from `start` to `end` (seconds). */
export interface MouthCue {
  /** Start in seconds. */
  start: number;
  /** End in seconds (the next cue's start). */
  end: number;
  /** The mouth shape. */
  value: MouthShape;
}

/** The thresholds of {@link shapeOf}, on weights in [0, 1]. */
export interface ShapeThresholds {
  /** Below this on every weight the mouth is at rest: silence or a closure. */
  readonly rest: number;
  /** lipsClosed at or above this with mouthOpen below `closedJaw` is teeth on lip, G. */
  readonly teeth: number;
  /** mouthOpen below this counts as a closed jaw for G. */
  readonly closedJaw: number;
  /** mouthOpen at or above this is wide open, D. */
  readonly wide: number;
  /** mouthOpen at or above this is open, C (or H with frication). */
  readonly open: number;
  /** lipsClosed at or above this with an open (C-range) mouth is H. */
  readonly tongue: number;
  /** kiss at or above this is puckered, F. */
  readonly pucker: number;
  /** kiss at or above this is slightly rounded, E. */
  readonly round: number;
  /** Rounding (E, F) wins over opening (C, D, H) when kiss ≥ this × mouthOpen, dimensionless. */
  readonly roundOverOpen: number;
}

/**
 * Thresholds per analysis model, because the models spread their weights differently. Set by
 * inspecting each model's weights on espeak-ng speech (not fitted on a scored corpus):
 *
 * - `default`: mouthOpen spans 0–0.9 on vowels, kiss stays near 0 except on rounded sounds
 *   (0.2–0.9), lipsClosed reaches 0.5–1 on fricatives;
 * - `paper`: kiss sits at 0.5–0.8 through most voiced speech (its rule rises as the 700–3000 Hz band
 *   falls), mouthOpen reaches only 0.1–0.3 on open vowels, lipsClosed passes 0.4 on strong fricatives.
 */
export const SHAPE_THRESHOLDS = {
  default: {
    rest: 0.1,
    teeth: 0.5,
    closedJaw: 0.1,
    wide: 0.6,
    open: 0.3,
    tongue: 0.3,
    pucker: 0.5,
    round: 0.25,
    roundOverOpen: 1,
  },
  paper: {
    rest: 0.1,
    teeth: 0.4,
    closedJaw: 0.05,
    wide: 0.25,
    open: 0.15,
    tongue: 0.3,
    pucker: 0.7,
    round: 0.4,
    roundOverOpen: 4,
  },
} as const satisfies Record<ModelName, ShapeThresholds>;

/** The thresholds for a track made with the named preset (the `default` model's for an unknown name). */
export function thresholdsForPreset(preset: string): ShapeThresholds {
  const model: ModelName = Object.prototype.hasOwnProperty.call(PRESETS, preset)
    ? PRESETS[preset as PresetName].model
    : 'default';
  return SHAPE_THRESHOLDS[model];
}

/**
 * Options of the cue derivation.
 */
export interface MouthCueOptions {
  /** Shortest cue in seconds; shorter runs merge into the cue before (or after, at the start). Default 0.05. */
  minCueDuration?: number;
  /** Longest rest inside speech, in seconds, drawn as closed lips A rather than idle X. Default 0.3. */
  maxClosureDuration?: number;
  /** Which extended shapes to use, a subset of `GHX` (as Rhubarb's `--extendedShapes`). Default `GHX`. */
  extendedShapes?: string;
  /** Thresholds of {@link shapeOf}; default: those of the model of the track's preset ({@link thresholdsForPreset}). */
  thresholds?: ShapeThresholds;
}

/**
 * The shape of one frame, from its weights and thresholds (see {@link SHAPE_THRESHOLDS}), first match wins:
 *
 * 1. every weight below `rest` → rest (resolved later to A or X by duration);
 * 2. lipsClosed ≥ `teeth` and mouthOpen < `closedJaw` → G (strong frication, jaw closed: "f v", also "s");
 * 3. lipsClosed above both other weights → B (clenched teeth: "s t k");
 * 4. kiss ≥ `round` and kiss ≥ `roundOverOpen`·mouthOpen → F when kiss ≥ `pucker` ("oo", "w"), else E ("o");
 * 5. mouthOpen ≥ `wide` → D ("aa");
 * 6. mouthOpen ≥ `open` → H when lipsClosed ≥ `tongue` (open and voiced with frication, the nearest the
 *    three weights come to Rhubarb's "l"), else C ("eh");
 * 7. kiss ≥ `pucker` → F, kiss ≥ `round` → E;
 * 8. anything else → B (slightly open).
 *
 * @returns A shape letter, or `null` for rest.
 */
export function shapeOf(
  weights: Readonly<LipWeights>,
  t: ShapeThresholds = SHAPE_THRESHOLDS.default,
): Exclude<MouthShape, 'A' | 'X'> | null {
  const { kiss, lipsClosed, mouthOpen } = weights;
  if (kiss < t.rest && lipsClosed < t.rest && mouthOpen < t.rest) return null;
  if (lipsClosed >= t.teeth && mouthOpen < t.closedJaw) return 'G';
  if (lipsClosed > kiss && lipsClosed > mouthOpen) return 'B';
  if (kiss >= t.round && kiss >= t.roundOverOpen * mouthOpen) return kiss >= t.pucker ? 'F' : 'E';
  if (mouthOpen >= t.wide) return 'D';
  if (mouthOpen >= t.open) return lipsClosed >= t.tongue ? 'H' : 'C';
  if (kiss >= t.pucker) return 'F';
  if (kiss >= t.round) return 'E';
  return 'B';
}

/** Rhubarb's fallbacks for a shape outside the chosen extended set: G → B, H → C, X → A. */
const FALLBACK: Partial<Record<MouthShape, MouthShape>> = { G: 'B', H: 'C', X: 'A' };

/**
 * Derives Rhubarb-style mouth cues from a track: each output frame gets a shape by {@link shapeOf};
 * rest frames become A (lips closed) when the rest lasts at most `maxClosureDuration` between two
 * sounds, else X (idle); runs shorter than `minCueDuration` merge into the previous cue; shapes
 * outside `extendedShapes` fall back as Rhubarb's do. The cues cover 0 … duration without gaps.
 */
export function mouthCues(track: LipTrack, options: MouthCueOptions = {}): MouthCue[] {
  const minCue = options.minCueDuration ?? 0.05;
  const maxClosure = options.maxClosureDuration ?? 0.3;
  const extended = options.extendedShapes ?? 'GHX';
  const thresholds = options.thresholds ?? thresholdsForPreset(track.metadata.preset);
  const { frameRate, duration } = track.metadata;
  const weights: RigWeights = { kiss: 0, lipsClosed: 0, mouthOpen: 0 };
  const runs: MouthCue[] = [];
  const pushRun = (value: MouthShape | 'rest', start: number, end: number): void => {
    const last = runs[runs.length - 1];
    if (last && last.value === value) last.end = end;
    else runs.push({ start, end, value: value as MouthShape });
  };
  for (let k = 0; k < track.frameCount; k++) {
    const start = k / frameRate;
    const end = Math.min((k + 1) / frameRate, duration);
    if (end <= start) break;
    pushRun(shapeOf(frameWeights(track, k, weights), thresholds) ?? ('rest' as MouthShape), start, end);
  }
  for (let i = 0; i < runs.length; i++) {
    const run = runs[i] as MouthCue;
    if ((run.value as string) !== 'rest') continue;
    const inside = i > 0 && i < runs.length - 1;
    run.value = inside && run.end - run.start <= maxClosure ? 'A' : 'X';
  }
  const cues: MouthCue[] = [];
  for (const run of runs) {
    let value = run.value;
    while (!extended.includes(value) && FALLBACK[value]) value = FALLBACK[value] as MouthShape;
    const last = cues[cues.length - 1];
    if (last && (last.value === value || run.end - run.start < minCue)) last.end = run.end;
    else cues.push({ start: run.start, end: run.end, value });
  }
  if (cues.length > 1) {
    const first = cues[0] as MouthCue;
    const second = cues[1] as MouthCue;
    if (first.end - first.start < minCue) {
      second.start = first.start;
      cues.shift();
    }
  }
  return mergeEqual(cues);
}

function mergeEqual(cues: MouthCue[]): MouthCue[] {
  const out: MouthCue[] = [];
  for (const cue of cues) {
    const last = out[out.length - 1];
    if (last && last.value === cue.value) last.end = cue.end;
    else out.push(cue);
  }
  return out;
}

function seconds2(value: number): string {
  return value.toFixed(2);
}

/**
 * Rounds cue boundaries to Rhubarb's 0.01 s and drops cues that rounding empties, so that the
 * written cues stay contiguous and strictly increasing.
 */
function rounded(cues: readonly MouthCue[]): { start: string; end: string; value: MouthShape }[] {
  const out: { start: string; end: string; value: MouthShape }[] = [];
  for (const cue of cues) {
    const start = seconds2(cue.start);
    const end = seconds2(cue.end);
    if (end === start) continue;
    const last = out[out.length - 1];
    if (last && last.value === cue.value) last.end = end;
    else out.push({ start: last ? last.end : start, end, value: cue.value });
  }
  return out;
}

/**
 * `rhubarb-json`: the JSON of Rhubarb Lip Sync's `--exportFormat json`, `{ "metadata": { "soundFile",
 * "duration" }, "mouthCues": [{ "start", "end", "value" }, …] }`, times in seconds with 2 decimals.
 * `soundFile` is the base name (Rhubarb writes an absolute path).
 */
export const rhubarbJsonExporter: Exporter = {
  name: 'rhubarb-json',
  extension: '.rhubarb.json',
  description: "Rhubarb Lip Sync's JSON: mouthCues with shapes A–H and X",
  *export(track, context) {
    const cues = rounded(mouthCues(track, context.mouthCues));
    const lines = cues.map((cue) => `    { "start": ${cue.start}, "end": ${cue.end}, "value": "${cue.value}" }`);
    yield (
      `{\n  "metadata": {\n    "soundFile": ${JSON.stringify(track.metadata.source)},\n` +
      `    "duration": ${seconds2(track.metadata.duration)}\n  },\n  "mouthCues": [\n${lines.join(',\n')}\n  ]\n}\n`
    );
  },
};

/**
 * `rhubarb-tsv`: Rhubarb Lip Sync's `--exportFormat tsv`: one line `start<TAB>shape` per cue, then a
 * last line `end<TAB>X` (A without extended X) at the end of the audio, times in seconds with 2 decimals.
 */
export const rhubarbTsvExporter: Exporter = {
  name: 'rhubarb-tsv',
  extension: '.rhubarb.tsv',
  description: "Rhubarb Lip Sync's TSV: start time and shape per cue, X at the end",
  *export(track, context) {
    const cues = rounded(mouthCues(track, context.mouthCues));
    let text = '';
    for (const cue of cues) text += `${cue.start}\t${cue.value}\n`;
    const end = cues.length > 0 ? (cues[cues.length - 1] as { end: string }).end : seconds2(track.metadata.duration);
    // Rhubarb closes with the idle shape, which is A when X is not among the extended shapes.
    const idle = (context.mouthCues?.extendedShapes ?? 'GHX').includes('X') ? 'X' : 'A';
    yield text + `${end}\t${idle}\n`;
  },
};
