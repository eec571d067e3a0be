import { open, type FileHandle } from 'node:fs/promises';
import { WavFormatError, WavParser, type WavFormat } from './wav-parser.js';

/** An input that cannot be decoded; the message names the problem, the CLI adds the prefix and the file. */
export class InputError extends Error {
  /** @param message - The problem, e.g. `truncated WAV: …`. */
  constructor(message: string) {
    super(message);
    this.name = 'InputError';
  }
}

/** The containers/codecs the CLI reads. */
export type AudioFormat = 'wav' | 'mp3' | 'ogg-vorbis' | 'opus' | 'flac';

/** File name suffixes picked up when a folder is scanned (lower case). */
export const AUDIO_EXTENSIONS = ['.wav', '.wave', '.mp3', '.ogg', '.oga', '.opus', '.flac'] as const;

/** Bytes read per call; the two read buffers of this size are what bounds memory while decoding. */
export const READ_BLOCK_BYTES = 64 * 1024;

/**
 * Receives decoded mono audio; `samples` is reused after the call. `finite` is true when the source
 * cannot hold a NaN or an infinity (integer PCM), so the receiver may skip checking for them.
 */
export type AudioSink = (samples: Float32Array, sampleRate: number, finite: boolean) => void;

/** What decoding a file found. */
export interface DecodeResult {
  /** The detected format. */
  format: AudioFormat;
  /** Sample rate in Hz. */
  sampleRate: number;
  /** Mono samples decoded. */
  samples: number;
}

/** Reports progress as bytes read of the file's size. */
export type ByteProgress = (bytesRead: number, totalBytes: number) => void;

/**
 * Detects the format from the first bytes (magic numbers), not from the file name.
 *
 * @returns The format, or `null` when the bytes are none of the supported ones.
 */
export function sniffFormat(head: Uint8Array): AudioFormat | null {
  const ascii = (from: number, to: number): string => String.fromCharCode(...head.subarray(from, to));
  const magic = ascii(0, 4);
  if (magic === 'RIFF' || magic === 'RIFX' || magic === 'RF64') return 'wav';
  if (magic === 'fLaC') return 'flac';
  if (magic === 'OggS') {
    // The first Ogg page carries the codec's identification header right after the segment table.
    const segments = head[26] ?? 0;
    const body = 27 + segments;
    if (ascii(body, body + 8) === 'OpusHead') return 'opus';
    if (ascii(body + 1, body + 7) === 'vorbis') return 'ogg-vorbis';
    return null;
  }
  if (ascii(0, 3) === 'ID3') return 'mp3';
  const b0 = head[0] ?? 0;
  const b1 = head[1] ?? 0;
  // An MPEG audio frame header: 11 sync bits, a valid version and layer.
  if (b0 === 0xff && (b1 & 0xe0) === 0xe0 && (b1 & 0x18) !== 0x08 && (b1 & 0x06) !== 0) return 'mp3';
  return null;
}

function describeUnknown(head: Uint8Array): string {
  if (head.length === 0) return 'empty file (0 bytes)';
  let printable = 0;
  for (const byte of head)
    if ((byte >= 0x20 && byte < 0x7f) || byte === 0x09 || byte === 0x0a || byte === 0x0d) printable++;
  const kind = printable === head.length ? 'it looks like text' : 'unknown magic bytes';
  return `not a supported audio file (${kind}); expected WAV, MP3, Ogg Vorbis, Opus or FLAC`;
}

/** Maps a Node file-system error to a short human message. */
export function describeFsError(error: unknown): string {
  const code = (error as { code?: string }).code;
  switch (code) {
    case 'ENOENT':
      return 'file not found (was it moved or deleted?)';
    case 'EACCES':
    case 'EPERM':
      return 'permission denied';
    case 'EISDIR':
      return 'is a folder, not a file';
    case 'ENOTDIR':
      return 'a part of the path is not a folder';
    default:
      return code ? `cannot read (${code})` : `cannot read (${String((error as Error).message ?? error)})`;
  }
}

interface StreamingDecoder {
  ready: Promise<void>;
  decode(data: Uint8Array):
    | { channelData: Float32Array[]; samplesDecoded: number; sampleRate: number; errors: { message: string }[] }
    | Promise<{
        channelData: Float32Array[];
        samplesDecoded: number;
        sampleRate: number;
        errors: { message: string }[];
      }>;
  flush?: () => Promise<{
    channelData: Float32Array[];
    samplesDecoded: number;
    sampleRate: number;
    errors: { message: string }[];
  }>;
  free(): void;
}

async function createDecoder(format: Exclude<AudioFormat, 'wav'>): Promise<StreamingDecoder> {
  // Loaded on demand: a WAV-only run never instantiates the WebAssembly decoders.
  switch (format) {
    case 'mp3': {
      const { MPEGDecoder } = await import('mpg123-decoder');
      return new MPEGDecoder() as StreamingDecoder;
    }
    case 'flac': {
      const { FLACDecoder } = await import('@wasm-audio-decoders/flac');
      return new FLACDecoder() as StreamingDecoder;
    }
    case 'ogg-vorbis': {
      const { OggVorbisDecoder } = await import('@wasm-audio-decoders/ogg-vorbis');
      return new OggVorbisDecoder() as StreamingDecoder;
    }
    case 'opus': {
      const { OggOpusDecoder } = await import('ogg-opus-decoder');
      return new OggOpusDecoder() as StreamingDecoder;
    }
  }
}

/**
 * Reads a file front to back in blocks of {@link READ_BLOCK_BYTES} into two alternating buffers, and
 * asks for the next block as soon as it hands one out: the read then runs on the I/O thread while
 * the caller decodes, instead of the decoder waiting for every block in turn. A block stays valid
 * until the next call to {@link BlockReader.next}.
 */
class BlockReader {
  private readonly buffers = [new Uint8Array(READ_BLOCK_BYTES), new Uint8Array(READ_BLOCK_BYTES)];
  private turn = 0;
  private pending: Promise<Uint8Array>;

  constructor(private readonly handle: FileHandle) {
    this.pending = this.start();
  }

  /** The next block; empty at the end of the file. */
  async next(): Promise<Uint8Array> {
    const block = await this.pending;
    this.pending = block.length > 0 ? this.start() : Promise.resolve(block);
    return block;
  }

  /** Waits for a read still under way, so the file can be closed (its error, if any, is not wanted then). */
  async settle(): Promise<void> {
    await this.pending.catch(() => undefined);
  }

  private start(): Promise<Uint8Array> {
    const buffer = this.buffers[this.turn] as Uint8Array;
    this.turn ^= 1;
    const read = this.handle.read(buffer, 0, buffer.length, null).then(
      ({ bytesRead }) => buffer.subarray(0, bytesRead),
      (error: unknown) => {
        throw new InputError(describeFsError(error));
      },
    );
    // A read that fails after the caller stopped (bad header, decoder error) must not become an
    // unhandled rejection; next() still sees the failure when it awaits the same promise.
    read.catch(() => undefined);
    return read;
  }
}

const FORMAT_LABEL: Record<AudioFormat, string> = {
  wav: 'WAV',
  mp3: 'MP3',
  flac: 'FLAC',
  'ogg-vorbis': 'Ogg Vorbis',
  opus: 'Opus',
};

/**
 * Decodes a file block by block with two fixed-size read buffers and hands mono samples to `sink`
 * as they are decoded, so memory does not grow with the file's length (the compressed decoders
 * keep their own small frame buffers).
 *
 * @param path - The file.
 * @param sink - Receives each block of mono samples with the sample rate.
 * @param onProgress - Optional byte progress.
 * @throws {@link InputError} naming the problem.
 */
export async function decodeFile(path: string, sink: AudioSink, onProgress?: ByteProgress): Promise<DecodeResult> {
  let handle: FileHandle;
  try {
    handle = await open(path, 'r');
  } catch (error) {
    throw new InputError(describeFsError(error));
  }
  let reader: BlockReader | null = null;
  try {
    const stat = await handle.stat();
    if (stat.isDirectory()) throw new InputError('is a folder, not a file');
    const total = stat.size;
    reader = new BlockReader(handle);
    const read = reader.next.bind(reader);
    let block = await read();
    const format = sniffFormat(block);
    if (format === null) throw new InputError(describeUnknown(block));
    let bytesRead = 0;
    if (format === 'wav') {
      const parser = new WavParser();
      try {
        while (block.length > 0) {
          bytesRead += block.length;
          parser.push(block, (samples) => {
            const wavFormat = parser.format as WavFormat;
            sink(samples, wavFormat.sampleRate, wavFormat.encoding === 'pcm');
          });
          onProgress?.(bytesRead, total);
          if (parser.finished) break;
          block = await read();
        }
        parser.end();
      } catch (error) {
        if (error instanceof WavFormatError) throw new InputError(error.message);
        throw error;
      }
      const wavFormat = parser.format;
      return { format, sampleRate: wavFormat ? wavFormat.sampleRate : 0, samples: parser.framesDecoded };
    }
    const decoder = await createDecoder(format);
    await decoder.ready;
    let sampleRate = 0;
    let samples = 0;
    let mono = new Float32Array(0);
    const deliver = (decoded: Awaited<ReturnType<StreamingDecoder['decode']>>): void => {
      if (decoded.errors.length > 0) {
        throw new InputError(
          `${FORMAT_LABEL[format]} decoding failed: ${decoded.errors[0]?.message ?? 'corrupt data'}`,
        );
      }
      const count = decoded.samplesDecoded;
      if (count === 0 || decoded.channelData.length === 0) return;
      if (sampleRate !== 0 && decoded.sampleRate !== sampleRate) {
        throw new InputError(`sample rate changes inside the file (${sampleRate} Hz, then ${decoded.sampleRate} Hz)`);
      }
      sampleRate = decoded.sampleRate;
      if (mono.length < count) mono = new Float32Array(count);
      const channels = decoded.channelData;
      const scale = 1 / channels.length;
      for (let i = 0; i < count; i++) {
        let sum = 0;
        for (const channel of channels) sum += channel[i] as number;
        mono[i] = sum * scale;
      }
      samples += count;
      sink(mono.subarray(0, count), sampleRate, false);
    };
    try {
      while (block.length > 0) {
        bytesRead += block.length;
        deliver(await decoder.decode(block.slice()));
        onProgress?.(bytesRead, total);
        block = await read();
      }
      if (decoder.flush) deliver(await decoder.flush());
    } finally {
      decoder.free();
    }
    return { format, sampleRate, samples };
  } finally {
    await reader?.settle();
    await handle.close();
  }
}
