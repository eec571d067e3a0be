/**
 * A streaming sample-rate converter: windowed-sinc (Kaiser) polyphase interpolation with exact rational stepping.
 * It turns a chunked stream at one rate (a TTS service's 16, 22.05 or 24 kHz) into the AudioContext's rate on the
 * audio thread, one output sample at a time, reading its input from a ring it does not own, so it allocates nothing
 * after construction. {@link resamplePcm} runs the same code over a whole buffer: what the live player computes can
 * be reproduced offline exactly.
 *
 * Why windowed sinc and not linear interpolation: upsampling 24 kHz speech to 48 kHz by straight lines leaves
 * images of the voice above 12 kHz at -20 to -30 dB, a hiss one hears on headphones; 16 zero crossings each side
 * with a Kaiser window (β = 7) keep them near -70 dB at 32 multiply-adds per output sample.
 */
import { LipSyncError } from './errors.js';

/** Zero crossings of the sinc on each side of the interpolation point (at the lower of the two rates). */
const ZERO_CROSSINGS = 16;
/** Kaiser window β: about 70 dB of stop-band attenuation. */
const KAISER_BETA = 7;
/** Cut-off as a fraction of the lower rate's Nyquist frequency: the transition band ends near Nyquist. */
const CUTOFF = 0.9;
/** Most phases tabulated; rates whose ratio needs more are interpolated at the nearest of this many phases. */
const MAX_PHASES = 2048;

function besselI0(x: number): number {
  let sum = 1;
  let term = 1;
  const half = x / 2;
  for (let k = 1; k < 50; k++) {
    term *= (half / k) * (half / k);
    sum += term;
    if (term < sum * 1e-17) break;
  }
  return sum;
}

function greatestCommonDivisor(a: number, b: number): number {
  while (b) [a, b] = [b, a % b];
  return a;
}

/**
 * Converts a stream from `inputRate` to `outputRate`, one output frame at a time. The caller keeps the input in a
 * ring and tells {@link PolyphaseResampler.sample} where it is; input before the stream's first sample and after
 * its last (once known) reads as zero. With equal rates it is an exact copy.
 */
export class PolyphaseResampler {
  /** Input rate in Hz. */
  readonly inputRate: number;
  /** Output rate in Hz. */
  readonly outputRate: number;
  /** Input samples before the interpolation point that an output sample reads (history the ring must keep). */
  readonly lag: number;
  /** Input samples after the interpolation point that an output sample reads (look-ahead it must wait for). */
  readonly lead: number;
  private readonly taps: number;
  private readonly phases: number;
  private readonly exact: boolean;
  private readonly table: Float64Array;
  /** Index, in input samples from the stream's start, of the input sample at or before the next output sample. */
  private position = 0;
  /** (output index × inputRate) mod outputRate: the fractional part of the position, in units of 1/outputRate. */
  private remainder = 0;

  /**
   * @param inputRate - Rate of the input in Hz, an integer 3000 … 768000.
   * @param outputRate - Rate of the output in Hz, an integer 3000 … 768000.
   * @throws {@link LipSyncError} `invalid-option` for a rate that is not such an integer.
   */
  constructor(inputRate: number, outputRate: number) {
    for (const [name, rate] of [
      ['input rate', inputRate],
      ['output rate', outputRate],
    ] as const) {
      if (!Number.isInteger(rate) || rate < 3000 || rate > 768000) {
        throw new LipSyncError(`the ${name} must be an integer number of Hz in [3000, 768000] (got ${String(rate)})`);
      }
    }
    this.inputRate = inputRate;
    this.outputRate = outputRate;
    if (inputRate === outputRate) {
      this.lag = 0;
      this.lead = 0;
      this.taps = 1;
      this.phases = 1;
      this.exact = true;
      this.table = new Float64Array([1]);
      return;
    }
    // Downsampling lowers the cut-off below the input's Nyquist frequency, so the kernel spans more input samples.
    const scale = Math.min(1, outputRate / inputRate);
    const half = Math.ceil(ZERO_CROSSINGS / scale);
    this.lag = half - 1;
    this.lead = half;
    this.taps = 2 * half;
    const distinct = outputRate / greatestCommonDivisor(inputRate, outputRate);
    this.exact = distinct <= MAX_PHASES;
    this.phases = this.exact ? distinct : MAX_PHASES;
    this.table = new Float64Array(this.phases * this.taps);
    const cutoff = CUTOFF * scale;
    const window0 = besselI0(KAISER_BETA);
    for (let phase = 0; phase < this.phases; phase++) {
      const fraction = phase / this.phases;
      let sum = 0;
      for (let k = 0; k < this.taps; k++) {
        const x = k - this.lag - fraction;
        const argument = Math.PI * cutoff * x;
        const sinc = x === 0 ? 1 : Math.sin(argument) / argument;
        const edge = x / (half + 1);
        const window = besselI0(KAISER_BETA * Math.sqrt(Math.max(0, 1 - edge * edge))) / window0;
        const value = cutoff * sinc * window;
        this.table[phase * this.taps + k] = value;
        sum += value;
      }
      // Each phase sums to 1: a constant input stays exactly constant, whatever the phase.
      for (let k = 0; k < this.taps; k++)
        this.table[phase * this.taps + k] = (this.table[phase * this.taps + k] as number) / sum;
    }
  }

  /**
   * Input samples from the stream's start that must be known before the next output sample can be computed
   * (exclusive bound): the interpolation point plus the look-ahead.
   */
  get inputNeeded(): number {
    return this.position + this.lead + 1;
  }

  /** Index, in input samples from the stream's start, of the input sample at or before the next output sample. */
  get inputPosition(): number {
    return this.position;
  }

  /** Input samples from the stream's start that no later output reads any more: the ring may overwrite them. */
  get inputReleased(): number {
    return Math.max(0, this.position - this.lag);
  }

  /** Whether every output sample of a stream of `inputFrames` samples has been produced. */
  finished(inputFrames: number): boolean {
    return this.position >= inputFrames;
  }

  /** Starts a new stream: the next output is the first of a stream whose first input sample is index 0. */
  reset(): void {
    this.position = 0;
    this.remainder = 0;
  }

  /**
   * The next output sample of one channel (call it for each channel, then {@link PolyphaseResampler.advance}).
   *
   * @param ring - Interleaved input frames; input sample `j` of the stream is frame `(origin + j) % ringFrames`.
   * @param ringFrames - Frames the ring holds.
   * @param channels - Channels per frame in the ring.
   * @param channel - The channel to compute.
   * @param origin - Ring frame counter (absolute, not wrapped) of the stream's first input sample.
   * @param inputFrames - Input samples known to exist; those at or past it read as zero (the stream's end).
   */
  sample(
    ring: Float32Array,
    ringFrames: number,
    channels: number,
    channel: number,
    origin: number,
    inputFrames: number,
  ): number {
    let phase: number;
    let first = this.position - this.lag;
    if (this.exact) {
      phase = (this.remainder * this.phases) / this.outputRate;
    } else {
      phase = Math.floor((this.remainder * this.phases) / this.outputRate + 0.5);
      if (phase === this.phases) {
        phase = 0;
        first++;
      }
    }
    const table = this.table;
    const base = phase * this.taps;
    let sum = 0;
    for (let k = 0; k < this.taps; k++) {
      const j = first + k;
      if (j < 0 || j >= inputFrames) continue;
      sum += (table[base + k] as number) * (ring[((origin + j) % ringFrames) * channels + channel] as number);
    }
    return sum;
  }

  /** Moves to the next output sample. */
  advance(): void {
    const step = this.remainder + this.inputRate;
    this.position += Math.floor(step / this.outputRate);
    this.remainder = step % this.outputRate;
  }
}

/**
 * Resamples a whole interleaved buffer with {@link PolyphaseResampler}, exactly as the live stream player does:
 * `ceil(frames × outputRate / inputRate)` output frames, the input padded with zeros on both sides.
 *
 * @param input - Interleaved samples, `channels` per frame.
 * @param channels - Channels per frame; default 1.
 * @param inputRate - Rate of `input` in Hz.
 * @param outputRate - Wanted rate in Hz.
 * @returns The interleaved output at `outputRate` (a copy when the rates are equal).
 */
export function resamplePcm(input: Float32Array, inputRate: number, outputRate: number, channels = 1): Float32Array {
  const frames = Math.floor(input.length / channels);
  const resampler = new PolyphaseResampler(inputRate, outputRate);
  const out = new Float32Array(Math.ceil((frames * outputRate) / inputRate) * channels);
  for (let n = 0; !resampler.finished(frames); n++) {
    for (let c = 0; c < channels; c++)
      out[n * channels + c] = resampler.sample(input, frames || 1, channels, c, 0, frames);
    resampler.advance();
  }
  return out;
}
