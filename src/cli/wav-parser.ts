/**
 * A streaming WAV (RIFF/WAVE, little-endian) parser as a pure state machine: bytes go in
 * through {@link WavParser.push} in blocks of any size, mono samples come out per block.
 * It keeps no more than one partial sample frame and the (small) `fmt ` chunk, so memory
 * does not grow with the file. No Node built-ins: it is unit-tested and fuzzed directly.
 * Over 400 lines because every sample layout (8/16/24/32-bit PCM, 32/64-bit float, WAVE_FORMAT_EXTENSIBLE, any
 * channel count) has its own decode loop, kept separate for speed (the CLI's throughput goal).
 */

/** A WAV that cannot be decoded. The message says what is wrong, without a prefix or a path. */
export class WavFormatError extends Error {
  /** @param message - What is wrong with the file, e.g. `truncated WAV: …`. */
  constructor(message: string) {
    super(message);
    this.name = 'WavFormatError';
  }
}

/** The sample encodings the parser decodes. */
export type WavEncoding = 'pcm' | 'float';

/** What the `fmt ` chunk says about the audio. */
export interface WavFormat {
  /** `pcm` (integer) or `float` (IEEE 754). */
  readonly encoding: WavEncoding;
  /** Number of interleaved channels (≥ 1); they are averaged to mono. */
  readonly channels: number;
  /** Sample rate in Hz. */
  readonly sampleRate: number;
  /** Bits per sample of one channel as stored (the container: 8, 16, 24, 32 or 64). */
  readonly bitsPerSample: number;
  /** Bytes per sample frame (all channels). */
  readonly blockAlign: number;
  /** Declared size of the `data` chunk in bytes (known once the data chunk starts, else `null`). */
  readonly dataBytes: number | null;
}

/** Receives a block of mono samples (full scale ±1); the array is reused after the call returns. */
export type SampleSink = (samples: Float32Array) => void;

/** The largest `fmt ` chunk accepted, in bytes (a real one is 16, 18 or 40). */
export const MAX_FMT_CHUNK_BYTES = 1024;

const WAVE_FORMAT_PCM = 0x0001;
const WAVE_FORMAT_IEEE_FLOAT = 0x0003;
const WAVE_FORMAT_EXTENSIBLE = 0xfffe;
/** Bytes 2..15 of the KSDATAFORMAT_SUBTYPE_* GUIDs of WAVE_FORMAT_EXTENSIBLE: the first two bytes hold the format tag. */
const SUBTYPE_GUID_TAIL = [0x00, 0x00, 0x00, 0x00, 0x10, 0x00, 0x80, 0x00, 0x00, 0xaa, 0x00, 0x38, 0x9b, 0x71];

const CODEC_NAMES: Record<number, string> = {
  0x0002: 'Microsoft ADPCM',
  0x0006: 'A-law',
  0x0007: 'µ-law',
  0x0011: 'IMA ADPCM',
  0x0031: 'GSM 6.10',
  0x0050: 'MPEG',
  0x0055: 'MP3',
  0x00ff: 'AAC',
  0x0161: 'WMA',
  0xf1ac: 'FLAC',
};

type State = 'riff' | 'chunk-header' | 'fmt' | 'skip' | 'data' | 'done';

function fourCC(bytes: Uint8Array, at: number): string {
  let text = '';
  for (let i = 0; i < 4; i++) {
    const code = bytes[at + i] as number;
    text += code >= 0x20 && code < 0x7f ? String.fromCharCode(code) : `\\x${code.toString(16).padStart(2, '0')}`;
  }
  return text;
}

function u16(bytes: Uint8Array, at: number): number {
  return (bytes[at] as number) | ((bytes[at + 1] as number) << 8);
}

function u32(bytes: Uint8Array, at: number): number {
  return (
    ((bytes[at] as number) |
      ((bytes[at + 1] as number) << 8) |
      ((bytes[at + 2] as number) << 16) |
      ((bytes[at + 3] as number) << 24)) >>>
    0
  );
}

function codecName(tag: number): string {
  const hex = `0x${tag.toString(16).padStart(4, '0')}`;
  const name = CODEC_NAMES[tag];
  return name ? `${name} (${hex})` : hex;
}

/** Decodes the body of a `fmt ` chunk; throws {@link WavFormatError} for what cannot be read. */
export function parseFmtChunk(body: Uint8Array): Omit<WavFormat, 'dataBytes'> {
  if (body.length < 16) throw new WavFormatError(`fmt chunk is ${body.length} bytes, needs at least 16`);
  let tag = u16(body, 0);
  const channels = u16(body, 2);
  const sampleRate = u32(body, 4);
  const blockAlign = u16(body, 12);
  const bitsPerSample = u16(body, 14);
  if (tag === WAVE_FORMAT_EXTENSIBLE) {
    if (body.length < 40)
      throw new WavFormatError(`WAVE_FORMAT_EXTENSIBLE fmt chunk is ${body.length} bytes, needs 40`);
    tag = u16(body, 24);
    for (let i = 0; i < SUBTYPE_GUID_TAIL.length; i++) {
      if (body[26 + i] !== SUBTYPE_GUID_TAIL[i]) {
        throw new WavFormatError('unsupported WAV codec: WAVE_FORMAT_EXTENSIBLE with an unknown sub-format GUID');
      }
    }
  }
  const supported = 'supported: PCM 8/16/24/32-bit and IEEE float 32/64-bit';
  if (tag !== WAVE_FORMAT_PCM && tag !== WAVE_FORMAT_IEEE_FLOAT) {
    throw new WavFormatError(`unsupported WAV codec ${codecName(tag)}; ${supported}`);
  }
  if (channels === 0) throw new WavFormatError('WAV declares 0 channels');
  if (sampleRate === 0) throw new WavFormatError('WAV declares a sample rate of 0 Hz');
  if (blockAlign === 0 || blockAlign % channels !== 0) {
    throw new WavFormatError(`WAV block align ${blockAlign} does not fit ${channels} channel(s)`);
  }
  const containerBits = (blockAlign / channels) * 8;
  const encoding: WavEncoding = tag === WAVE_FORMAT_PCM ? 'pcm' : 'float';
  const valid = encoding === 'pcm' ? [8, 16, 24, 32] : [32, 64];
  if (!valid.includes(containerBits) || bitsPerSample === 0 || bitsPerSample > containerBits) {
    throw new WavFormatError(
      `unsupported WAV sample size: ${bitsPerSample}-bit ${encoding === 'pcm' ? 'PCM' : 'float'} in ${containerBits}-bit containers; ${supported}`,
    );
  }
  return { encoding, channels, sampleRate, bitsPerSample: containerBits, blockAlign };
}

/**
 * The parser. Typical use:
 *
 * ```ts
 * const parser = new WavParser();
 * for (const block of blocks) parser.push(block, (mono) => engine.push(mono, onFrame));
 * parser.end();
 * ```
 */
export class WavParser {
  /**
   * Data-chunk sizes that a WAV written to a pipe carries because its writer could not seek back to fill in the
   * real one: 0, 0xFFFFFFFF (ffmpeg writes −1) and 0x7FFFF000 (sox). With `unknownLength` they mean "to the end of the
   * stream".
   */
  static readonly UNKNOWN_DATA_SIZES: readonly number[] = [0, 0xffffffff, 0x7ffff000];

  /**
   * A parser for headerless PCM: every byte is sample data in the given layout, until {@link WavParser.end}, which
   * fails when the stream stops inside a sample frame.
   *
   * @param encoding - `pcm` (signed little-endian integers) or `float` (IEEE 754 little-endian).
   * @param bitsPerSample - 8, 16, 24 or 32 for `pcm`; 32 or 64 for `float`.
   * @param channels - Interleaved channels, ≥ 1 (averaged to mono).
   * @param sampleRate - Sample rate in Hz (reported in {@link WavParser.format}).
   * @throws {@link WavFormatError} for a layout the parser does not decode.
   */
  static raw(encoding: WavEncoding, bitsPerSample: number, channels: number, sampleRate: number): WavParser {
    const parser = new WavParser({ unknownLength: true });
    const fmt = new Uint8Array(16);
    const view = new DataView(fmt.buffer);
    view.setUint16(0, encoding === 'pcm' ? WAVE_FORMAT_PCM : WAVE_FORMAT_IEEE_FLOAT, true);
    view.setUint16(2, channels, true);
    view.setUint32(4, sampleRate, true);
    view.setUint16(12, (channels * bitsPerSample) / 8, true);
    view.setUint16(14, bitsPerSample, true);
    parser.fmt = parseFmtChunk(fmt);
    parser.partial = new Uint8Array(parser.fmt.blockAlign);
    parser.headerless = true;
    parser.state = 'data';
    parser.remaining = Infinity;
    return parser;
  }

  private readonly unknownLength: boolean;
  private headerless = false;
  private state: State = 'riff';
  private header = new Uint8Array(MAX_FMT_CHUNK_BYTES);
  private headerFill = 0;
  private headerNeed = 12;
  private chunkId = '';
  private remaining = 0;
  private pad = 0;
  private fmt: Omit<WavFormat, 'dataBytes'> | null = null;
  private dataBytes: number | null = null;
  private partial = new Uint8Array(0);
  private partialFill = 0;
  private out = new Float32Array(0);
  private framesOut = 0;
  private bytesIn = 0;

  /**
   * @param options - `unknownLength` (default false): read a data chunk whose size is one of
   *   {@link WavParser.UNKNOWN_DATA_SIZES} up to the end of the stream, as a WAV written to a pipe needs (standard
   *   input); a file keeps its declared size, so that a lying header is reported as truncated.
   */
  constructor(options: { readonly unknownLength?: boolean } = {}) {
    this.unknownLength = options.unknownLength === true;
  }

  /** The format once the `fmt ` chunk has been read, else `null`. */
  get format(): WavFormat | null {
    return this.fmt ? { ...this.fmt, dataBytes: this.dataBytes } : null;
  }

  /** Mono samples emitted so far. */
  get framesDecoded(): number {
    return this.framesOut;
  }

  /** True once the whole `data` chunk has been decoded (later bytes are ignored). */
  get finished(): boolean {
    return this.state === 'done';
  }

  /**
   * Consumes a block of file bytes.
   *
   * @param bytes - The next bytes of the file, any length.
   * @param sink - Receives the mono samples decoded from this block (not called when there are none).
   * @throws {@link WavFormatError} when the bytes cannot be a supported WAV.
   */
  push(bytes: Uint8Array, sink: SampleSink): void {
    let at = 0;
    this.bytesIn += bytes.length;
    while (at < bytes.length && this.state !== 'done') {
      switch (this.state) {
        case 'riff':
        case 'chunk-header':
        case 'fmt': {
          const take = Math.min(this.headerNeed - this.headerFill, bytes.length - at);
          this.header.set(bytes.subarray(at, at + take), this.headerFill);
          this.headerFill += take;
          at += take;
          if (this.headerFill === this.headerNeed) this.headerComplete();
          break;
        }
        case 'skip': {
          const take = Math.min(this.remaining, bytes.length - at);
          this.remaining -= take;
          at += take;
          if (this.remaining === 0) this.expectChunkHeader();
          break;
        }
        case 'data': {
          const take = Math.min(this.remaining, bytes.length - at);
          this.decode(bytes.subarray(at, at + take), sink);
          this.remaining -= take;
          at += take;
          if (this.remaining === 0) this.state = 'done';
          break;
        }
      }
    }
  }

  /**
   * Declares the end of the file.
   *
   * @throws {@link WavFormatError} when the file ended before the header or the declared data did.
   */
  end(): void {
    if (this.bytesIn === 0) throw new WavFormatError('empty file (0 bytes)');
    switch (this.state) {
      case 'done':
        return;
      case 'data':
        if (this.remaining === Infinity) {
          if (this.partialFill === 0) return;
          const block = (this.fmt as Omit<WavFormat, 'dataBytes'>).blockAlign;
          throw new WavFormatError(
            `truncated ${this.headerless ? 'stream' : 'WAV'}: it ends inside a sample frame (${this.partialFill} of its ${block} bytes)`,
          );
        }
        throw new WavFormatError(
          `truncated WAV: the data chunk declares ${this.dataBytes} bytes but the file ends after ${
            (this.dataBytes as number) - this.remaining
          }`,
        );
      case 'riff':
        throw new WavFormatError(`truncated WAV: the file ends inside the 12-byte RIFF header (${this.bytesIn} bytes)`);
      case 'chunk-header':
        if (this.headerFill === 0) {
          throw new WavFormatError(
            `truncated WAV: the file ends before the ${this.fmt ? 'data' : 'fmt'} chunk (${this.bytesIn} bytes)`,
          );
        }
        throw new WavFormatError('truncated WAV: the file ends inside a chunk header');
      case 'fmt':
        throw new WavFormatError('truncated WAV: the file ends inside the fmt chunk');
      case 'skip':
        throw new WavFormatError(
          `truncated WAV: chunk "${this.chunkId}" declares more bytes than the file has (${this.remaining} missing)`,
        );
    }
  }

  private expectChunkHeader(): void {
    this.state = 'chunk-header';
    this.headerFill = 0;
    this.headerNeed = 8;
  }

  private headerComplete(): void {
    const header = this.header;
    if (this.state === 'riff') {
      const riff = fourCC(header, 0);
      if (riff === 'RIFX') throw new WavFormatError('big-endian RIFX WAV is not supported');
      if (riff === 'RF64') throw new WavFormatError('RF64 (64-bit) WAV is not supported');
      if (riff !== 'RIFF') throw new WavFormatError(`not a WAV file: starts with "${riff}", expected "RIFF"`);
      const wave = fourCC(header, 8);
      if (wave !== 'WAVE') throw new WavFormatError(`not a WAV file: RIFF form type is "${wave}", expected "WAVE"`);
      this.expectChunkHeader();
      return;
    }
    if (this.state === 'fmt') {
      this.fmt = parseFmtChunk(header.subarray(0, this.headerNeed));
      this.partial = new Uint8Array(this.fmt.blockAlign);
      this.afterChunkBody();
      return;
    }
    this.chunkId = fourCC(header, 0);
    const size = u32(header, 4);
    this.pad = size & 1;
    if (this.chunkId === 'fmt ') {
      if (this.fmt) throw new WavFormatError('WAV has two fmt chunks');
      if (size > MAX_FMT_CHUNK_BYTES) {
        throw new WavFormatError(`fmt chunk declares ${size} bytes (at most ${MAX_FMT_CHUNK_BYTES} expected)`);
      }
      if (size < 16) throw new WavFormatError(`fmt chunk is ${size} bytes, needs at least 16`);
      this.state = 'fmt';
      this.headerFill = 0;
      this.headerNeed = size;
    } else if (this.chunkId === 'data') {
      if (!this.fmt) throw new WavFormatError('WAV data chunk comes before the fmt chunk');
      if (this.unknownLength && WavParser.UNKNOWN_DATA_SIZES.includes(size)) {
        this.dataBytes = null;
        this.remaining = Infinity;
        this.state = 'data';
        return;
      }
      this.dataBytes = size;
      this.remaining = size;
      this.state = size === 0 ? 'done' : 'data';
    } else {
      this.remaining = size + this.pad;
      this.state = 'skip';
      if (this.remaining === 0) this.expectChunkHeader();
    }
  }

  private afterChunkBody(): void {
    if (this.pad === 0) {
      this.expectChunkHeader();
    } else {
      this.remaining = this.pad;
      this.state = 'skip';
    }
  }

  private decode(bytes: Uint8Array, sink: SampleSink): void {
    const fmt = this.fmt as Omit<WavFormat, 'dataBytes'>;
    const block = fmt.blockAlign;
    let at = 0;
    let written = 0;
    const capacity = Math.floor((this.partialFill + bytes.length) / block);
    if (capacity === 0) {
      this.partial.set(bytes, this.partialFill);
      this.partialFill += bytes.length;
      return;
    }
    if (this.out.length < capacity) this.out = new Float32Array(capacity);
    const out = this.out;
    if (this.partialFill > 0) {
      const take = block - this.partialFill;
      this.partial.set(bytes.subarray(0, take), this.partialFill);
      out[written++] = mixFrame(this.partial, 0, fmt);
      this.partialFill = 0;
      at = take;
    }
    const whole = Math.floor((bytes.length - at) / block);
    written = decodeFrames(bytes, at, whole, fmt, out, written);
    at += whole * block;
    if (at < bytes.length) {
      this.partial.set(bytes.subarray(at), 0);
      this.partialFill = bytes.length - at;
    }
    this.framesOut += written;
    sink(out.subarray(0, written));
  }
}

const floatView = new DataView(new ArrayBuffer(8));
/** Whether typed-array views read this machine's memory as little-endian, the byte order of a WAV. */
const LITTLE_ENDIAN = new Uint8Array(new Uint16Array([1]).buffer)[0] === 1;

function readChannel(bytes: Uint8Array, at: number, fmt: Omit<WavFormat, 'dataBytes'>): number {
  if (fmt.encoding === 'float') {
    if (fmt.bitsPerSample === 32) {
      floatView.setUint32(0, u32(bytes, at), true);
      return floatView.getFloat32(0, true);
    }
    floatView.setUint32(0, u32(bytes, at), true);
    floatView.setUint32(4, u32(bytes, at + 4), true);
    return floatView.getFloat64(0, true);
  }
  switch (fmt.bitsPerSample) {
    case 8:
      return ((bytes[at] as number) - 128) / 128;
    case 16:
      return ((u16(bytes, at) << 16) >> 16) / 32768;
    case 24:
      return (
        ((((bytes[at] as number) | ((bytes[at + 1] as number) << 8) | ((bytes[at + 2] as number) << 16)) << 8) >> 8) /
        8388608
      );
    default:
      return (u32(bytes, at) | 0) / 2147483648;
  }
}

/**
 * Decodes `frames` whole sample frames from `bytes[at …]` into `out[written …]` and returns the new
 * write index. The common layouts get their own loops (one per file rather than a dispatch per
 * sample, which was most of the parsing time); each computes exactly what {@link mixFrame} does.
 */
function decodeFrames(
  bytes: Uint8Array,
  at: number,
  frames: number,
  fmt: Omit<WavFormat, 'dataBytes'>,
  out: Float32Array,
  written: number,
): number {
  const channels = fmt.channels;
  const end = written + frames;
  const block = fmt.blockAlign;
  if (fmt.encoding === 'pcm' && fmt.bitsPerSample === 16 && channels <= 2) {
    if (channels === 1 && LITTLE_ENDIAN && (bytes.byteOffset + at) % 2 === 0) {
      // Aligned 16-bit mono: one load per sample from an Int16Array view over the same bytes.
      const pcm = new Int16Array(bytes.buffer, bytes.byteOffset + at, frames);
      for (let i = 0; i < frames; i++) out[written + i] = (pcm[i] as number) / 32768;
    } else if (channels === 1) {
      for (let w = written; w < end; w++, at += 2) {
        out[w] = ((((bytes[at] as number) | ((bytes[at + 1] as number) << 8)) << 16) >> 16) / 32768;
      }
    } else {
      for (let w = written; w < end; w++, at += 4) {
        const left = ((((bytes[at] as number) | ((bytes[at + 1] as number) << 8)) << 16) >> 16) / 32768;
        const right = ((((bytes[at + 2] as number) | ((bytes[at + 3] as number) << 8)) << 16) >> 16) / 32768;
        out[w] = (0 + left + right) / 2;
      }
    }
    return end;
  }
  if (fmt.encoding === 'float' && fmt.bitsPerSample === 32 && channels === 1) {
    const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
    for (let w = written; w < end; w++, at += 4) out[w] = view.getFloat32(at, true);
    return end;
  }
  for (let w = written; w < end; w++, at += block) out[w] = mixFrame(bytes, at, fmt);
  return end;
}

function mixFrame(bytes: Uint8Array, at: number, fmt: Omit<WavFormat, 'dataBytes'>): number {
  const channels = fmt.channels;
  if (channels === 1) return readChannel(bytes, at, fmt);
  const step = fmt.bitsPerSample >> 3;
  let sum = 0;
  for (let c = 0; c < channels; c++) sum += readChannel(bytes, at + c * step, fmt);
  return sum / channels;
}

/**
 * Decodes a whole WAV file held in memory, mixed to mono, with the same parser and checks as the streaming
 * path (for tools and tests that have the bytes already; the command itself streams).
 *
 * @param bytes - The complete file.
 * @returns The format and every mono sample (full scale ±1).
 * @throws {@link WavFormatError} when the bytes are not a complete, supported WAV.
 */
export function decodeWavBuffer(bytes: Uint8Array): { format: WavFormat; samples: Float32Array } {
  const parser = new WavParser();
  const blocks: Float32Array[] = [];
  parser.push(bytes, (mono) => void blocks.push(mono.slice()));
  parser.end();
  const samples = new Float32Array(parser.framesDecoded);
  let at = 0;
  for (const block of blocks) {
    samples.set(block, at);
    at += block.length;
  }
  return { format: parser.format as WavFormat, samples };
}
