/**
 * Output formats of baked tracks, behind one {@link Exporter} interface. Pure: no Node built-ins.
 *
 * @packageDocumentation
 */
import type { Exporter } from './exporter.js';
import { jsonExporter } from './json.js';
import { jsonlExporter } from './jsonl.js';
import { rhubarbJsonExporter, rhubarbTsvExporter } from './rhubarb.js';
import { csvExporter, tsvExporter } from './table.js';
import { threeClipExporter } from './three-clip.js';

export { fixed4, ROWS_PER_CHUNK, type Exporter, type ExportContext } from './exporter.js';
export {
  TrackBuilder,
  frameTime,
  frameWeights,
  type LipTrack,
  type TrackMetadata,
  type OutputFrameListener,
} from './track.js';
export { csvExporter, tsvExporter, rigRow } from './table.js';
export { jsonExporter, JSON_FORMAT_VERSION } from './json.js';
export { jsonlExporter, JsonlLines } from './jsonl.js';
export {
  rhubarbJsonExporter,
  rhubarbTsvExporter,
  mouthCues,
  shapeOf,
  MOUTH_SHAPES,
  SHAPE_THRESHOLDS,
  thresholdsForPreset,
  type ShapeThresholds,
  type MouthCue,
  type MouthCueOptions,
  type MouthShape,
} from './rhubarb.js';
export { threeClipExporter } from './three-clip.js';

/** Every exporter by its `--format` name. */
export const EXPORTERS = {
  csv: csvExporter,
  tsv: tsvExporter,
  json: jsonExporter,
  jsonl: jsonlExporter,
  'rhubarb-json': rhubarbJsonExporter,
  'rhubarb-tsv': rhubarbTsvExporter,
  'three-clip': threeClipExporter,
} as const satisfies Record<string, Exporter>;

/** A `--format` name. */
export type FormatName = keyof typeof EXPORTERS;

/** Every format name, in documentation order. */
export const FORMAT_NAMES = Object.keys(EXPORTERS) as FormatName[];
