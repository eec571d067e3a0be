import { describe, expect, it } from 'vitest';
import { volumeBaselineTrack, wawaTrack, WAWA_VISEME_WEIGHTS } from '../../eval/lib/systems.js';
import { addNoise, resample, seedFor, speechPower, speechShapedNoise, whiteNoise } from '../../eval/lib/variants.js';
import { decodeWav, encodeWav16, parseLab } from '../../eval/lib/corpus.js';
import type { PhoneInterval } from '../../eval/lib/score.js';

const sine = (length: number, rate: number, hz: number, amplitude = 0.5) =>
  Float32Array.from({ length }, (_, i) => amplitude * Math.sin((2 * Math.PI * hz * i) / rate));

describe('volume baseline (ChatVRM)', () => {
  it('is 0 in silence and follows the logistic of the 2048-sample peak', () => {
    const rate = 48000;
    const samples = new Float32Array(rate);
    samples.set(sine(rate / 2, rate, 200, 0.2), rate / 2);
    const track = volumeBaselineTrack({ sampleRate: rate, samples });
    expect(track.times.length).toBe(60);
    expect(track.times[0]).toBeCloseTo(800 / rate, 12);
    expect(track.mouthOpen[10]).toBe(0);
    const expected = 1 / (1 + Math.exp(-45 * 0.2 + 5));
    expect(track.mouthOpen[59]).toBeCloseTo(expected, 3);
  });

  it('drops values under 0.1 to 0', () => {
    const rate = 16000;
    const track = volumeBaselineTrack({ sampleRate: rate, samples: sine(rate, rate, 300, 0.05) });
    expect(Math.max(...Array.from(track.mouthOpen))).toBe(0);
  });
});

describe('wawa-lipsync mapping', () => {
  it('maps every wawa viseme to weights in [0, 1] and rejects unknown names', () => {
    for (const weights of Object.values(WAWA_VISEME_WEIGHTS)) {
      for (const value of Object.values(weights)) expect(value >= 0 && value <= 1).toBe(true);
    }
    const track = wawaTrack([0.1, 0.2], ['viseme_PP', 'viseme_aa']);
    expect(Array.from(track.lipsClosed)).toEqual([1, 0]);
    expect(Array.from(track.mouthOpen)).toEqual([0, 1]);
    expect(() => wawaTrack([0], ['viseme_XX'])).toThrow(/lipsync-live: unknown wawa-lipsync viseme/);
  });
});

describe('variants', () => {
  it('resamples a 1 kHz tone from 16 kHz to 48 kHz and 44.1 kHz without changing it', () => {
    const input = sine(16000, 16000, 1000);
    for (const rate of [44100, 48000]) {
      const out = resample(input, 16000, rate);
      expect(out.length).toBe(rate);
      const reference = sine(rate, rate, 1000);
      let worst = 0;
      for (let i = rate / 10; i < rate - rate / 10; i++)
        worst = Math.max(worst, Math.abs((out[i] as number) - (reference[i] as number)));
      expect(worst).toBeLessThan(0.005);
    }
  });

  it('makes the same noise for the same seed, and the requested SNR', () => {
    expect(Array.from(whiteNoise(8, 7))).toEqual(Array.from(whiteNoise(8, 7)));
    expect(seedFor('a/white20')).not.toBe(seedFor('b/white20'));
    const rate = 16000;
    const speech = sine(rate, rate, 440, 0.3);
    const labels: PhoneInterval[] = [{ start: 0, end: 1, phone: 'a', viseme: 'open' }];
    const power = speechPower(speech, rate, labels);
    expect(power).toBeCloseTo(0.045, 3);
    for (const noise of [whiteNoise(rate, 1), speechShapedNoise(speech, rate, labels, 1)]) {
      const noisy = addNoise(speech, noise, power, 20);
      let noisePower = 0;
      for (let i = 0; i < rate; i++) noisePower += ((noisy[i] as number) - (speech[i] as number)) ** 2 / rate;
      expect(10 * Math.log10(power / noisePower)).toBeCloseTo(20, 0);
    }
  });

  it('shapes speech-shaped noise like the speech', () => {
    const rate = 16000;
    const speech = sine(rate, rate, 300, 0.3);
    const labels: PhoneInterval[] = [{ start: 0, end: 1, phone: 'a', viseme: 'open' }];
    const noise = speechShapedNoise(speech, rate, labels, 3);
    // A 300 Hz tone's spectrum: the noise is low-pass, so neighbouring samples correlate strongly.
    let lag1 = 0;
    let energy = 0;
    for (let i = 1; i < noise.length; i++) {
      lag1 += (noise[i] as number) * (noise[i - 1] as number);
      energy += (noise[i] as number) ** 2;
    }
    expect(lag1 / energy).toBeGreaterThan(0.9);
  });
});

describe('corpus files', () => {
  it('round-trips a 16-bit WAV', () => {
    const samples = Float32Array.from([0, 0.5, -0.5, 0.25]);
    const decoded = decodeWav(encodeWav16(samples, 22050), 'x.wav');
    expect(decoded.sampleRate).toBe(22050);
    expect(Array.from(decoded.samples).map((v) => Math.round(v * 1000) / 1000)).toEqual([0, 0.5, -0.5, 0.25]);
  });

  it('rejects a file that is not a WAV and a malformed .lab line with a prefixed message', () => {
    expect(() => decodeWav(new Uint8Array(20), 'bad.wav')).toThrow(/^lipsync-live: bad.wav: not a WAV file/);
    expect(() => parseLab('0\t0.1\ta\ta\twhatever\n', 'x.lab')).toThrow(/^lipsync-live: x.lab:1:/);
    expect(parseLab('0.0000\t0.3000\t_\t_\tsil\n0.3000\t0.3700\tb\tb\tclosed\n', 'x.lab')).toHaveLength(2);
  });
});
