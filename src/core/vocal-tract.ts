import { VOCAL_TRACT_TABLE } from './tables/vocal-tract.js';

/**
 * Automatic vocal-tract factor γ: the formant spacing of the voice, measured on vowel frames and
 * compared with a reference voice.
 *
 * A uniform tube of length L closed at the glottis resonates at Fn = (2n − 1)·c / 4L, so its formants are
 * spaced ΔF = c / 2L apart; a shorter vocal tract (a child, most women) spaces them further apart. Per frame
 * the first three formants come from a linear-prediction (LPC) envelope of the 0–5 kHz power spectrum,
 * ΔF is their least-squares spacing under Fn = (n − ½)·ΔF, and γ = ΔF / ΔF_ref. One frame's ΔF moves with the
 * vowel (F1 and F2 are articulation); its median over many vowels is the speaker's (F3 carries most weight).
 * The constants are data: `src/core/tables/vocal-tract.json`, shared with the Python twin.
 */
export const VOCAL_TRACT_ESTIMATION: typeof VOCAL_TRACT_TABLE = VOCAL_TRACT_TABLE;

/** Formant spacing ΔF of the reference vocal tract, in Hz (c / 2L). */
export const REFERENCE_FORMANT_SPACING_HZ =
  VOCAL_TRACT_ESTIMATION.speedOfSoundCmPerS / (2 * VOCAL_TRACT_ESTIMATION.referenceLengthCm);

/** Running sums of the autocorrelation (its columns are padded with zeros to a multiple of this). */
const LANES = 4;

/** 1 + a margin far above the rounding of Math.log, so that no peak of −ln |A|² is missed by testing |A|² first. */
const NEAR_MINIMUM = 1 + 1e-9;

/**
 * Reads the first three formants of one frame from its power spectrum and returns their spacing.
 * Allocation-free after construction; one instance per sample rate and transform length.
 */
export class FormantSpacing {
  /** Highest spectrum bin read (the analysis band's top); the caller's spectrum must reach it. */
  readonly topBin: number;
  /** The first three formants of the last frame that had three, in Hz. */
  readonly formants = new Float64Array(3);
  // Peaks of the frame being measured: copied to `formants` only when there are three.
  private readonly peaks = new Float64Array(3);
  private readonly effectiveRate: number;
  /**
   * Columns of the folded autocorrelation: the bin pairs (k, top − k), the middle bin when top is even, and zeros up
   * to a multiple of {@link LANES}.
   */
  private readonly foldedColumns: number;
  private readonly cosines: Float64Array;
  private readonly emphasis: Float64Array;
  private readonly evenFold: Float64Array;
  private readonly oddFold: Float64Array;
  private readonly envelopeCos: Float64Array;
  // The envelope's even-lag and odd-lag sums at points 0 … points/2; the points above are their mirror images.
  private readonly evenEnvelope: Float64Array;
  private readonly oddEnvelope: Float64Array;
  private readonly twiceLagProducts: Float64Array;
  private readonly autocorrelation: Float64Array;
  private readonly predictor: Float64Array;
  private readonly gains: Float64Array;
  /** LPC order in use. */
  readonly order: number;

  /**
   * @param binHz - Spacing of the spectrum's bins in Hz (sample rate / transform length).
   * @param bins - Number of bins the spectrum has (transform length / 2).
   * @param order - LPC order; default {@link VOCAL_TRACT_ESTIMATION.lpcOrder}.
   * @param bandHz - Top of the spectrum the formants are read from, in Hz; default
   *   {@link VOCAL_TRACT_ESTIMATION.analysisBandHz}.
   */
  constructor(
    binHz: number,
    bins: number,
    order: number = VOCAL_TRACT_ESTIMATION.lpcOrder,
    bandHz: number = VOCAL_TRACT_ESTIMATION.analysisBandHz,
  ) {
    const e = VOCAL_TRACT_ESTIMATION;
    this.order = order;
    this.topBin = Math.max(order + 1, Math.min(bins - 1, Math.floor(bandHz / binHz)));
    const top = this.topBin;
    // Bins 0 … top of a power spectrum are, by Wiener–Khinchin, the autocorrelation of the signal low-passed
    // at top·binHz and sampled at twice that rate: LPC on them models only the formant region.
    this.effectiveRate = 2 * top * binHz;
    // cos(π(top − k)m/top) = (−1)^m·cos(πkm/top): bins k and top − k share a cosine, added for even lags and
    // subtracted for odd ones, which halves the products of the autocorrelation.
    const columns = (top >> 1) + 1;
    const padded = (this.foldedColumns = Math.ceil(columns / LANES) * LANES);
    this.cosines = new Float64Array((order + 1) * padded);
    this.emphasis = new Float64Array(top + 1);
    for (let k = 0; k <= top; k++) {
      const omega = (Math.PI * k) / top;
      const endpoint = k === 0 || k === top ? 0.5 : 1;
      this.emphasis[k] = endpoint * (1 + e.preEmphasis * e.preEmphasis - 2 * e.preEmphasis * Math.cos(omega));
      if (k < columns) for (let m = 0; m <= order; m++) this.cosines[m * padded + k] = Math.cos(omega * m);
    }
    this.evenFold = new Float64Array(padded);
    this.oddFold = new Float64Array(padded);
    const points = e.envelopePoints;
    // Only points 0 … points/2 are summed: cos(π(points − j)m/points) = (−1)^m·cos(πjm/points) mirrors the rest.
    const half = points >> 1;
    this.envelopeCos = new Float64Array((half + 1) * (order + 1));
    for (let j = 0; j <= half; j++) {
      for (let m = 0; m <= order; m++) this.envelopeCos[j * (order + 1) + m] = Math.cos((Math.PI * j * m) / points);
    }
    this.evenEnvelope = new Float64Array(half + 1);
    this.oddEnvelope = new Float64Array(half + 1);
    this.twiceLagProducts = new Float64Array(order + 1);
    this.autocorrelation = new Float64Array(order + 1);
    this.predictor = new Float64Array(order + 1);
    this.gains = new Float64Array(points + 1);
  }

  /**
   * |A|² at envelope point `j` from c0 and the doubled lag products of the predictor: the sum of its even-lag and
   * odd-lag parts up to the middle point, their difference at the mirror point above it (whose parts are kept, so the
   * points must be asked for in increasing order).
   */
  private envelopeAt(j: number, c0: number): number {
    const points = VOCAL_TRACT_ESTIMATION.envelopePoints;
    if (2 * j > points) {
      const mirror = points - j;
      return (this.evenEnvelope[mirror] as number) - (this.oddEnvelope[mirror] as number);
    }
    const order = this.order;
    const row = j * (order + 1);
    const twice = this.twiceLagProducts;
    const cosines = this.envelopeCos;
    let even = c0;
    let odd = (twice[1] as number) * (cosines[row + 1] as number);
    for (let m = 2; m < order; m += 2) {
      even += (twice[m] as number) * (cosines[row + m] as number);
      odd += (twice[m + 1] as number) * (cosines[row + m + 1] as number);
    }
    if ((order & 1) === 0) even += (twice[order] as number) * (cosines[row + order] as number);
    this.evenEnvelope[j] = even;
    this.oddEnvelope[j] = odd;
    return even + odd;
  }

  /**
   * The least-squares formant spacing of one frame, ΔF = Σ (n − ½)·Fn / Σ (n − ½)² over F1–F3, in Hz,
   * or NaN when the envelope has fewer than three peaks above the voice source.
   *
   * @param power - Power spectrum of the frame (any scale), bins 0 … {@link FormantSpacing.topBin} at least.
   */
  measure(power: ArrayLike<number>): number {
    const e = VOCAL_TRACT_ESTIMATION;
    const order = this.order;
    const top = this.topBin;
    const r = this.autocorrelation;
    const emphasis = this.emphasis;
    const cosines = this.cosines;
    const columns = (top >> 1) + 1;
    const evenFold = this.evenFold;
    const oddFold = this.oddFold;
    // r[m] = Σ_k power[k]·emphasis[k]·cos(πkm/top), folded: column k < top − k holds the pair's sum (even m) and
    // difference (odd m); the middle bin of an even top stands alone (its partner is itself); the padding stays 0.
    for (let k = 0; k < columns; k++) {
      const low = (power[k] as number) * (emphasis[k] as number);
      if (k === top - k) {
        evenFold[k] = oddFold[k] = low;
        continue;
      }
      const high = (power[top - k] as number) * (emphasis[top - k] as number);
      evenFold[k] = low + high;
      oddFold[k] = low - high;
    }
    // Four running sums (columns k ≡ 0, 1, 2, 3 mod 4) instead of one: independent additions run in parallel.
    const padded = this.foldedColumns;
    for (let m = 0; m <= order; m++) {
      const row = m * padded;
      const fold = (m & 1) === 0 ? evenFold : oddFold;
      let sum0 = (fold[0] as number) * (cosines[row] as number);
      let sum1 = (fold[1] as number) * (cosines[row + 1] as number);
      let sum2 = (fold[2] as number) * (cosines[row + 2] as number);
      let sum3 = (fold[3] as number) * (cosines[row + 3] as number);
      for (let k = LANES; k < padded; k += LANES) {
        sum0 += (fold[k] as number) * (cosines[row + k] as number);
        sum1 += (fold[k + 1] as number) * (cosines[row + k + 1] as number);
        sum2 += (fold[k + 2] as number) * (cosines[row + k + 2] as number);
        sum3 += (fold[k + 3] as number) * (cosines[row + k + 3] as number);
      }
      r[m] = sum0 + sum1 + (sum2 + sum3);
    }
    const r0 = r[0] as number;
    if (!(r0 > 0) || !Number.isFinite(r0)) return Number.NaN;
    // Levinson–Durbin; a white-noise floor of 1e-9 of the power keeps the recursion stable.
    const a = this.predictor;
    a.fill(0);
    a[0] = 1;
    let error = r0 * (1 + 1e-9);
    for (let i = 1; i <= order; i++) {
      let acc = r[i] as number;
      for (let j = 1; j < i; j++) acc += (a[j] as number) * (r[i - j] as number);
      const reflection = -acc / error;
      // a[j] + k·a[i − j] and a[i − j] + k·a[j] from the old pair, updated in place (no copy of the predictor).
      for (let j = 1, mirror = i - 1; j <= mirror; j++, mirror--) {
        const low = a[j] as number;
        const high = a[mirror] as number;
        a[j] = low + reflection * high;
        if (mirror !== j) a[mirror] = high + reflection * low;
      }
      a[i] = reflection;
      error *= 1 - reflection * reflection;
      if (!(error > 0)) return Number.NaN;
    }
    const points = e.envelopePoints;
    const gain = this.gains;
    // |A(e^iω)|² = c0 + 2·Σ c_m·cos(mω) with c_m = Σ a_i·a_(i+m): one cosine sum per point instead of a
    // complex one. Evaluated point by point only as far as the scan needs (F3 is usually well below the top).
    const twice = this.twiceLagProducts;
    let c0 = 0;
    for (let i = 0; i <= order; i++) c0 += (a[i] as number) * (a[i] as number);
    for (let m = 1; m <= order; m++) {
      let sum = 0;
      for (let i = 0; i + m <= order; i++) sum += (a[i] as number) * (a[i + m] as number);
      twice[m] = 2 * sum;
    }
    gain[0] = this.envelopeAt(0, c0);
    gain[1] = this.envelopeAt(1, c0);
    const hzPerPoint = this.effectiveRate / 2 / points;
    let found = 0;
    for (let j = 1; j < points && found < 3; j++) {
      gain[j + 1] = this.envelopeAt(j + 1, c0);
      const gainHere = gain[j] as number;
      // The envelope is −ln |A|², so its peaks are minima of |A|². The logarithm is taken only near a minimum
      // (the margin covers its rounding), and the peak test is then made on the logarithms themselves.
      if (!(gainHere <= (gain[j - 1] as number) * NEAR_MINIMUM && gainHere <= (gain[j + 1] as number) * NEAR_MINIMUM)) {
        continue;
      }
      const here = -Math.log(gainHere);
      const left = -Math.log(gain[j - 1] as number);
      const right = -Math.log(gain[j + 1] as number);
      if (!(here > left && here >= right)) continue;
      const curvature = left - 2 * here + right;
      const offset = curvature < 0 ? (0.5 * (left - right)) / curvature : 0;
      const hz = (j + offset) * hzPerPoint;
      // A resonance is a sharp peak: the parabola through the log envelope falls by half its power (ln 2)
      // within ±bandwidth/2. Broad humps are the source spectrum or the ripple of a flat spectrum.
      const bandwidth = curvature < 0 ? 2 * Math.sqrt((2 * Math.LN2) / -curvature) * hzPerPoint : Infinity;
      if (hz < e.minFormantHz || bandwidth > e.maxBandwidthHz) continue;
      this.peaks[found++] = hz;
    }
    if (found < 3) return Number.NaN;
    const f = this.peaks;
    this.formants.set(f);
    return (0.5 * (f[0] as number) + 1.5 * (f[1] as number) + 2.5 * (f[2] as number)) / 8.75;
  }
}

/**
 * A running median of per-frame γ = ΔF / ΔF_ref with exponential forgetting, started from a prior at γ = 1.
 * The median ignores the frames whose formants were misread (one formant missed or split), and the
 * forgetting lets it follow a new speaker within {@link VOCAL_TRACT_ESTIMATION.memorySeconds}.
 */
export class VocalTractEstimator {
  private readonly weights: Float64Array;
  private readonly logMin: number;
  private readonly logStep: number;
  private total = 0;
  private current = 1;

  /** Starts at the prior (γ = 1). Weights are seconds of vowel audio. */
  constructor() {
    const e = VOCAL_TRACT_ESTIMATION;
    this.weights = new Float64Array(e.histogramBins);
    this.logMin = Math.log(e.gammaRange[0]);
    this.logStep = (Math.log(e.gammaRange[1]) - this.logMin) / e.histogramBins;
    this.reset();
  }

  /** Forgets every frame and returns to the prior (γ = 1). */
  reset(): void {
    const { priorSpread, priorSeconds } = VOCAL_TRACT_ESTIMATION;
    let sum = 0;
    for (let i = 0; i < this.weights.length; i++) {
      const logGamma = this.logMin + (i + 0.5) * this.logStep;
      this.weights[i] = Math.exp(-0.5 * (logGamma / priorSpread) ** 2);
      sum += this.weights[i] as number;
    }
    for (let i = 0; i < this.weights.length; i++) this.weights[i] = ((this.weights[i] as number) * priorSeconds) / sum;
    this.total = priorSeconds;
    this.current = 1;
  }

  /** The current estimate of γ. */
  get gamma(): number {
    return this.current;
  }

  /**
   * Adds one vowel frame's formant spacing and updates the estimate.
   *
   * @param spacingHz - ΔF of the frame in Hz; a non-finite value is ignored.
   * @param seconds - Vowel audio the frame stands for, in s (its hop, or more when only some frames are
   *   measured): its weight, and how far everything before it fades (with the memory time constant).
   */
  addSpacing(spacingHz: number, seconds: number): void {
    if (!Number.isFinite(spacingHz) || spacingHz <= 0 || !(seconds > 0)) return;
    const decay = Math.exp(-seconds / VOCAL_TRACT_ESTIMATION.memorySeconds);
    const weights = this.weights;
    for (let i = 0; i < weights.length; i++) weights[i] = (weights[i] as number) * decay;
    this.total *= decay;
    this.add(spacingHz / REFERENCE_FORMANT_SPACING_HZ, seconds);
    this.current = this.median();
  }

  private add(gamma: number, weight: number): void {
    const position = (Math.log(gamma) - this.logMin) / this.logStep;
    const bin = Math.min(this.weights.length - 1, Math.max(0, Math.floor(position)));
    this.weights[bin] = (this.weights[bin] as number) + weight;
    this.total += weight;
  }

  private median(): number {
    const half = this.total / 2;
    let below = 0;
    for (let i = 0; i < this.weights.length; i++) {
      const weight = this.weights[i] as number;
      if (below + weight >= half && weight > 0) {
        const within = (half - below) / weight;
        return Math.exp(this.logMin + (i + within) * this.logStep);
      }
      below += weight;
    }
    return 1;
  }
}
