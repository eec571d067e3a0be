// Seeded WAV fuzzer shared by the test suite (10^4 files) and the CLI bench (10^5 files).
// It builds valid WAVs of every supported encoding, mutates them (bit flips, byte overwrites,
// truncation, insertion, deletion, hostile chunk sizes), feeds each to the parser in random block
// sizes and checks that the parser either decodes or throws its own error, and never hangs.

/** mulberry32: a small, fast, seeded generator of values in [0, 1). */
export function seededRandom(seed) {
  let state = seed >>> 0;
  return () => {
    state = (state + 0x6d2b79f5) >>> 0;
    let t = state;
    t = Math.imul(t ^ (t >>> 15), t | 1);
    t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
}

const ENCODINGS = [
  [1, 8],
  [1, 16],
  [1, 24],
  [1, 32],
  [3, 32],
  [3, 64],
];

/** A valid little WAV with random encoding, channel count, length and optional extra chunks. */
export function randomWav(random) {
  const [tag, bits] = ENCODINGS[Math.floor(random() * ENCODINGS.length)];
  const channels = 1 + Math.floor(random() * 3);
  const frames = Math.floor(random() * 64);
  const extensible = random() < 0.3;
  const bytes = bits / 8;
  const data = new Uint8Array(frames * channels * bytes);
  for (let i = 0; i < data.length; i++) data[i] = Math.floor(random() * 256);
  const fmt = new Uint8Array(extensible ? 40 : 16);
  const view = new DataView(fmt.buffer);
  view.setUint16(0, extensible ? 0xfffe : tag, true);
  view.setUint16(2, channels, true);
  view.setUint32(4, 8000, true);
  view.setUint32(8, 8000 * channels * bytes, true);
  view.setUint16(12, channels * bytes, true);
  view.setUint16(14, bits, true);
  if (extensible) {
    view.setUint16(16, 22, true);
    view.setUint16(18, bits, true);
    view.setUint16(24, tag, true);
    fmt.set([0x00, 0x00, 0x00, 0x00, 0x10, 0x00, 0x80, 0x00, 0x00, 0xaa, 0x00, 0x38, 0x9b, 0x71], 26);
  }
  const chunks = [['fmt ', fmt]];
  if (random() < 0.3) chunks.push(['LIST', new Uint8Array(1 + Math.floor(random() * 9))]);
  chunks.push(['data', data]);
  let size = 12;
  for (const [, body] of chunks) size += 8 + body.length + (body.length & 1);
  const out = new Uint8Array(size);
  const outView = new DataView(out.buffer);
  const ascii = (text, at) => {
    for (let i = 0; i < 4; i++) out[at + i] = text.charCodeAt(i);
  };
  ascii('RIFF', 0);
  outView.setUint32(4, size - 8, true);
  ascii('WAVE', 8);
  let at = 12;
  for (const [id, body] of chunks) {
    ascii(id, at);
    outView.setUint32(at + 4, body.length, true);
    out.set(body, at + 8);
    at += 8 + body.length + (body.length & 1);
  }
  return out;
}

const HOSTILE_SIZES = [0, 1, 15, 16, 0x7fffffff, 0x80000000, 0xfffffff0, 0xffffffff];

/** Applies 1–4 random mutations to a copy of `bytes`. */
export function mutate(bytes, random) {
  let out = bytes.slice();
  const count = 1 + Math.floor(random() * 4);
  for (let m = 0; m < count; m++) {
    const at = Math.floor(random() * Math.max(1, out.length));
    const kind = Math.floor(random() * 6);
    if (kind === 0 && out.length > 0) out[at] ^= 1 << Math.floor(random() * 8);
    else if (kind === 1 && out.length > 0) out[at] = Math.floor(random() * 256);
    else if (kind === 2) out = out.slice(0, at);
    else if (kind === 3) {
      const insert = new Uint8Array(1 + Math.floor(random() * 8)).map(() => Math.floor(random() * 256));
      out = new Uint8Array([...out.subarray(0, at), ...insert, ...out.subarray(at)]);
    } else if (kind === 4) {
      out = new Uint8Array([...out.subarray(0, at), ...out.subarray(at + 1 + Math.floor(random() * 8))]);
    } else if (out.length >= 4) {
      // A hostile 32-bit size at a chunk-size position (RIFF, fmt, LIST/data…) or anywhere.
      const positions = [4, 16, 36, 40, 44, 60, 64, at];
      const position = Math.min(positions[Math.floor(random() * positions.length)], out.length - 4);
      const size = HOSTILE_SIZES[Math.floor(random() * HOSTILE_SIZES.length)];
      new DataView(out.buffer, out.byteOffset).setUint32(position, size, true);
    }
  }
  return out;
}

/**
 * Runs `count` mutated files through a fresh parser each, in random block sizes.
 *
 * @param WavParser - The parser class (from src or dist).
 * @param WavFormatError - Its error class: the only exception allowed.
 * @returns Counts of files decoded and rejected, and samples decoded.
 * @throws The first unexpected exception, with the seed and index that reproduce it.
 */
export function fuzzWavParser(WavParser, WavFormatError, count, seed) {
  const random = seededRandom(seed);
  let accepted = 0;
  let rejected = 0;
  let samples = 0;
  for (let index = 0; index < count; index++) {
    const file = mutate(randomWav(random), random);
    const parser = new WavParser();
    let decoded = 0;
    try {
      let at = 0;
      let pushes = 0;
      while (at < file.length) {
        const size = 1 + Math.floor(random() * 64);
        parser.push(file.subarray(at, at + size), (block) => {
          if (!(block instanceof Float32Array)) throw new Error('sink got a non-Float32Array');
          decoded += block.length;
        });
        at += size;
        if (++pushes > file.length + 1) throw new Error('parser does not advance');
      }
      parser.end();
      if (decoded > file.length) throw new Error(`decoded ${decoded} samples from ${file.length} bytes`);
      accepted++;
      samples += decoded;
    } catch (error) {
      if (!(error instanceof WavFormatError)) {
        const reason = error instanceof Error ? error.message : String(error);
        throw new Error(`fuzz seed ${seed} file ${index} (${file.length} bytes): ${reason}`);
      }
      rejected++;
    }
  }
  return { accepted, rejected, samples };
}
