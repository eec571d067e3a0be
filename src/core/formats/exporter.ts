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

/** Rows per yielded chunk: big enough to be fast, small enough to keep memory flat. */
export const ROWS_PER_CHUNK = 4096;

/** Formats a number with 4 decimals (no exponent, no `-0.0000`). */
export function fixed4(value: number): string {
  const text = value.toFixed(4);
  return text === '-0.0000' ? '0.0000' : text;
}
