import FFT from 'fft.js';

/**
 * Magnitudes of the real FFT of a block of samples, |X[k]| for k = 0 … N/2 − 1.
 *
 * The N real samples are read as N/2 complex values z[n] = x[2n] + i·x[2n+1], transformed
 * with fft.js's radix-4 complex FFT of size N/2, and split into the spectrum of x:
 * X[k] = E[k] + e^(−2πik/N)·O[k], with E[k] = (Z[k] + Z*[N/2−k])/2 and
 * O[k] = (Z[k] − Z*[N/2−k])/(2i). This halves the transform and lets the caller stop at
 * the highest bin it needs.
 */
export class RealFft {
  /** Transform length N in samples (a power of two ≥ 4). */
  readonly size: number;
  private readonly half: FFT;
  private readonly packedOut: Float64Array;
  private readonly cos: Float64Array;
  private readonly sin: Float64Array;

  /** @param size - Transform length N in samples, a power of two ≥ 4. */
  constructor(size: number) {
    this.size = size;
    const half = size >> 1;
    this.half = new FFT(half);
    this.packedOut = new Float64Array(size);
    this.cos = new Float64Array(half);
    this.sin = new Float64Array(half);
    for (let k = 0; k < half; k++) {
      this.cos[k] = Math.cos((2 * Math.PI * k) / size);
      this.sin[k] = Math.sin((2 * Math.PI * k) / size);
    }
  }

  /**
   * Writes |X[k]| (unscaled) for the lowest `bins` bins.
   *
   * @param input - N real samples.
   * @param magnitudes - Output, at least `bins` long.
   * @param bins - Number of bins to write, from bin 0, at most N/2; default N/2.
   */
  magnitudes(input: Float64Array, magnitudes: Float64Array, bins = this.size >> 1): void {
    const count = this.power(input, magnitudes, bins);
    for (let k = 0; k < count; k++) magnitudes[k] = Math.sqrt(magnitudes[k] as number);
  }

  /**
   * Writes |X[k]|² (unscaled) for the lowest `bins` bins, for callers that need power and not magnitude.
   *
   * @param input - N real samples.
   * @param power - Output, at least `bins` long.
   * @param bins - Number of bins to write, from bin 0, at most N/2; default N/2.
   * @param scale - Factor applied to each |X[k]|² as it is written, dimensionless; default 1 (none). It saves
   *   the caller a second pass over the bins and gives the same values as multiplying afterwards.
   * @returns The number of bins written.
   */
  power(input: Float64Array, power: Float64Array, bins = this.size >> 1, scale = 1): number {
    const half = this.size >> 1;
    const z = this.packedOut;
    this.half.transform(z, input);
    const cos = this.cos;
    const sin = this.sin;
    const count = Math.min(bins, half);
    for (let k = 0; k < count; k++) {
      const mirror = k === 0 ? 0 : half - k;
      const zr = z[2 * k] as number;
      const zi = z[2 * k + 1] as number;
      const cr = z[2 * mirror] as number;
      const ci = -(z[2 * mirror + 1] as number);
      const evenRe = 0.5 * (zr + cr);
      const evenIm = 0.5 * (zi + ci);
      const oddRe = 0.5 * (zi - ci);
      const oddIm = -0.5 * (zr - cr);
      const wr = cos[k] as number;
      const wi = -(sin[k] as number);
      const re = evenRe + wr * oddRe - wi * oddIm;
      const im = evenIm + wr * oddIm + wi * oddRe;
      power[k] = (re * re + im * im) * scale;
    }
    return count;
  }
}
