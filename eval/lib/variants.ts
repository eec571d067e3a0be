import FFT from 'fft.js';
import type { PhoneInterval } from './score.js';
import { seededRandom } from '../../src/core/random.js';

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

/** Biquad coefficients, normalised (a0 = 1): y[n] = b0·x[n] + b1·x[n−1] + b2·x[n−2] − a1·y[n−1] − a2·y[n−2]. */
export interface Biquad {
  readonly b0: number;
  readonly b1: number;
  readonly b2: number;
  readonly a1: number;
  readonly a2: number;
}

function normalised(b0: number, b1: number, b2: number, a0: number, a1: number, a2: number): Biquad {
  return { b0: b0 / a0, b1: b1 / a0, b2: b2 / a0, a1: a1 / a0, a2: a2 / a0 };
}

/** Second-order high-pass (R. Bristow-Johnson's cookbook), cut-off `hz`, quality `q` (1/√2: Butterworth). */
export function highPass(hz: number, sampleRate: number, q = Math.SQRT1_2): Biquad {
  const w = (2 * Math.PI * hz) / sampleRate;
  const alpha = Math.sin(w) / (2 * q);
  const c = Math.cos(w);
  return normalised((1 + c) / 2, -(1 + c), (1 + c) / 2, 1 + alpha, -2 * c, 1 - alpha);
}

/** Second-order low-pass (cookbook), cut-off `hz`, quality `q` (1/√2: Butterworth). */
export function lowPass(hz: number, sampleRate: number, q = Math.SQRT1_2): Biquad {
  const w = (2 * Math.PI * hz) / sampleRate;
  const alpha = Math.sin(w) / (2 * q);
  const c = Math.cos(w);
  return normalised((1 - c) / 2, 1 - c, (1 - c) / 2, 1 + alpha, -2 * c, 1 - alpha);
}

/** High shelf (cookbook, shelf slope S = 1): `gainDb` above `hz`, 0 dB well below, half the gain at `hz`. */
export function highShelf(hz: number, sampleRate: number, gainDb: number): Biquad {
  const a = 10 ** (gainDb / 40);
  const w = (2 * Math.PI * hz) / sampleRate;
  const c = Math.cos(w);
  const alpha = (Math.sin(w) / 2) * Math.SQRT2; // S = 1
  const root = 2 * Math.sqrt(a) * alpha;
  return normalised(
    a * (a + 1 + (a - 1) * c + root),
    -2 * a * (a - 1 + (a + 1) * c),
    a * (a + 1 + (a - 1) * c - root),
    a + 1 - (a - 1) * c + root,
    2 * (a - 1 - (a + 1) * c),
    a + 1 - (a - 1) * c - root,
  );
}

/** Magnitude response of a cascade of biquads at `hz`, in dB. */
export function responseDb(filters: readonly Biquad[], hz: number, sampleRate: number): number {
  const w = (2 * Math.PI * hz) / sampleRate;
  let db = 0;
  for (const f of filters) {
    // H(e^{jw}) = (b0 + b1 e^{-jw} + b2 e^{-2jw}) / (1 + a1 e^{-jw} + a2 e^{-2jw})
    const nr = f.b0 + f.b1 * Math.cos(w) + f.b2 * Math.cos(2 * w);
    const ni = -f.b1 * Math.sin(w) - f.b2 * Math.sin(2 * w);
    const dr = 1 + f.a1 * Math.cos(w) + f.a2 * Math.cos(2 * w);
    const di = -f.a1 * Math.sin(w) - f.a2 * Math.sin(2 * w);
    db += 10 * Math.log10((nr * nr + ni * ni) / (dr * dr + di * di));
  }
  return db;
}

/** Runs the samples through a cascade of biquads (state in float64, zero initial state). */
export function filterCascade(samples: Float32Array, filters: readonly Biquad[]): Float32Array {
  let current = Float64Array.from(samples);
  for (const f of filters) {
    const out = new Float64Array(current.length);
    let x1 = 0;
    let x2 = 0;
    let y1 = 0;
    let y2 = 0;
    for (let n = 0; n < current.length; n++) {
      const x = current[n] as number;
      const y = f.b0 * x + f.b1 * x1 + f.b2 * x2 - f.a1 * y1 - f.a2 * y2;
      x2 = x1;
      x1 = x;
      y2 = y1;
      y1 = y;
      out[n] = y;
    }
    current = out;
  }
  return Float32Array.from(current);
}

/**
 * The laptop-microphone response of the `laptop` variant: a 200 Hz second-order Butterworth high-pass (small
 * capsule, no bass), a 7 kHz second-order Butterworth low-pass (the built-in microphone path's band limit; left
 * out when 7 kHz is above 0.45 of the sample rate, where the file has no such band anyway) and a tilt: a +6 dB
 * high shelf at 2 kHz (cookbook, S = 1; the bright, thin sound of a MEMS microphone in a laptop lid).
 */
export const LAPTOP_MICROPHONE = { highPassHz: 200, lowPassHz: 7000, shelfHz: 2000, shelfDb: 6 } as const;

/** The biquads of {@link LAPTOP_MICROPHONE} at a sample rate. */
export function laptopMicrophoneFilters(sampleRate: number): Biquad[] {
  const m = LAPTOP_MICROPHONE;
  const filters = [highPass(m.highPassHz, sampleRate)];
  if (m.lowPassHz < 0.45 * sampleRate) filters.push(lowPass(m.lowPassHz, sampleRate));
  if (m.shelfHz < 0.45 * sampleRate) filters.push(highShelf(m.shelfHz, sampleRate, m.shelfDb));
  return filters;
}

/** Room of the `reverb` variant: reverberation time RT60 in s and direct-to-reverberant energy ratio in dB. */
export const ROOM = { rt60: 0.4, drrDb: 0 } as const;

/**
 * Room of the `hall` variant: a lecture hall or a church heard from the audience (RT60 1.2 s, the reverberant field
 * 3 dB above the direct sound), a public speech recorded from the room.
 */
export const HALL = { rt60: 1.2, drrDb: -3 } as const;

/**
 * A generated room impulse response: the direct sound (1 at n = 0) and a diffuse tail of seeded Gaussian noise
 * from n = 1 whose amplitude falls 60 dB in `rt60` seconds (× 10^(−3n / (rt60·fs))), cut where it is 60 dB
 * down, scaled so that the tail's energy is `drrDb` below the direct sound's.
 */
export function roomImpulseResponse(sampleRate: number, rt60: number, seed: number, drrDb: number = ROOM.drrDb) {
  const length = Math.max(2, Math.round(rt60 * sampleRate));
  const noise = whiteNoise(length, seed);
  const out = new Float32Array(length);
  const decay = (-3 * Math.LN10) / (rt60 * sampleRate); // ln of the amplitude factor per sample
  let energy = 0;
  const tail = new Float64Array(length);
  for (let n = 1; n < length; n++) {
    tail[n] = (noise[n] as number) * Math.exp(decay * n);
    energy += (tail[n] as number) ** 2;
  }
  const gain = Math.sqrt(10 ** (-drrDb / 10) / energy);
  out[0] = 1;
  for (let n = 1; n < length; n++) out[n] = (tail[n] as number) * gain;
  return out;
}

/** Linear convolution by FFT, cut to the input's length (the reverberation after the file's end is dropped). */
export function convolve(samples: Float32Array, impulse: Float32Array): Float32Array {
  let size = 4;
  while (size < samples.length + impulse.length) size *= 2;
  const fft = new FFT(size);
  const a = new Float64Array(size);
  a.set(samples);
  const b = new Float64Array(size);
  b.set(impulse);
  const sa = fft.createComplexArray() as number[];
  const sb = fft.createComplexArray() as number[];
  fft.realTransform(sa, a);
  fft.completeSpectrum(sa);
  fft.realTransform(sb, b);
  fft.completeSpectrum(sb);
  for (let k = 0; k < size; k++) {
    const re = (sa[2 * k] as number) * (sb[2 * k] as number) - (sa[2 * k + 1] as number) * (sb[2 * k + 1] as number);
    const im = (sa[2 * k] as number) * (sb[2 * k + 1] as number) + (sa[2 * k + 1] as number) * (sb[2 * k] as number);
    sa[2 * k] = re;
    sa[2 * k + 1] = im;
  }
  const product = fft.createComplexArray() as number[];
  fft.inverseTransform(product, sa);
  const out = new Float32Array(samples.length);
  for (let i = 0; i < out.length; i++) out[i] = product[2 * i] as number;
  return out;
}

/**
 * Reverberation time of an impulse response from Schroeder's backward-integrated energy decay curve: the slope of
 * the curve between −5 and −25 dB (T20), extrapolated to 60 dB, in s.
 */
export function reverberationTime(impulse: Float32Array, sampleRate: number): number {
  const edc = new Float64Array(impulse.length);
  let sum = 0;
  for (let n = impulse.length - 1; n >= 0; n--) {
    sum += (impulse[n] as number) ** 2;
    edc[n] = sum;
  }
  // The decay of the tail: the direct sound's step is left out of the reference.
  const total = edc[1] as number;
  let sx = 0;
  let sy = 0;
  let sxx = 0;
  let sxy = 0;
  let count = 0;
  for (let n = 1; n < impulse.length; n++) {
    const db = 10 * Math.log10((edc[n] as number) / total);
    if (db > -5 || db < -25) continue;
    const t = n / sampleRate;
    sx += t;
    sy += db;
    sxx += t * t;
    sxy += t * db;
    count++;
  }
  const slope = (count * sxy - sx * sy) / (count * sxx - sx * sx); // dB per s
  return -60 / slope;
}

/** Level of the second talker of the `talker20` variant below the item's speech, in dB (speech power over speech power). */
export const SECOND_TALKER_DB = 20;

/**
 * Mixes a second talker into `samples`: `other` resampled to `sampleRate`, repeated to cover the whole item from
 * its first sample, scaled so that its speech power (over its own non-silence labels) is `levelDb` below the
 * item's.
 */
export function mixSecondTalker(
  samples: Float32Array,
  sampleRate: number,
  labels: readonly PhoneInterval[],
  other: { readonly samples: Float32Array; readonly sampleRate: number; readonly labels: readonly PhoneInterval[] },
  levelDb: number = SECOND_TALKER_DB,
): Float32Array {
  const voice = resample(other.samples, other.sampleRate, sampleRate);
  const own = speechPower(samples, sampleRate, labels);
  const theirs = speechPower(voice, sampleRate, other.labels);
  const gain = theirs > 0 ? Math.sqrt(own / theirs / 10 ** (levelDb / 10)) : 0;
  const out = new Float32Array(samples.length);
  for (let i = 0; i < out.length; i++) out[i] = (samples[i] as number) + gain * (voice[i % voice.length] as number);
  return out;
}

/**
 * The item mixed in as the second talker of item `index`: starting half the corpus away (so that neighbouring
 * items get different talkers), the first item of another voice; the item half the corpus away if every item has
 * the same voice; none for a corpus of one item.
 */
export function secondTalkerIndex(voices: readonly string[], index: number): number | null {
  const n = voices.length;
  if (n < 2) return null;
  const start = (index + Math.max(1, Math.floor(n / 2))) % n;
  for (let step = 0; step < n; step++) {
    const j = (start + step) % n;
    if (voices[j] !== voices[index]) return j;
  }
  return start === index ? (index + 1) % n : start;
}

/** Seconds of the same voice heard before the item in the `warm20` variant (at most; less where the voice has less). */
export const LEAD_IN_SECONDS = 20;

/**
 * The lead-in of item `index` for the `warm20` variant: the other items of the same voice at the same sample rate,
 * in corpus order from the next one on (wrapping), joined and cut to `seconds`; empty when the voice has no other
 * item. It puts the engine in the state a long session reaches (γ, references, floors and peaks adapted to the
 * voice) before the scored item starts.
 */
export function leadInFor(
  items: readonly { readonly voice: string; readonly sampleRate: number; readonly samples: Float32Array }[],
  index: number,
  seconds: number = LEAD_IN_SECONDS,
): Float32Array {
  const item = items[index];
  if (!item) throw new RangeError(`no item ${index}`);
  const limit = Math.round(seconds * item.sampleRate);
  const out = new Float32Array(limit);
  let filled = 0;
  for (let step = 1; step < items.length && filled < limit; step++) {
    const other = items[(index + step) % items.length] as (typeof items)[number];
    if (other.voice !== item.voice || other.sampleRate !== item.sampleRate) continue;
    const take = Math.min(other.samples.length, limit - filled);
    out.set(other.samples.subarray(0, take), filled);
    filled += take;
  }
  return out.subarray(0, filled);
}

/**
 * A telephone line's band (the voice band of ITU-T G.712): a second-order Butterworth high-pass at 300 Hz and two
 * second-order Butterworth low-passes at 3.4 kHz. At 8 kHz: −3 dB at 300 Hz, −6 dB at 3.4 kHz, −16 dB at 3.6 kHz,
 * −39 dB at 3.8 kHz (`responseDb`).
 */
export const TELEPHONE_LINE = { highPassHz: 300, lowPassHz: 3400 } as const;

/** The filters of {@link TELEPHONE_LINE} at `sampleRate` (for {@link filterCascade}). */
export function telephoneLineFilters(sampleRate: number): Biquad[] {
  const lowPassStage = lowPass(TELEPHONE_LINE.lowPassHz, sampleRate);
  return [highPass(TELEPHONE_LINE.highPassHz, sampleRate), lowPassStage, lowPassStage];
}

/** Tempo of the `fast130` variant: the speech played this many times as fast, its pitch and formants kept. */
export const FAST_TEMPO = 1.3;

/** The time-compression's frames: each 30 ms long (Hann), laid down every 15 ms, each placed within ±8 ms. */
export const TIME_STRETCH = { frameS: 0.03, searchS: 0.008 } as const;

/** A time-compressed signal and where each of its frames came from. */
export interface StretchedAudio {
  /** The output samples (`round(length / tempo)` of them). */
  readonly samples: Float32Array;
  /** Centre of each frame in the input, in samples. */
  readonly inputCentres: Float64Array;
  /** Centre of the same frame in the output, in samples. */
  readonly outputCentres: Float64Array;
}

/**
 * Plays `samples` `tempo` times as fast without changing pitch or formants, by waveform-similarity overlap-add
 * (WSOLA, Verhelst and Roelands 1993): output frames of 30 ms (periodic Hann, 50 % overlap, so the windows sum to 1)
 * are cut from the input around `tempo` times their output position, each shifted by up to ±8 ms to where the input
 * best continues the frame laid down before it (the largest cross-correlation over the overlap), so the pitch periods
 * line up and nothing is resampled. Deterministic. The shifts move events by up to 8 ms against `t / tempo`, so the
 * frames' centres are returned too: {@link stretchedTime} maps a time through them.
 *
 * @param samples - Input samples.
 * @param sampleRate - Their rate in Hz.
 * @param tempo - Speed factor (> 0; 1.3 = 30 % faster, every duration ÷ 1.3).
 */
export function timeStretch(samples: Float32Array, sampleRate: number, tempo: number): StretchedAudio {
  if (!(tempo > 0)) throw new RangeError(`tempo must be > 0 (got ${tempo})`);
  const frame = 2 * Math.max(1, Math.round((sampleRate * TIME_STRETCH.frameS) / 2));
  const hop = frame / 2;
  const search = Math.round(sampleRate * TIME_STRETCH.searchS);
  const outLength = Math.round(samples.length / tempo);
  const out = new Float64Array(outLength + frame);
  const windowSum = new Float64Array(outLength + frame);
  const window = Float64Array.from({ length: frame }, (_, n) => 0.5 - 0.5 * Math.cos((2 * Math.PI * n) / frame));
  const at = (index: number) => (index >= 0 && index < samples.length ? (samples[index] as number) : 0);
  const frames = Math.ceil(outLength / hop);
  const inputCentres = new Float64Array(frames);
  const outputCentres = new Float64Array(frames);
  let previous = -1;
  for (let index = 0, position = 0; position < outLength; index++, position += hop) {
    const nominal = Math.round(position * tempo);
    let start = nominal;
    if (previous >= 0) {
      // The input that would have followed the last frame laid down: the new frame should start like it.
      const continuation = previous + hop;
      let best = -Infinity;
      // Shifts in the order 0, +1, −1, +2, …: of equal candidates (silence) the one nearest the nominal wins, so the
      // output keeps the nominal timing wherever the input gives no reason to move.
      for (let k = 0; k <= 2 * search; k++) {
        const shift = k % 2 === 1 ? (k + 1) / 2 : -k / 2;
        const candidate = nominal + shift;
        if (candidate < 0) continue;
        let correlation = 0;
        for (let n = 0; n < hop; n++) correlation += at(candidate + n) * at(continuation + n);
        if (correlation > best) {
          best = correlation;
          start = candidate;
        }
      }
    }
    for (let n = 0; n < frame; n++) {
      const w = window[n] as number;
      out[position + n] = (out[position + n] as number) + w * at(start + n);
      windowSum[position + n] = (windowSum[position + n] as number) + w;
    }
    inputCentres[index] = start + hop;
    outputCentres[index] = position + hop;
    previous = start;
  }
  const result = new Float32Array(outLength);
  for (let n = 0; n < outLength; n++) {
    const sum = windowSum[n] as number;
    // Only the first half frame has a window sum below 1 (no frame before it).
    result[n] = sum > 1e-3 ? (out[n] as number) / Math.max(sum, 1) : 0;
  }
  return { samples: result, inputCentres, outputCentres };
}

/**
 * Where an input time lands in a time-compressed signal: linear between the centres of the frames around it (their
 * input centres rise with the frames, since a frame's step, tempo × 15 ms, is larger than twice its ±8 ms shift), and
 * `t / tempo` before the first centre and after the last one.
 *
 * @param stretched - The output of {@link timeStretch}.
 * @param seconds - A time in the input, in s.
 * @param sampleRate - The rate in Hz.
 * @param tempo - The tempo it was compressed with.
 * @returns The time in the output, in s.
 */
export function stretchedTime(stretched: StretchedAudio, seconds: number, sampleRate: number, tempo: number): number {
  const input = stretched.inputCentres;
  const output = stretched.outputCentres;
  const sample = seconds * sampleRate;
  const count = input.length;
  if (count === 0 || sample <= (input[0] as number) || sample >= (input[count - 1] as number)) return seconds / tempo;
  let hi = 1;
  while ((input[hi] as number) < sample) hi++;
  const x0 = input[hi - 1] as number;
  const x1 = input[hi] as number;
  const y0 = output[hi - 1] as number;
  const y1 = output[hi] as number;
  return (y0 + ((sample - x0) * (y1 - y0)) / (x1 - x0)) / sampleRate;
}
