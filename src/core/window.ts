/**
 * The Blackman window of the Web Audio API's AnalyserNode.
 *
 * w[n] = a0 − a1·cos(2πn/N) + a2·cos(4πn/N), with a0 = (1 − α)/2, a1 = 1/2, a2 = α/2
 * and N = the window length (the spec divides by N, not N − 1: the window is periodic).
 *
 * @param length - Window length N in samples (the analyser's fftSize).
 * @param alpha - Blackman α; default 0.16, the value the Web Audio spec fixes.
 * @returns The window, one coefficient per sample.
 */
export function blackmanWindow(length: number, alpha = 0.16): Float64Array {
  const a0 = 0.5 * (1 - alpha);
  const a1 = 0.5;
  const a2 = 0.5 * alpha;
  const window = new Float64Array(length);
  for (let n = 0; n < length; n++) {
    const phase = (2 * Math.PI * n) / length;
    window[n] = a0 - a1 * Math.cos(phase) + a2 * Math.cos(2 * phase);
  }
  return window;
}

/**
 * @internal Multiplies the most recent samples of a circular buffer by a window, oldest first, and writes the
 * product to `out[0 … window.length)`. A non-finite sample (NaN, ±Infinity) is read as silence.
 *
 * @param ring - Circular buffer of exactly `window.length` samples (linear, full scale ±1).
 * @param start - Index in `ring` of the oldest sample.
 * @param window - Window coefficients, one per sample.
 * @param out - Output, at least `window.length` long; entries past it are left as they are (zero padding).
 */
export function windowRing(ring: ArrayLike<number>, start: number, window: Float64Array, out: Float64Array): void {
  const length = window.length;
  const head = length - start;
  // x − x is 0 only for finite x.
  for (let i = 0; i < head; i++) {
    const x = ring[start + i] as number;
    out[i] = x - x === 0 ? x * (window[i] as number) : 0;
  }
  for (let i = head; i < length; i++) {
    const x = ring[i - head] as number;
    out[i] = x - x === 0 ? x * (window[i] as number) : 0;
  }
}
