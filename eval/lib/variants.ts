import FFT from 'fft.js';
import type { PhoneInterval } from './score.js';

/** Zero crossings of the windowed-sinc kernel on each side of its centre. */
export const RESAMPLER_ZERO_CROSSINGS = 24;
/** Pass band of the resampler as a share of the lower Nyquist frequency. */
export const RESAMPLER_PASSBAND = 0.95;
const KERNEL_STEPS = 512;

/**
 * Band-limited resampling by a Blackman-windowed sinc (24 zero crossings, cut-off at 0.95 of the
 * lower of the two Nyquist frequencies). Deterministic; the output keeps the input's duration.
 *
 * @param samples - Input samples.
 * @param fromRate - Input rate in Hz.
 * @param toRate - Output rate in Hz.
 */
export function resample(samples: Float32Array, fromRate: number, toRate: number): Float32Array {
  if (fromRate === toRate) return samples.slice();
  const outLength = Math.round((samples.length * toRate) / fromRate);
  const out = new Float32Array(outLength);
  const cutoff = (RESAMPLER_PASSBAND * Math.min(fromRate, toRate)) / 2 / fromRate; // cycles per input sample
  const halfWidth = RESAMPLER_ZERO_CROSSINGS / (2 * cutoff); // kernel half-width in input samples
  // The kernel tabulated at 1/KERNEL_STEPS of an input sample and read with linear interpolation.
  const tableLength = Math.ceil(halfWidth * KERNEL_STEPS) + 2;
  const table = new Float64Array(tableLength);
  for (let i = 0; i < tableLength; i++) {
    const x = i / KERNEL_STEPS;
    const sinc = x === 0 ? 2 * cutoff : Math.sin(2 * Math.PI * cutoff * x) / (Math.PI * x);
    const phase = Math.min(1, (x + halfWidth) / (2 * halfWidth));
    table[i] = sinc * (0.42 - 0.5 * Math.cos(2 * Math.PI * phase) + 0.08 * Math.cos(4 * Math.PI * phase));
  }
  for (let i = 0; i < outLength; i++) {
    const centre = (i * fromRate) / toRate;
    const first = Math.max(0, Math.ceil(centre - halfWidth));
    const last = Math.min(samples.length - 1, Math.floor(centre + halfWidth));
    let sum = 0;
    for (let j = first; j <= last; j++) {
      const position = Math.abs(j - centre) * KERNEL_STEPS;
      const index = Math.floor(position);
      const fraction = position - index;
      const weight = (table[index] as number) * (1 - fraction) + (table[index + 1] as number) * fraction;
      sum += (samples[j] as number) * weight;
    }
    out[i] = sum;
  }
  return out;
}

/** A seeded uniform generator in [0, 1) (mulberry32): the same seed gives the same noise everywhere. */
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

/** Gaussian white noise of unit variance (Box–Muller on {@link seededRandom}). */
export function whiteNoise(length: number, seed: number): Float32Array {
  const random = seededRandom(seed);
  const out = new Float32Array(length);
  for (let i = 0; i < length; i += 2) {
    const radius = Math.sqrt(-2 * Math.log(1 - random()));
    const angle = 2 * Math.PI * random();
    out[i] = radius * Math.cos(angle);
    if (i + 1 < length) out[i + 1] = radius * Math.sin(angle);
  }
  return out;
}

/** Mean power of the samples inside the non-silence phone intervals. */
export function speechPower(samples: Float32Array, sampleRate: number, labels: readonly PhoneInterval[]): number {
  let sum = 0;
  let count = 0;
  for (const phone of labels) {
    if (phone.viseme === 'sil') continue;
    const end = Math.min(samples.length, Math.round(phone.end * sampleRate));
    for (let i = Math.round(phone.start * sampleRate); i < end; i++) {
      sum += (samples[i] as number) ** 2;
      count++;
    }
  }
  return count ? sum / count : 0;
}

const SPECTRUM_FRAME = 512;

/**
 * Noise with the long-term average spectrum of the speech: white noise filtered in the frequency
 * domain by the square root of the mean power spectrum of 512-sample Hann frames of the speech.
 * Unit variance.
 */
export function speechShapedNoise(
  samples: Float32Array,
  sampleRate: number,
  labels: readonly PhoneInterval[],
  seed: number,
): Float32Array {
  const frameFft = new FFT(SPECTRUM_FRAME);
  const spectrum = frameFft.createComplexArray() as number[];
  const frame = new Float64Array(SPECTRUM_FRAME);
  const power = new Float64Array(SPECTRUM_FRAME / 2 + 1);
  for (const phone of labels) {
    if (phone.viseme === 'sil') continue;
    const end = Math.round(phone.end * sampleRate);
    for (
      let start = Math.round(phone.start * sampleRate);
      start + SPECTRUM_FRAME <= Math.min(end, samples.length);
      start += SPECTRUM_FRAME / 2
    ) {
      for (let i = 0; i < SPECTRUM_FRAME; i++) {
        frame[i] = (samples[start + i] as number) * (0.5 - 0.5 * Math.cos((2 * Math.PI * i) / SPECTRUM_FRAME));
      }
      frameFft.realTransform(spectrum, frame);
      for (let k = 0; k <= SPECTRUM_FRAME / 2; k++)
        power[k] = (power[k] as number) + (spectrum[2 * k] as number) ** 2 + (spectrum[2 * k + 1] as number) ** 2;
    }
  }
  let size = 4;
  while (size < samples.length) size *= 2;
  const noise = new Float64Array(size);
  noise.set(whiteNoise(samples.length, seed));
  const fft = new FFT(size);
  const bins = fft.createComplexArray() as number[];
  fft.realTransform(bins, noise);
  fft.completeSpectrum(bins);
  for (let k = 0; k < size; k++) {
    const frequency = Math.min(k, size - k) / size; // cycles per sample, 0 … 0.5
    const position = frequency * SPECTRUM_FRAME;
    const low = Math.min(Math.floor(position), SPECTRUM_FRAME / 2);
    const high = Math.min(low + 1, SPECTRUM_FRAME / 2);
    const fraction = position - low;
    const gain = Math.sqrt((power[low] as number) * (1 - fraction) + (power[high] as number) * fraction);
    bins[2 * k] = (bins[2 * k] as number) * gain;
    bins[2 * k + 1] = (bins[2 * k + 1] as number) * gain;
  }
  const shaped = fft.createComplexArray() as number[];
  fft.inverseTransform(shaped, bins);
  const out = new Float32Array(samples.length);
  let sum = 0;
  for (let i = 0; i < out.length; i++) {
    out[i] = shaped[2 * i] as number;
    sum += (out[i] as number) ** 2;
  }
  const scale = sum > 0 ? 1 / Math.sqrt(sum / out.length) : 0;
  for (let i = 0; i < out.length; i++) out[i] = (out[i] as number) * scale;
  return out;
}

/** Adds unit-variance noise scaled to `snrDb` below the speech power of `samples`. */
export function addNoise(samples: Float32Array, noise: Float32Array, speech: number, snrDb: number): Float32Array {
  const gain = Math.sqrt(speech / 10 ** (snrDb / 10));
  const out = new Float32Array(samples.length);
  for (let i = 0; i < out.length; i++) out[i] = (samples[i] as number) + gain * (noise[i] as number);
  return out;
}

/** A stable 32-bit seed from an item id and a variant name (FNV-1a), so every run adds the same noise. */
export function seedFor(text: string): number {
  let hash = 0x811c9dc5;
  for (let i = 0; i < text.length; i++) hash = Math.imul(hash ^ text.charCodeAt(i), 0x01000193);
  return hash >>> 0;
}
