import { evaluateChannel, type RigChannelMapping, type RigMapping, type RigWeights } from '../rigs.js';
import { ROWS_PER_CHUNK, fixed4, type Exporter } from './exporter.js';
import { frameTime, frameWeights } from './track.js';

/** A number rounded to 4 decimals as {@link fixed4} rounds it, written as JSON writes that number (`0`, `0.5`, `0.1234`). */
function number4(value: number): string {
  return String(Number(fixed4(value)));
}

/**
 * Writes output frames as JSON lines, one object per frame: `{"time":0.0167,"kiss":0,"lipsClosed":0,"mouthOpen":0.1234}`
 * with the rig's channel names as keys, time in seconds and channel values in [0, 1], each rounded to 4 decimals
 * (the numbers of the `json` format, written as JSON numbers, so `0.5000` reads `0.5`). Shared by the `jsonl`
 * exporter and the CLI's streaming output, so both write the same bytes.
 */
export class JsonlLines {
  private readonly keys: readonly string[];
  private readonly mappings: readonly RigChannelMapping[];

  /** @param rig - The rig whose channels are written, in its table order. */
  constructor(rig: RigMapping) {
    const names = Object.keys(rig);
    this.keys = names.map((name) => `,${JSON.stringify(name)}:`);
    this.mappings = names.map((name) => rig[name] as RigChannelMapping);
  }

  /**
   * One frame's line, with its newline.
   *
   * @param time - The frame's time in seconds.
   * @param weights - The frame's three weights in [0, 1], with its vowel weights when the track carries them.
   */
  line(time: number, weights: Readonly<RigWeights>): string {
    let text = `{"time":${number4(time)}`;
    for (let c = 0; c < this.mappings.length; c++) {
      text += (this.keys[c] as string) + number4(evaluateChannel(this.mappings[c] as RigChannelMapping, weights));
    }
    return text + '}\n';
  }
}

/**
 * `jsonl`: JSON lines, one object per output frame (see {@link JsonlLines}); no header and no metadata, so that a
 * stream of them can be forwarded line by line. Empty for a track without frames.
 */
export const jsonlExporter: Exporter = {
  name: 'jsonl',
  extension: '.jsonl',
  description: 'JSON lines: {"time":…,"<channel>":…} per output frame, 4 decimals',
  *export(track, context) {
    const lines = new JsonlLines(context.rig);
    const weights: RigWeights = { kiss: 0, lipsClosed: 0, mouthOpen: 0 };
    let chunk = '';
    for (let k = 0; k < track.frameCount; k++) {
      chunk += lines.line(frameTime(track, k), frameWeights(track, k, weights));
      if ((k + 1) % ROWS_PER_CHUNK === 0) {
        yield chunk;
        chunk = '';
      }
    }
    if (chunk !== '') yield chunk;
  },
};
