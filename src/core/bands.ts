import { BANDS_TABLE } from './tables/bands.js';

/**
 * Band edges of Llorach et al. (2016), eq. (4), in Hz at vocal-tract factor γ = 1:
 * [0, 500, 700, 3000, 6000]. Four bands: 0–500 (unused by the rules), 500–700,
 * 700–3000 and 3000–6000 Hz.
 */
export const PAPER_BAND_EDGES_HZ = BANDS_TABLE.paperBandEdgesHz;

/**
 * Converts band edges in Hz to FFT bin indices, the paper's eq. (5) as its authors
 * coded it: `round(f·γ · bins / (fs/2))`, with `bins = fftSize/2`. Indices are clamped
 * to [0, bins], so an edge above Nyquist ends its band at the last bin (and a band that
 * lies wholly above Nyquist is empty).
 *
 * @param edgesHz - Increasing band edges in Hz at γ = 1.
 * @param vocalTract - γ, the vocal-tract length factor that scales every edge (1 = female voice, 0.8 = male voice in the paper).
 * @param fftSize - Transform length in samples.
 * @param sampleRate - Sample rate in Hz.
 * @param out - Output, one bin index per edge; allocated if omitted.
 * @returns The bin indices: band m covers bins [out[m], out[m+1]).
 */
export function bandBins(
  edgesHz: ArrayLike<number>,
  vocalTract: number,
  fftSize: number,
  sampleRate: number,
  out: Int32Array = new Int32Array(edgesHz.length),
): Int32Array {
  const bins = fftSize >> 1;
  const nyquist = sampleRate / 2;
  for (let m = 0; m < edgesHz.length; m++) {
    const index = Math.round(((edgesHz[m] as number) * vocalTract * bins) / nyquist);
    out[m] = Math.min(bins, Math.max(0, index));
  }
  return out;
}

/**
 * The paper's sensitivity scaling, eq. (3): Ŷ[k] = δ + (Y[k] + 20) / 140, which maps the
 * usual −160 … −20 dB of speech to about [δ − 1, δ].
 *
 * @param decibels - Y[k] in dB.
 * @param sensitivity - δ, dimensionless; the paper's default is 0.5.
 * @param out - Output Ŷ[k], at least `count` long.
 * @param count - Number of bins to convert, from bin 0; default all of `decibels`.
 * @returns `out`.
 */
export function applySensitivity(
  decibels: ArrayLike<number>,
  sensitivity: number,
  out: Float64Array,
  count = decibels.length,
): Float64Array {
  for (let k = 0; k < count; k++) out[k] = sensitivity + ((decibels[k] as number) + 20) / 140;
  return out;
}

/**
 * Band energies, eq. (6) as the authors coded it: E[m] = Σ max(0, Ŷ[j]) / (end − start)
 * over the bins j ∈ [start, end) of band m. Negative values count as zero and the
 * divisor is the number of bins in the band. An empty band (possible only when its
 * edges are clamped at Nyquist) has energy 0.
 *
 * @param processed - Ŷ[k], the sensitivity-scaled spectrum.
 * @param bins - Bin index per band edge, from {@link bandBins}.
 * @param out - Output, one energy per band (bins.length − 1 values).
 * @returns `out`.
 */
export function bandEnergies(processed: ArrayLike<number>, bins: ArrayLike<number>, out: Float64Array): Float64Array {
  for (let m = 0; m < bins.length - 1; m++) {
    const start = bins[m] as number;
    const end = bins[m + 1] as number;
    let sum = 0;
    for (let j = start; j < end; j++) {
      const value = processed[j] as number;
      if (value > 0) sum += value;
    }
    out[m] = end > start ? sum / (end - start) : 0;
  }
  return out;
}
