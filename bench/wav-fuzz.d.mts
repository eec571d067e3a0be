/** Types of bench/wav-fuzz.mjs for the TypeScript tests. */
export function seededRandom(seed: number): () => number;
export function randomWav(random: () => number): Uint8Array;
export function mutate(bytes: Uint8Array, random: () => number): Uint8Array;
export function fuzzWavParser(
  WavParser: new () => {
    push(bytes: Uint8Array, sink: (samples: Float32Array) => void): void;
    end(): void;
  },
  WavFormatError: new (message: string) => Error,
  count: number,
  seed: number,
): { accepted: number; rejected: number; samples: number };
