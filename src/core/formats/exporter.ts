import type { RigMapping } from '../rigs.js';
import type { MouthCueOptions } from './rhubarb.js';
import type { LipTrack } from './track.js';

/** What an exporter needs besides the track. */
export interface ExportContext {
  /** Name of the rig whose channels are written (`paper`, `arkit`, …). */
  readonly rigName: string;
  /** The rig's mapping table: channel name → how it follows the three weights. */
  readonly rig: RigMapping;
  /** How the Rhubarb formats derive mouth cues (extended shapes, durations); default: {@link MouthCueOptions}' defaults. */
  readonly mouthCues?: MouthCueOptions;
}

/**
 * One output format. Exporters are pure: they turn a track into text and touch no file, so
 * the CLI, tests and any other caller share them. The text comes as a sequence of chunks so
 * that a long track is never one huge string.
 */
export interface Exporter {
  /** The `--format` name, e.g. `csv`. */
  readonly name: string;
  /** File name suffix the CLI appends to the input's base name, e.g. `.csv`. */
  readonly extension: string;
  /** One line for `--help`. */
  readonly description: string;
  /**
   * Serialises a track.
   *
   * @param track - The baked track.
   * @param context - The rig to write.
   * @returns The file's text in chunks, in order; their concatenation is the file.
   */
  export(track: LipTrack, context: ExportContext): Iterable<string>;
}

/**
 * Rows per yielded chunk: big enough to be fast, small enough to keep memory flat. A chunk's pieces
 * live until it is yielded; at 4096 rows they outlived the young-generation collections and piled up
 * in the old generation (a 60-minute JSON export raised peak RSS by 14 MB, against 6 MB at 1024 rows,
 * at the same speed; bench/cli.mjs measures the whole run).
 */
export const ROWS_PER_CHUNK = 1024;

/** Zeros that pad the decimals of {@link fixed4}'s fast path, indexed by the number of digits of the decimals minus one. */
const DECIMAL_PADDING = ['000', '00', '0', ''];
/** Below 2^26 the product `value · 10⁴` is within 2^-27 of its exact value, far inside the margin the fast path keeps from a tie. */
const FAST_FIXED4_LIMIT = 2 ** 26;

/**
 * Formats a number with 4 decimals (no exponent, no `-0.0000`): exactly `value.toFixed(4)`, except
 * that `-0.0000` reads `0.0000`.
 *
 * A long track writes hundreds of thousands of these, and `toFixed` was most of the export time, so
 * non-negative values below 6710.8864 are rounded here by integer arithmetic. That gives the same
 * digits as `toFixed` whenever the scaled value is not within 10⁻⁶ of a tie (half-way between two
 * results), where the rounding error of the scaling could matter; those and all other values go
 * through `toFixed`. The test suite compares both on every frame time of an hour at common rates,
 * on random weights and times, and on decimal ties (about 2 million values).
 */
export function fixed4(value: number): string {
  const scaled = value * 10000;
  if (scaled >= 0 && scaled < FAST_FIXED4_LIMIT) {
    const floor = Math.floor(scaled);
    const fraction = scaled - floor;
    if (fraction < 0.499999 || fraction > 0.500001) {
      const units = fraction > 0.5 ? floor + 1 : floor;
      const whole = Math.floor(units / 10000);
      const decimals = units - whole * 10000;
      const digits = decimals < 10 ? 0 : decimals < 100 ? 1 : decimals < 1000 ? 2 : 3;
      return `${whole}.${DECIMAL_PADDING[digits] as string}${decimals}`;
    }
  }
  const text = value.toFixed(4);
  return text === '-0.0000' ? '0.0000' : text;
}
