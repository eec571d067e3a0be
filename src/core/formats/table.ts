import { evaluateChannel, type RigChannelMapping, type RigWeights } from '../rigs.js';
import { ROWS_PER_CHUNK, fixed4, type ExportContext, type Exporter } from './exporter.js';
import { frameTime, frameWeights, type LipTrack } from './track.js';

/**
 * Writes the rig's channels for every output frame into `row` (one value per channel, table order).
 * Shared by the tabular and JSON exporters so that every format carries the same numbers.
 */
export function rigRow(
  track: LipTrack,
  index: number,
  mappings: readonly RigChannelMapping[],
  weights: RigWeights,
  row: Float64Array,
): void {
  frameWeights(track, index, weights);
  for (let c = 0; c < mappings.length; c++) row[c] = evaluateChannel(mappings[c] as RigChannelMapping, weights);
}

function* delimited(track: LipTrack, context: ExportContext, separator: string): Iterable<string> {
  const names = Object.keys(context.rig);
  const mappings = names.map((name) => context.rig[name] as RigChannelMapping);
  const weights: RigWeights = { kiss: 0, lipsClosed: 0, mouthOpen: 0 };
  const row = new Float64Array(names.length);
  let chunk = ['time', ...names].join(separator) + '\n';
  for (let k = 0; k < track.frameCount; k++) {
    rigRow(track, k, mappings, weights, row);
    let line = fixed4(frameTime(track, k));
    for (let c = 0; c < row.length; c++) line += separator + fixed4(row[c] as number);
    chunk += line + '\n';
    if ((k + 1) % ROWS_PER_CHUNK === 0) {
      yield chunk;
      chunk = '';
    }
  }
  if (chunk !== '') yield chunk;
}

/**
 * `csv`: a header `time,<channel>,…` (for the paper rig `time,kiss,lipsClosed,mouthOpen`), then one
 * line per output frame: time in seconds and each channel in [0, 1], all with 4 decimals.
 */
export const csvExporter: Exporter = {
  name: 'csv',
  extension: '.csv',
  description: 'comma-separated: time,<channel>… one row per output frame, 4 decimals',
  export: (track, context) => delimited(track, context, ','),
};

/** `tsv`: the same columns as {@link csvExporter}, separated by tabs. */
export const tsvExporter: Exporter = {
  name: 'tsv',
  extension: '.tsv',
  description: 'tab-separated, the same columns as csv',
  export: (track, context) => delimited(track, context, '\t'),
};
