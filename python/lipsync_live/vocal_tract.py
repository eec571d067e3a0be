"""Automatic vocal-tract factor gamma, mirroring ``src/core/vocal-tract.ts``.

A uniform tube of length L closed at the glottis resonates at Fn = (2n - 1) c / 4L, so its formants are
spaced dF = c / 2L apart; a shorter vocal tract (a child, most women) spaces them further apart. Per frame
the first three formants come from a linear-prediction (LPC) envelope of the 0-5 kHz power spectrum, dF is
their least-squares spacing under Fn = (n - 1/2) dF, and gamma = dF / dF_ref. One frame's dF moves with the
vowel (F1 and F2 are articulation); its median over many vowels is the speaker's (F3 carries most weight).

The sums run in the TypeScript order (``np.cumsum`` adds strictly left to right, as the TypeScript loops
do), and the discrete steps (peak picking, histogram bins) are the same comparisons, so both engines pick
the same formants and bins.
"""

from __future__ import annotations

import math

import numpy as np

from .tables_data import load_table

#: The constants of the estimator, read from ``tables/vocal-tract.json`` (the same file as ``VOCAL_TRACT_ESTIMATION``
#: in TypeScript, ``src/core/tables/vocal-tract.json``):
#: ``analysisBandHz`` (Hz, top of the spectrum the formants are read from), ``lpcOrder``, ``preEmphasis``
#: (first-order coefficient), ``envelopePoints`` (the envelope is evaluated at this many + 1 points from 0 Hz
#: to the band's top), ``minFormantHz`` (Hz, lower peaks are the voice source), ``maxBandwidthHz`` (Hz, wider
#: peaks are not formants), ``speedOfSoundCmPerS`` (cm/s),
#: ``referenceLengthCm`` (cm, the vocal tract at gamma = 1), ``gammaRange`` (lowest and highest estimate),
#: ``histogramBins`` (bins over ln gamma), ``memorySeconds`` (s of accepted vowel frames), ``priorSeconds``
#: (s of accepted vowel frames the prior at gamma = 1 weighs at the start), ``priorSpread`` (its standard
#: deviation in ln gamma).
VOCAL_TRACT_ESTIMATION = load_table("vocal-tract")

#: Formant spacing of the reference vocal tract, in Hz (c / 2L).
REFERENCE_FORMANT_SPACING_HZ = VOCAL_TRACT_ESTIMATION["speedOfSoundCmPerS"] / (
    2 * VOCAL_TRACT_ESTIMATION["referenceLengthCm"]
)


#: Running sums of the autocorrelation (its columns are padded with zeros to a multiple of this).
_LANES = 4


def _minus_log(value: float) -> float:
    # -Math.log(value): +inf at 0 and NaN below, where math.log raises.
    if value > 0:
        return -math.log(value)
    return math.inf if value == 0 else math.nan


class FormantSpacing:
    """Reads the first three formants of one frame from its power spectrum and returns their spacing.

    One instance per sample rate and transform length.

    Args:
        bin_hz: Spacing of the spectrum's bins in Hz (sample rate / transform length).
        bins: Number of bins the spectrum has (transform length / 2).
        order: LPC order; default the table's ``lpcOrder``.
        band_hz: Top of the spectrum the formants are read from, in Hz; default the table's ``analysisBandHz``.
    """

    def __init__(self, bin_hz: float, bins: int, order: int | None = None, band_hz: float | None = None) -> None:
        e = VOCAL_TRACT_ESTIMATION
        order = e["lpcOrder"] if order is None else order
        band_hz = e["analysisBandHz"] if band_hz is None else band_hz
        #: LPC order in use.
        self.order = order
        #: Highest spectrum bin read (the analysis band's top); the caller's spectrum must reach it.
        self.top_bin = max(order + 1, min(bins - 1, math.floor(band_hz / bin_hz)))
        top = self.top_bin
        #: The first three formants of the last frame that had three, in Hz.
        self.formants = [0.0, 0.0, 0.0]
        # Bins 0 ... top of a power spectrum are, by Wiener-Khinchin, the autocorrelation of the signal
        # low-passed at top * bin_hz and sampled at twice that rate: LPC on them models only the formant region.
        self._effective_rate = 2 * top * bin_hz
        pre = e["preEmphasis"]
        # cos(pi (top - k) m / top) = (-1)^m cos(pi k m / top): bins k and top - k share a cosine, added for even
        # lags and subtracted for odd ones, which halves the products of the autocorrelation.
        columns = (top >> 1) + 1
        # Zero columns up to a multiple of _LANES: the sums run in _LANES interleaved parts, as in TypeScript.
        padded = -(-columns // _LANES) * _LANES
        cosines = np.zeros((order + 1, padded))
        emphasis = np.empty(top + 1)
        for k in range(top + 1):
            omega = (math.pi * k) / top
            endpoint = 0.5 if k in (0, top) else 1
            emphasis[k] = endpoint * (1 + pre * pre - 2 * pre * math.cos(omega))
            if k < columns:
                for m in range(order + 1):
                    cosines[m, k] = math.cos(omega * m)
        self._cosines = cosines
        self._emphasis = emphasis
        # The partner of each column, top - k (the middle bin of an even top is its own partner).
        self._columns = columns
        self._low_bins = np.arange(columns)
        self._high_bins = top - self._low_bins
        self._middle = columns - 1 if 2 * (columns - 1) == top else None
        self._odd_lags = (np.arange(order + 1) & 1).astype(bool)
        self._folds = np.zeros((order + 1, padded))
        points = e["envelopePoints"]
        # Only points 0 ... points/2 are summed: cos(pi (points - j) m / points) = (-1)^m cos(pi j m / points) mirrors
        # the rest.
        half = points >> 1
        envelope_cos = np.empty((half + 1, order + 1))
        for j in range(half + 1):
            for m in range(order + 1):
                envelope_cos[j, m] = math.cos((math.pi * j * m) / points)
        self._envelope_cos = envelope_cos

    def measure(self, power) -> float:
        """The least-squares formant spacing of one frame, dF = sum (n - 1/2) Fn / sum (n - 1/2)^2 over
        F1-F3, in Hz, or NaN when the envelope has fewer than three peaks above the voice source.

        Args:
            power: Power spectrum of the frame (any scale), bins 0 ... :attr:`top_bin` at least.
        """
        e = VOCAL_TRACT_ESTIMATION
        order = self.order
        top = self.top_bin
        weighted = np.asarray(power[: top + 1], dtype=np.float64) * self._emphasis
        # Folded as in TypeScript: column k < top - k holds the pair's sum (even lags) and difference (odd lags).
        low = weighted[self._low_bins]
        high = weighted[self._high_bins]
        even_fold = low + high
        odd_fold = low - high
        if self._middle is not None:
            even_fold[self._middle] = odd_fold[self._middle] = low[self._middle]
        folds = self._folds
        folds[:, : self._columns] = np.where(self._odd_lags[:, None], odd_fold, even_fold)
        # Four running sums over the columns k = 0, 1, 2, 3 mod 4, each left to right, then (s0 + s1) + (s2 + s3).
        terms = (folds * self._cosines).reshape(order + 1, -1, _LANES)
        lanes = np.cumsum(terms, axis=1)[:, -1, :]
        r = ((lanes[:, 0] + lanes[:, 1]) + (lanes[:, 2] + lanes[:, 3])).tolist()
        r0 = r[0]
        if not (r0 > 0) or not math.isfinite(r0):
            return math.nan
        # Levinson-Durbin; a white-noise floor of 1e-9 of the power keeps the recursion stable.
        a = [0.0] * (order + 1)
        a[0] = 1.0
        error = r0 * (1 + 1e-9)
        for i in range(1, order + 1):
            acc = r[i]
            for j in range(1, i):
                acc += a[j] * r[i - j]
            reflection = -acc / error
            before = a[:]
            for j in range(1, i):
                a[j] = before[j] + reflection * before[i - j]
            a[i] = reflection
            error *= 1 - reflection * reflection
            if not (error > 0):
                return math.nan
        # |A(e^iw)|^2 = c0 + 2 sum c_m cos(m w) with c_m = sum a_i a_(i+m), summed left to right as in TS.
        c0 = 0.0
        for i in range(order + 1):
            c0 += a[i] * a[i]
        twice = [0.0] * (order + 1)
        for m in range(1, order + 1):
            total = 0.0
            for i in range(order + 1 - m):
                total += a[i] * a[i + m]
            twice[m] = 2 * total
        # Even and odd lags summed apart, left to right (the even sum from c0), up to the middle point; the points
        # above are the difference of their mirror point's two sums.
        terms = np.array(twice) * self._envelope_cos
        terms[:, 0] = c0
        even = np.cumsum(terms[:, 0::2], axis=1)[:, -1]
        odd = np.cumsum(terms[:, 1::2], axis=1)[:, -1]
        points = e["envelopePoints"]
        gains = (even + odd).tolist() + (even - odd)[points - (points >> 1) - 1 :: -1].tolist()
        envelope = [_minus_log(value) for value in gains]
        hz_per_point = self._effective_rate / 2 / points
        found = 0
        # Peaks of this frame: copied to `formants` only when there are three.
        peaks = [0.0, 0.0, 0.0]
        j = 1
        while j < points and found < 3:
            here = envelope[j]
            left = envelope[j - 1]
            right = envelope[j + 1]
            if here > left and here >= right:
                curvature = left - 2 * here + right
                offset = (0.5 * (left - right)) / curvature if curvature < 0 else 0
                hz = (j + offset) * hz_per_point
                # A resonance is a sharp peak: the parabola through the log envelope falls by half its power
                # (ln 2) within +-bandwidth/2. Broad humps are the source spectrum or a flat spectrum's ripple.
                bandwidth = 2 * math.sqrt((2 * math.log(2)) / -curvature) * hz_per_point if curvature < 0 else math.inf
                if hz >= e["minFormantHz"] and bandwidth <= e["maxBandwidthHz"]:
                    peaks[found] = hz
                    found += 1
            j += 1
        if found < 3:
            return math.nan
        self.formants = peaks
        return (0.5 * peaks[0] + 1.5 * peaks[1] + 2.5 * peaks[2]) / 8.75


class VocalTractEstimator:
    """A running median of per-frame gamma = dF / dF_ref with exponential forgetting, started from a prior at gamma = 1.

    The median ignores the frames whose formants were misread (one formant missed or split), and the
    forgetting lets it follow a new speaker within ``VOCAL_TRACT_ESTIMATION["memorySeconds"]``. Weights are
    seconds of vowel audio.
    """

    def __init__(self) -> None:
        e = VOCAL_TRACT_ESTIMATION
        self._weights = np.zeros(e["histogramBins"])
        self._log_min = math.log(e["gammaRange"][0])
        self._log_step = (math.log(e["gammaRange"][1]) - self._log_min) / e["histogramBins"]
        self._total = 0.0
        self._current = 1.0
        self.reset()

    def reset(self) -> None:
        """Forgets every frame and returns to the prior (gamma = 1)."""
        spread = VOCAL_TRACT_ESTIMATION["priorSpread"]
        prior_seconds = VOCAL_TRACT_ESTIMATION["priorSeconds"]
        weights = self._weights
        total = 0.0
        for i in range(weights.shape[0]):
            log_gamma = self._log_min + (i + 0.5) * self._log_step
            weights[i] = math.exp(-0.5 * (log_gamma / spread) ** 2)
            total += weights[i]
        for i in range(weights.shape[0]):
            weights[i] = (weights[i] * prior_seconds) / total
        self._total = prior_seconds
        self._current = 1.0

    @property
    def gamma(self) -> float:
        """The current estimate of gamma."""
        return self._current

    def add_spacing(self, spacing_hz: float, seconds: float) -> None:
        """Adds one vowel frame's formant spacing dF in Hz and updates the estimate; a non-finite value is ignored.

        Args:
            spacing_hz: dF of the frame in Hz.
            seconds: Vowel audio the frame stands for, in s (its hop, or more when only some frames are measured):
                its weight, and how far everything before it fades (with the memory time constant).
        """
        if not math.isfinite(spacing_hz) or spacing_hz <= 0 or not (seconds > 0):
            return
        decay = math.exp(-seconds / VOCAL_TRACT_ESTIMATION["memorySeconds"])
        self._weights *= decay
        self._total *= decay
        self._add(spacing_hz / REFERENCE_FORMANT_SPACING_HZ, seconds)
        self._current = self._median()

    def _add(self, gamma: float, weight: float) -> None:
        position = (math.log(gamma) - self._log_min) / self._log_step
        index = min(self._weights.shape[0] - 1, max(0, math.floor(position)))
        self._weights[index] = self._weights[index] + weight
        self._total += weight

    def _median(self) -> float:
        half = self._total / 2
        below = 0.0
        for i, weight in enumerate(self._weights.tolist()):
            if below + weight >= half and weight > 0:
                within = (half - below) / weight
                return math.exp(self._log_min + (i + within) * self._log_step)
            below += weight
        return 1.0
