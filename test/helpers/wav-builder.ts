/** Options of {@link buildWav}. */
export interface WavSpec {
  /** Sample encoding; default `pcm`. */
  encoding?: 'pcm' | 'float';
  /** Bits per sample: 8, 16, 24, 32 (pcm) or 32, 64 (float); default 16. */
  bits?: number;
  /** Sample rate in Hz; default 16000. */
  sampleRate?: number;
  /** Interleaving: `channels[c][i]` is sample i of channel c, full scale ±1. */
  channels: ArrayLike<number>[];
  /** Write WAVE_FORMAT_EXTENSIBLE instead of the plain tag; default false. */
  extensible?: boolean;
  /** Format tag to write instead of the real one (for unsupported-codec cases). */
  formatTag?: number;
  /** Chunks written between `fmt ` and `data`, e.g. `[['LIST', bytes]]`. */
  extraChunks?: [string, Uint8Array][];
  /** Size written in the data chunk header instead of the real one. */
  dataSizeOverride?: number;
}

/** Builds a WAV file in memory, in any encoding the CLI reads (and some it rejects). */
export function buildWav(spec: WavSpec): Buffer {
  const encoding = spec.encoding ?? 'pcm';
  const bits = spec.bits ?? 16;
  const sampleRate = spec.sampleRate ?? 16000;
  const channelCount = spec.channels.length;
  const frames = spec.channels[0]?.length ?? 0;
  const bytes = bits / 8;
  const data = Buffer.alloc(frames * channelCount * bytes);
  let at = 0;
  for (let i = 0; i < frames; i++) {
    for (let c = 0; c < channelCount; c++) {
      const value = (spec.channels[c] as ArrayLike<number>)[i] as number;
      if (encoding === 'float') {
        if (bits === 32) data.writeFloatLE(value, at);
        else data.writeDoubleLE(value, at);
      } else {
        const clipped = Math.max(-1, Math.min(1, value));
        if (bits === 8) data.writeUInt8(Math.max(0, Math.min(255, Math.round(clipped * 128 + 128))), at);
        else {
          const max = 2 ** (bits - 1);
          data.writeIntLE(Math.max(-max, Math.min(max - 1, Math.round(clipped * max))), at, bytes);
        }
      }
      at += bytes;
    }
  }
  const tag = spec.formatTag ?? (encoding === 'pcm' ? 1 : 3);
  const fmt = Buffer.alloc(spec.extensible ? 40 : 16);
  fmt.writeUInt16LE(spec.extensible ? 0xfffe : tag, 0);
  fmt.writeUInt16LE(channelCount, 2);
  fmt.writeUInt32LE(sampleRate, 4);
  fmt.writeUInt32LE(sampleRate * channelCount * bytes, 8);
  fmt.writeUInt16LE(channelCount * bytes, 12);
  fmt.writeUInt16LE(bits, 14);
  if (spec.extensible) {
    fmt.writeUInt16LE(22, 16);
    fmt.writeUInt16LE(bits, 18);
    fmt.writeUInt32LE(channelCount === 2 ? 3 : 0, 20);
    fmt.writeUInt16LE(tag, 24);
    Buffer.from([0x00, 0x00, 0x00, 0x00, 0x10, 0x00, 0x80, 0x00, 0x00, 0xaa, 0x00, 0x38, 0x9b, 0x71]).copy(fmt, 26);
  }
  const chunk = (id: string, body: Uint8Array, size = body.length): Buffer => {
    const header = Buffer.alloc(8);
    header.write(id, 0, 'ascii');
    header.writeUInt32LE(size >>> 0, 4);
    return Buffer.concat([header, body, body.length % 2 === 1 && id !== 'data' ? Buffer.alloc(1) : Buffer.alloc(0)]);
  };
  const parts = [
    chunk('fmt ', fmt),
    ...(spec.extraChunks ?? []).map(([id, body]) => chunk(id, body)),
    chunk('data', data, spec.dataSizeOverride ?? data.length),
  ];
  const body = Buffer.concat(parts);
  const header = Buffer.alloc(12);
  header.write('RIFF', 0, 'ascii');
  header.writeUInt32LE(4 + body.length, 4);
  header.write('WAVE', 8, 'ascii');
  return Buffer.concat([header, body]);
}

/** A sine of `seconds` at `frequency` Hz and amplitude `amplitude`. */
export function sine(sampleRate: number, seconds: number, frequency: number, amplitude = 0.5): Float64Array {
  const out = new Float64Array(Math.round(sampleRate * seconds));
  for (let i = 0; i < out.length; i++) out[i] = amplitude * Math.sin((2 * Math.PI * frequency * i) / sampleRate);
  return out;
}
