import { describe, expect, it } from 'vitest';
import { FormantSpacing } from '../../src/core/index.js';

const SAMPLE_RATE = 44100;
const SIZE = 1024;
const BIN_HZ = SAMPLE_RATE / SIZE;

/** Power spectrum of `resonances` (Hz), each a Lorentzian 80 Hz wide, over a floor of 1e-6. */
function resonances(...centres: number[]): Float64Array {
  return Float64Array.from({ length: SIZE / 2 }, (_, k) =>
    centres.reduce((sum, centre) => sum + 1 / (1 + ((k * BIN_HZ - centre) / 80) ** 2), 1e-6),
  );
}

/** Power spectrum of a 440 Hz sine, amplitude 0.5, through the default model's 16 ms Hann window (706 samples). */
function sine(): Float64Array {
  const length = Math.round(0.016 * SAMPLE_RATE);
  const power = new Float64Array(SIZE / 2);
  for (let k = 0; k < power.length; k++) {
    let re = 0;
    let im = 0;
    for (let n = 0; n < length; n++) {
      const x = 0.5 * Math.sin((2 * Math.PI * 440 * n) / SAMPLE_RATE);
      const w = 0.5 - 0.5 * Math.cos((2 * Math.PI * (n + 0.5)) / length);
      re += x * w * Math.cos((2 * Math.PI * k * n) / SIZE);
      im -= x * w * Math.sin((2 * Math.PI * k * n) / SIZE);
    }
    power[k] = re * re + im * im;
  }
  return power;
}

describe('FormantSpacing', () => {
  it('reads the spacing of a uniform tube, Fn = (n − ½)·1300 Hz', () => {
    const spacing = new FormantSpacing(BIN_HZ, SIZE / 2);
    expect(spacing.measure(resonances(650, 1950, 3250, 4550))).toBeCloseTo(1300, -2);
  });

  it('keeps the formants of the last frame that had three when a frame has fewer', () => {
    const spacing = new FormantSpacing(BIN_HZ, SIZE / 2);
    spacing.measure(resonances(650, 1950, 3250, 4550));
    const three = Array.from(spacing.formants);
    expect(spacing.measure(sine())).toBeNaN();
    expect(Array.from(spacing.formants)).toEqual(three);
  });
});
