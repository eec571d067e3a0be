/**
 * A seeded uniform generator of values in [0, 1) (mulberry32): small, fast, and the same sequence for the same seed
 * on every platform, for the head's idle motion and the evaluation's generated noise and rooms.
 *
 * @param seed - Any integer (taken modulo 2³²).
 * @returns A function that returns the next value on each call.
 */
export function seededRandom(seed: number): () => number {
  let state = seed >>> 0;
  return () => {
    state = (state + 0x6d2b79f5) >>> 0;
    let t = state;
    t = Math.imul(t ^ (t >>> 15), t | 1);
    t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
}
