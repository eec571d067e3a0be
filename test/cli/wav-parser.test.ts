import { describe, expect, it } from 'vitest';
import { WavFormatError, WavParser } from '../../src/cli/wav-parser.js';
import { fuzzWavParser, seededRandom } from '../../bench/wav-fuzz.mjs';
import { buildWav, sine } from '../helpers/wav-builder.js';

/** Parses a whole file in blocks of the given sizes (cycled) and returns the mono samples. */
function parse(
  bytes: Uint8Array,
  blockSizes: number[] = [bytes.length || 1],
): { samples: Float32Array; parser: WavParser } {
  const parser = new WavParser();
  const out: number[] = [];
  let at = 0;
  for (let i = 0; at < bytes.length; i++) {
    const size = blockSizes[i % blockSizes.length] as number;
    parser.push(bytes.subarray(at, at + size), (block) => out.push(...block));
    at += size;
  }
  parser.end();
  return { samples: Float32Array.from(out), parser };
}

function parseError(bytes: Uint8Array): string {
  try {
    parse(bytes);
  } catch (error) {
    expect(error).toBeInstanceOf(WavFormatError);
    return (error as Error).message;
  }
  throw new Error('expected a WavFormatError');
}

const tone = sine(8000, 0.05, 440, 0.5);

describe('WavParser encodings', () => {
  const cases: [string, 'pcm' | 'float', number, number][] = [
    ['8-bit PCM', 'pcm', 8, 1 / 128],
    ['16-bit PCM', 'pcm', 16, 1 / 32768],
    ['24-bit PCM', 'pcm', 24, 1 / 8388608],
    ['32-bit PCM', 'pcm', 32, 1e-7],
    ['32-bit float', 'float', 32, 1e-7],
    ['64-bit float', 'float', 64, 1e-7],
  ];
  for (const [name, encoding, bits, tolerance] of cases) {
    for (const extensible of [false, true]) {
      it(`decodes ${name}${extensible ? ' (WAVE_FORMAT_EXTENSIBLE)' : ''} to within one step`, () => {
        const { samples, parser } = parse(buildWav({ encoding, bits, sampleRate: 8000, channels: [tone], extensible }));
        expect(parser.format).toMatchObject({ encoding, bitsPerSample: bits, channels: 1, sampleRate: 8000 });
        expect(samples).toHaveLength(tone.length);
        for (let i = 0; i < tone.length; i++)
          expect(Math.abs((samples[i] as number) - (tone[i] as number))).toBeLessThanOrEqual(tolerance);
      });
    }
  }

  it('reads full-scale extremes of signed PCM without overflow', () => {
    const bytes = buildWav({ bits: 24, channels: [[-1, 1 - 2 ** -23, 0]] });
    const { samples } = parse(bytes);
    expect(samples[0]).toBe(-1);
    expect(samples[1]).toBeCloseTo(1, 6);
    expect(samples[2]).toBe(0);
  });

  it('averages any number of channels to mono', () => {
    const channels = [
      [1, 0.5, 0],
      [0, 0.5, -1],
      [0.5, -1, 0.25],
      [-0.5, 0, 0.75],
      [0, 0, 0],
      [1, 1, 1],
    ];
    const { samples, parser } = parse(buildWav({ encoding: 'float', bits: 32, channels }));
    expect(parser.format?.channels).toBe(6);
    expect(Array.from(samples)).toEqual([2 / 6, 1 / 6, 1 / 6].map((value) => Math.fround(value)));
  });

  it('accepts any sample rate the header states', () => {
    for (const sampleRate of [3000, 11025, 37800, 96000, 192000]) {
      expect(parse(buildWav({ sampleRate, channels: [[0, 0.5]] })).parser.format?.sampleRate).toBe(sampleRate);
    }
  });

  it('gives the same samples whatever the block sizes, down to one byte', () => {
    const bytes = buildWav({
      bits: 24,
      channels: [tone, tone.map((value) => -value / 2)],
      extraChunks: [['LIST', new Uint8Array(7)]],
    });
    const whole = parse(bytes).samples;
    for (const sizes of [[1], [2, 3], [5, 1, 4096], [7, 11, 13]]) expect(parse(bytes, sizes).samples).toEqual(whole);
  });

  it('decodes 16-bit mono and stereo and 32-bit float mono exactly, on aligned or odd byte offsets', () => {
    const noise = seededRandom(7);
    const left = Array.from({ length: 999 }, () => noise() * 2 - 1);
    const right = left.map((value, i) => (i % 3 === 0 ? -1 : value * 0.3));
    const cases: [Buffer, (data: Buffer, frame: number) => number][] = [
      [buildWav({ bits: 16, channels: [left] }), (data, i) => data.readInt16LE(2 * i) / 32768],
      [
        buildWav({ bits: 16, channels: [left, right] }),
        (data, i) => (data.readInt16LE(4 * i) / 32768 + data.readInt16LE(4 * i + 2) / 32768) / 2,
      ],
      [buildWav({ encoding: 'float', bits: 32, channels: [left] }), (data, i) => data.readFloatLE(4 * i)],
    ];
    for (const [bytes, sample] of cases) {
      const data = bytes.subarray(44);
      const expected = Float32Array.from({ length: left.length }, (_, i) => sample(data, i));
      // Odd block sizes put the data at odd offsets of the blocks and split sample frames between them.
      for (const sizes of [[bytes.length], [1], [3, 5], [4097, 7]])
        expect(parse(bytes, sizes).samples).toEqual(expected);
    }
  });

  it('skips unknown chunks, including odd-sized ones with their pad byte, and stops after data', () => {
    const bytes = buildWav({
      channels: [[0.25, -0.25]],
      extraChunks: [
        ['LIST', new Uint8Array(3)],
        ['fact', new Uint8Array(4)],
      ],
    });
    const trailing = Buffer.concat([bytes, Buffer.from('junkjunk')]);
    expect(Array.from(parse(trailing).samples)).toEqual([0.25, -0.25]);
  });

  it('ignores a partial sample frame at the end of the data chunk', () => {
    const bytes = buildWav({ bits: 16, channels: [[0.5, 0.5]] });
    const withHalfFrame = Buffer.concat([bytes, Buffer.from([1])]);
    withHalfFrame.writeUInt32LE(5, 40);
    expect(parse(withHalfFrame).samples).toHaveLength(2);
  });
});

describe('WavParser errors', () => {
  const valid = buildWav({ channels: [tone] });

  it('rejects an empty file', () => expect(parseError(new Uint8Array(0))).toMatch(/empty file/));
  it('rejects text', () => expect(parseError(Buffer.from('hello, I am not audio\n'))).toMatch(/not a WAV file/));
  it('rejects RIFX and RF64 by name', () => {
    const rifx = Buffer.from(valid);
    rifx.write('RIFX', 0, 'ascii');
    expect(parseError(rifx)).toMatch(/RIFX/);
    const rf64 = Buffer.from(valid);
    rf64.write('RF64', 0, 'ascii');
    expect(parseError(rf64)).toMatch(/RF64/);
  });
  it('rejects a file cut inside the header', () => {
    for (const length of [3, 12, 20, 30, 43]) expect(parseError(valid.subarray(0, length))).toMatch(/truncated WAV/);
  });
  it('rejects a data chunk that claims more bytes than the file has', () => {
    expect(parseError(valid.subarray(0, valid.length - 10))).toMatch(
      /truncated WAV: the data chunk declares \d+ bytes/,
    );
  });
  it('rejects a 4 GB chunk size, in data or in another chunk', () => {
    expect(parseError(buildWav({ channels: [tone], dataSizeOverride: 0xffffffff }))).toMatch(
      /declares 4294967295 bytes/,
    );
    const list = buildWav({ channels: [tone], extraChunks: [['LIST', new Uint8Array(4)]] });
    list.writeUInt32LE(0xfffffff0, 40);
    expect(parseError(list)).toMatch(/chunk "LIST" declares more bytes/);
  });
  it('names unsupported codecs', () => {
    expect(parseError(buildWav({ channels: [tone], formatTag: 2 }))).toMatch(
      /unsupported WAV codec Microsoft ADPCM \(0x0002\)/,
    );
    expect(parseError(buildWav({ channels: [tone], formatTag: 0x55 }))).toMatch(/MP3 \(0x0055\)/);
    expect(parseError(buildWav({ channels: [tone], formatTag: 0x1234 }))).toMatch(/0x1234/);
    expect(parseError(buildWav({ channels: [tone], formatTag: 2, extensible: true }))).toMatch(/ADPCM/);
  });
  it('rejects unsupported sample sizes, zero channels and zero rates', () => {
    const bits12 = buildWav({ channels: [tone] });
    bits12.writeUInt16LE(12, 34);
    bits12.writeUInt16LE(2, 32);
    expect(parse(bits12).parser.format?.bitsPerSample).toBe(16);
    const float16 = buildWav({ encoding: 'float', bits: 32, channels: [tone] });
    float16.writeUInt16LE(2, 32);
    float16.writeUInt16LE(16, 34);
    expect(parseError(float16)).toMatch(/unsupported WAV sample size/);
    const noChannels = buildWav({ channels: [tone] });
    noChannels.writeUInt16LE(0, 22);
    expect(parseError(noChannels)).toMatch(/0 channels/);
    const noRate = buildWav({ channels: [tone] });
    noRate.writeUInt32LE(0, 24);
    expect(parseError(noRate)).toMatch(/sample rate of 0/);
  });
  it('rejects data before fmt, a missing data chunk, and a huge fmt chunk', () => {
    const header = Buffer.from('RIFF\x00\x00\x00\x00WAVEdata\x04\x00\x00\x00abcd', 'latin1');
    expect(parseError(header)).toMatch(/before the fmt chunk/);
    expect(parseError(valid.subarray(0, 36))).toMatch(/ends before the data chunk/);
    const hugeFmt = Buffer.from(valid);
    hugeFmt.writeUInt32LE(100000, 16);
    expect(parseError(hugeFmt)).toMatch(/fmt chunk declares 100000 bytes/);
  });
  it('passes NaN and Infinity float samples through for the caller to reject', () => {
    const { samples } = parse(
      buildWav({ encoding: 'float', bits: 32, channels: [[0, Number.NaN, Number.POSITIVE_INFINITY]] }),
    );
    expect(Number.isNaN(samples[1])).toBe(true);
    expect(samples[2]).toBe(Number.POSITIVE_INFINITY);
  });
});

describe('WavParser fuzz', () => {
  it('decodes or rejects 10^4 mutated files with its own error, never another exception or a hang', () => {
    const result = fuzzWavParser(WavParser, WavFormatError, 10_000, 20261214);
    expect(result.accepted + result.rejected).toBe(10_000);
    // Both outcomes occur: the mutator neither only breaks files nor leaves them all intact.
    expect(result.accepted).toBeGreaterThan(500);
    expect(result.rejected).toBeGreaterThan(500);
  });

  it('keeps its state small whatever the block sizes (no growth with file length)', () => {
    const random = seededRandom(7);
    const long = new Float64Array(200_000).map(() => random() - 0.5);
    const bytes = buildWav({ bits: 16, channels: [long] });
    const parser = new WavParser();
    let largestBlock = 0;
    for (let at = 0; at < bytes.length; at += 4096) {
      parser.push(bytes.subarray(at, at + 4096), (block) => (largestBlock = Math.max(largestBlock, block.length)));
    }
    parser.end();
    expect(parser.framesDecoded).toBe(long.length);
    expect(largestBlock).toBeLessThanOrEqual(2049);
  });
});
