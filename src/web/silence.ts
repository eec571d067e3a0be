/**
 * Watches blocks of samples for a run of exact zeros: what a muted microphone, a cross-origin media element without
 * CORS or an unconnected input delivers, as opposed to a quiet room, which is never exactly zero. Used on the audio
 * thread by the worklet and on the main thread by the analyser backend, so both judge silence the same way.
 * Allocates nothing.
 */
export class ZeroRunDetector {
  private zeroRun = 0;
  private silent = false;

  /** @param limitSamples - Exact zeros in a row after which the input counts as silent; 0 disables the detector. */
  constructor(private readonly limitSamples: number) {}

  /**
   * Takes the next block.
   *
   * @param block - Samples, any length.
   * @param advancedSamples - How far the input moved since the previous block, in samples; default the block's
   *   length (contiguous blocks). A reader that samples a window now and then passes the time between reads.
   * @returns `true` when the input has just become silent, `false` when sound has just returned, else `null`.
   */
  push(block: ArrayLike<number>, advancedSamples: number = block.length): boolean | null {
    if (this.limitSamples <= 0) return null;
    let zero = true;
    for (let i = 0; i < block.length; i++) {
      if (block[i] !== 0) {
        zero = false;
        break;
      }
    }
    if (!zero) {
      this.zeroRun = 0;
      if (!this.silent) return null;
      this.silent = false;
      return false;
    }
    this.zeroRun += advancedSamples;
    if (this.silent || this.zeroRun < this.limitSamples) return null;
    this.silent = true;
    return true;
  }

  /** Forgets the zeros counted so far: silence is judged afresh from the next block. */
  restart(): void {
    this.zeroRun = 0;
    this.silent = false;
  }
}
