import { readFileSync } from 'node:fs';
import { decodeWavBuffer } from '../../src/cli/wav-parser.js';

/** A decoded test fixture. */
export interface Pcm {
  sampleRate: number;
  samples: Float32Array;
}

/** Reads a WAV fixture, mixed to mono, with the CLI's own parser. */
export function readWav(path: string | URL): Pcm {
  const { format, samples } = decodeWavBuffer(readFileSync(path));
  return { sampleRate: format.sampleRate, samples };
}

/** Encodes mono float samples as a 16-bit PCM WAV (clipped to ±1): the evaluation tools' encoder. */
export { encodeWav16 } from '../../eval/lib/corpus.js';
