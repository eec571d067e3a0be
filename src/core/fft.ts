import FFT from 'fft.js';

/**
 * Magnitudes of the real FFT of a block of samples, |X[k]| for k = 0 … N/2 − 1,
 * computed with fft.js (a radix-4 FFT) into preallocated storage.
 */
export class RealFft {
  /** Transform length N in samples (a power of two ≥ 4). */
  readonly size: number;
  private readonly fft: FFT;
  private readonly complexOut: Float64Array;

  /** @param size - Transform length N in samples, a power of two ≥ 4. */
  constructor(size: number) {
    this.size = size;
    this.fft = new FFT(size);
    this.complexOut = new Float64Array(2 * size);
  }

  /**
   * Writes |X[k]| (unscaled) for the N/2 bins below Nyquist.
   *
   * @param input - N real samples.
   * @param magnitudes - Output, at least N/2 long.
   */
  magnitudes(input: Float64Array, magnitudes: Float64Array): void {
    this.fft.realTransform(this.complexOut, input);
    const out = this.complexOut;
    const bins = this.size >> 1;
    for (let k = 0; k < bins; k++) {
      const re = out[2 * k] as number;
      const im = out[2 * k + 1] as number;
      magnitudes[k] = Math.sqrt(re * re + im * im);
    }
  }
}
