// Turning what a TTS service or a voice agent sends (raw bytes, typed arrays, base64 inside JSON) into the float
// frames the stream player takes, with the errors a caller can act on.
import { LipSyncWebError } from './errors.js';

/** Sample format of raw PCM bytes: `s16` little-endian 16-bit integers, `f32` little-endian 32-bit floats. */
export type PcmFormat = 's16' | 'f32';

/** Anything {@link PcmStream.push} accepts. */
export type PcmChunk = ArrayBuffer | ArrayBufferView;

function badChunk(message: string): LipSyncWebError {
  return new LipSyncWebError(message, 'bad-chunk');
}

/**
 * Decodes base64 text into bytes (what the JSON events of streaming TTS and realtime voice APIs carry).
 *
 * @param text - Standard base64 (`+/`, optional `=` padding); whitespace is ignored.
 * @throws {@link LipSyncWebError} `bad-chunk` when the text is not base64.
 */
export function decodeBase64(text: string): Uint8Array<ArrayBuffer> {
  if (typeof text !== 'string') throw badChunk(`base64 audio must be a string (got ${typeof text})`);
  let binary: string;
  try {
    binary = atob(text.replace(/\s+/g, ''));
  } catch {
    throw badChunk(`the text is not base64 (starts ${JSON.stringify(text.slice(0, 16))})`);
  }
  const bytes = new Uint8Array(binary.length);
  for (let i = 0; i < binary.length; i++) bytes[i] = binary.charCodeAt(i);
  return bytes;
}

/**
 * Decodes base64 PCM16 (16-bit little-endian samples, the format of most streaming TTS and voice-agent APIs) into
 * samples.
 *
 * @param text - Base64 of the samples' bytes.
 * @returns The samples, interleaved as they were sent.
 * @throws {@link LipSyncWebError} `bad-chunk` when the text is not base64 or decodes to an odd number of bytes.
 */
export function decodeBase64Pcm16(text: string): Int16Array<ArrayBuffer> {
  const bytes = decodeBase64(text);
  if (bytes.byteLength % 2 !== 0) {
    throw badChunk(`base64 PCM16 decodes to ${bytes.byteLength} bytes, an odd number: 16-bit samples take 2 bytes`);
  }
  return new Int16Array(bytes.buffer, 0, bytes.byteLength / 2);
}

/** Copies `bytes` into a new buffer when a typed array cannot view them in place (an unaligned offset). */
function aligned(view: ArrayBufferView, size: number): ArrayBufferLike {
  if (view.byteOffset % size === 0) return view.buffer;
  return new Uint8Array(view.buffer, view.byteOffset, view.byteLength).slice().buffer;
}

/**
 * @internal Converts one chunk into interleaved float samples in a new array (which the stream transfers to the
 * audio thread). An `Int16Array` is 16-bit samples and a `Float32Array` float samples whatever `format` says; raw
 * bytes (an ArrayBuffer, a Uint8Array, a DataView, a Node Buffer) are read as `format`.
 *
 * @throws {@link LipSyncWebError} `bad-chunk` for another type, a partial frame or a non-finite sample.
 */
export function chunkToFloat(chunk: PcmChunk, format: PcmFormat, channels: number): Float32Array<ArrayBuffer> {
  let out: Float32Array<ArrayBuffer>;
  if (chunk instanceof Int16Array) {
    out = int16ToFloat(chunk);
  } else if (chunk instanceof Float32Array) {
    out = new Float32Array(chunk);
  } else if (chunk instanceof ArrayBuffer || ArrayBuffer.isView(chunk)) {
    const view = chunk instanceof ArrayBuffer ? new Uint8Array(chunk) : chunk;
    if (!(view instanceof Uint8Array || view instanceof DataView || view instanceof Int8Array)) {
      throw badChunk(
        `a ${view.constructor.name} is not PCM: push an Int16Array, a Float32Array or raw bytes (ArrayBuffer, Uint8Array)`,
      );
    }
    const size = format === 's16' ? 2 : 4;
    if (view.byteLength % size !== 0) {
      throw badChunk(
        `a chunk of ${view.byteLength} bytes is not a whole number of ${format} samples (${size} bytes each)` +
          (size === 2 ? ': an odd byte length' : ''),
      );
    }
    const buffer = aligned(view, size);
    const offset = view.byteOffset % size === 0 ? view.byteOffset : 0;
    out =
      format === 's16'
        ? int16ToFloat(new Int16Array(buffer, offset, view.byteLength / 2))
        : new Float32Array(new Float32Array(buffer, offset, view.byteLength / 4));
  } else {
    const kind =
      chunk === null ? 'null' : typeof chunk === 'object' ? (chunk as object).constructor.name : typeof chunk;
    throw badChunk(`a chunk must be an ArrayBuffer, an Int16Array, a Float32Array or bytes (got ${kind})`);
  }
  if (out.length % channels !== 0) {
    throw badChunk(`a chunk of ${out.length} samples is not a whole number of ${channels}-channel frames`);
  }
  for (let i = 0; i < out.length; i++) {
    if (!Number.isFinite(out[i])) throw badChunk(`sample ${i} of the chunk is ${String(out[i])}, not a finite number`);
  }
  return out;
}

function int16ToFloat(samples: Int16Array): Float32Array<ArrayBuffer> {
  const out = new Float32Array(samples.length);
  for (let i = 0; i < samples.length; i++) out[i] = (samples[i] as number) / 32768;
  return out;
}
