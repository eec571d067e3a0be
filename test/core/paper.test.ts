import { describe, expect, it } from 'vitest';
import { PRESETS, type LipWeights } from '../../src/core/index.js';
import { applySensitivity, bandBins, bandEnergies, paperRules, PAPER_BAND_EDGES_HZ } from '../../src/core/dsp.js';

describe('bandBins', () => {
  it.each([
    [44100, 1.0, [0, 12, 16, 70, 139]],
    [44100, 0.8, [0, 9, 13, 56, 111]],
    [48000, 1.0, [0, 11, 15, 64, 128]],
    [48000, 0.8, [0, 9, 12, 51, 102]],
  ])('gives the authors’ bin ranges at %i Hz, γ %f (NOTES.md table)', (fs, gamma, expected) => {
    expect([...bandBins(PAPER_BAND_EDGES_HZ, gamma, 1024, fs)]).toEqual(expected);
  });

  it('clamps edges above Nyquist to the last bin', () => {
    expect([...bandBins(PAPER_BAND_EDGES_HZ, 1, 1024, 8000)]).toEqual([0, 64, 90, 384, 512]);
    expect([...bandBins([0, 5000, 6000], 1, 1024, 8000)]).toEqual([0, 512, 512]);
  });
});

describe('applySensitivity and bandEnergies', () => {
  it('maps dB with δ + (Y + 20)/140 and averages only the positive part over the band width', () => {
    const processed = applySensitivity([-20, -90, -160, -Infinity], 0.5, new Float64Array(4));
    expect([...processed]).toEqual([0.5, 0, -0.5, -Infinity]);
    const energies = bandEnergies([0.5, 0, -0.5, 0.3, 0.1], [0, 3, 5, 5], new Float64Array(3));
    expect(energies[0]).toBeCloseTo(0.5 / 3, 12);
    expect(energies[1]).toBeCloseTo(0.4 / 2, 12);
    expect(energies[2]).toBe(0);
  });
});

describe('paperRules', () => {
  const weights = (): LipWeights => ({ kiss: 0, lipsClosed: 0, mouthOpen: 0 });

  it('applies eqs. (7)–(9) with clipping after the multiplication', () => {
    const out = paperRules([0, 0.5, 0.1, 0.05], weights());
    expect(out.kiss).toBeCloseTo(0.8, 12);
    expect(out.lipsClosed).toBeCloseTo(0.15, 12);
    expect(out.mouthOpen).toBeCloseTo(0.36, 12);
  });

  it('scales kiss by 5·E[1] when E[1] < 0.2', () => {
    expect(paperRules([0, 0.1, 0.1, 0], weights()).kiss).toBeCloseTo(0.8 * 0.5, 12);
  });

  it('clips every weight to [0, 1]', () => {
    const high = paperRules([0, 2, -1, 1], weights());
    expect(high).toEqual({ kiss: 1, lipsClosed: 1, mouthOpen: 0.8 });
    const low = paperRules([0, 0, 1, 0], weights());
    expect(low).toEqual({ kiss: 0, lipsClosed: 0, mouthOpen: 0 });
  });

  it('never yields NaN, even for NaN energies', () => {
    const out = paperRules([NaN, NaN, NaN, NaN], weights());
    expect(out).toEqual({ kiss: 0, lipsClosed: 0, mouthOpen: 0 });
  });
});

describe('presets', () => {
  it('fixes the paper’s parameters', () => {
    expect(PRESETS.paper).toMatchObject({
      sensitivity: 0.5,
      smoothing: 0.6,
      vocalTract: 1,
      fftSize: 1024,
      frameRate: 60,
    });
    expect(PRESETS['paper-male'].vocalTract).toBe(0.8);
    expect(PRESETS.paper.bandEdges).toEqual([0, 500, 700, 3000, 6000]);
  });
});
