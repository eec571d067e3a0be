import type { RigChannelMapping, RigWeights } from '../rigs.js';
import { ROWS_PER_CHUNK, fixed4, type Exporter } from './exporter.js';
import { rigRow } from './table.js';
import { frameTime, type LipTrack } from './track.js';

/** Version of the `json` format; it changes only when a reader would have to change. */
export const JSON_FORMAT_VERSION = 1;

/**
 * `json`: `{ "formatVersion": 1, "metadata": { source, duration, sampleRate, frameRate, preset, params,
 * generator, rig }, "channels": [...], "frames": [[time, w1, w2, …], …] }`, times in seconds and weights
 * in [0, 1] with 4 decimals, one frame per line.
 */
export const jsonExporter: Exporter = {
  name: 'json',
  extension: '.json',
  description: 'JSON: formatVersion, metadata, channels and frames [[time, w1, …], …]',
  *export(track: LipTrack, context) {
    const names = Object.keys(context.rig);
    const mappings = names.map((name) => context.rig[name] as RigChannelMapping);
    const metadata = { ...track.metadata, rig: context.rigName };
    let chunk =
      `{\n  "formatVersion": ${JSON_FORMAT_VERSION},\n  "metadata": ${JSON.stringify(metadata)},\n` +
      `  "channels": ${JSON.stringify(names)},\n  "frames": [`;
    const weights: RigWeights = { kiss: 0, lipsClosed: 0, mouthOpen: 0 };
    const row = new Float64Array(names.length);
    for (let k = 0; k < track.frameCount; k++) {
      rigRow(track, k, mappings, weights, row);
      let line = (k === 0 ? '\n    [' : ',\n    [') + fixed4(frameTime(track, k));
      for (let c = 0; c < row.length; c++) line += ',' + fixed4(row[c] as number);
      chunk += line + ']';
      if ((k + 1) % ROWS_PER_CHUNK === 0) {
        yield chunk;
        chunk = '';
      }
    }
    yield chunk + (track.frameCount > 0 ? '\n  ]\n}\n' : ']\n}\n');
  },
};
