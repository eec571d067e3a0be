"""The vowel stage, mirroring ``src/core/vowels.ts``: five weights a i u e o per frame.

A nearest-prototype rule in the plane of the first two formants divided by the vocal-tract factor gamma, with the
frame's rounding as a third coordinate: on a speech frame (gate >= ``measureGate``) F1 and F2 come from the LPC envelope
(:class:`FormantTracker`); each class gets exp(-d^2 / T) with
d^2 = (ln F1/gamma F1p)^2 + (ln F2/gamma F2p)^2 + w (r - r_p)^2 (r clamped to ``roundingRange``), normalised over the
five (the mix), which
follows with the vowel attack/release; other frames keep it. The weights are the mix times the voiced level, which
follows its target with the model's attack/release. The constants are ``tables/vowels.json``, shared with TypeScript.
"""

from __future__ import annotations

import math

import numpy as np

from .jsmath import js_max, js_min, js_round
from .tables_data import load_table
from .vocal_tract import VOCAL_TRACT_ESTIMATION, FormantSpacing

#: The vowel stage's constants, read from ``tables/vowels.json`` (``VOWEL_TUNING`` in TypeScript): ``prototypes``
#: (per class ``f1Hz``, ``f2Hz`` at gamma = 1 and ``rounding``), ``roundingWeight``, ``roundingRange``, ``temperature``
#: (in units of d^2),
#: ``attackMs`` and ``releaseMs`` (ms, the mix's time constants), ``levelGain`` and ``paperLevelGain`` (the voiced
#: level's gain under each model),
#: ``measureGate`` (0-1), ``narrowBandLpcOrder`` (below 10 kHz, and for band-limited voices), ``bandLimitHz`` (Hz),
#: ``bandLimitedBelowDb`` (dB) and ``bandRatioSeconds`` (s).
VOWEL_TUNING = load_table("vowels")

#: The five vowel classes, in the order of the VRM expressions ``aa ih ou ee oh``.
VOWEL_NAMES = ("a", "i", "u", "e", "o")

#: Length of the vowel stage's own window under the paper model, in s (the default model's 16 ms).
PAPER_VOWEL_WINDOW_S = 0.016

_PROTOTYPES = [
    (
        math.log(VOWEL_TUNING["prototypes"][name]["f1Hz"]),
        math.log(VOWEL_TUNING["prototypes"][name]["f2Hz"]),
        VOWEL_TUNING["prototypes"][name]["rounding"],
    )
    for name in VOWEL_NAMES
]


def _clamp01(value: float) -> float:
    # JavaScript's clamp01: NaN becomes 0.
    return 1.0 if value > 1 else (value if value > 0 else 0.0)


class FormantTracker:
    """The formants of the speech frames, as ``FormantTracker`` in TypeScript: an LPC reader of 0-5 kHz on wideband
    audio, a lower-order reader of 0 ... ``bandLimitHz`` below 10 kHz and for telephone-band audio at a wideband rate
    (found by the running band ratio). The default model's kiss and the vowel stage share one per frame.

    Args:
        sample_rate: Sample rate in Hz.
        fft_size: Transform length of the power spectra passed to :meth:`measure`.
    """

    def __init__(self, sample_rate: float, fft_size: int) -> None:
        t = VOWEL_TUNING
        bin_hz = sample_rate / fft_size
        # Below 10 kHz the formant band stops at Nyquist, under the estimator's 5 kHz: fewer formants, fewer poles.
        narrow = sample_rate < 2 * VOCAL_TRACT_ESTIMATION["analysisBandHz"]
        order = t["narrowBandLpcOrder"] if narrow else VOCAL_TRACT_ESTIMATION["lpcOrder"]
        self._wide = FormantSpacing(bin_hz, fft_size >> 1, order)
        # Telephone-band audio played at a wideband rate is read with the narrow reader once the band ratio says so.
        self._narrow = None if narrow else FormantSpacing(bin_hz, fft_size >> 1, t["narrowBandLpcOrder"], t["bandLimitHz"])
        self._band_top_bin = min((fft_size >> 1) - 1, js_round(VOCAL_TRACT_ESTIMATION["analysisBandHz"] / bin_hz))
        self._band_limit_bin = min(self._band_top_bin, js_round(t["bandLimitHz"] / bin_hz))
        #: Highest spectrum bin the formant reading needs.
        self.top_bin = max(self._wide.top_bin, self._band_top_bin)
        self._band_ratio_db = 0.0
        self._band_rate = 1.0
        #: Whether the last :meth:`measure` read this frame's formants.
        self.fresh = False
        #: The formant spacing the full reader returned for the frame of the last :meth:`measure`, in Hz (NaN when it
        #: found fewer than three formants), or None when that frame was not read with it (not speech, or read as
        #: band-limited). A reader of the same order and band would return the same number for that frame.
        self.wide_spacing: float | None = None

    @property
    def wide_reader(self) -> FormantSpacing:
        """The full 0-5 kHz reader (order 8 and Nyquist below 10 kHz): its ``order`` and ``top_bin``."""
        return self._wide

    @property
    def band_ratio(self) -> float:
        """The running level of ``bandLimitHz`` ... 5 kHz against 0 ... ``bandLimitHz`` on speech frames, in dB."""
        return self._band_ratio_db

    @property
    def band_limited(self) -> bool:
        """Whether the voice is read as band-limited (nothing above ``bandLimitHz``), with the narrow-band reader."""
        return self._narrow is not None and self._band_ratio_db < VOWEL_TUNING["bandLimitedBelowDb"]

    @property
    def formants(self):
        """F1, F2, F3 in Hz of the last frame that gave three formants, from the reader in use (all 0 before any)."""
        return self._narrow.formants if self.band_limited else self._wide.formants

    def set_hop(self, hop_seconds: float) -> None:
        """Sets the hop (the band ratio's time step)."""
        self._band_rate = 1 - math.exp(-hop_seconds / VOWEL_TUNING["bandRatioSeconds"])

    def reset(self) -> None:
        """Forgets the band ratio."""
        self._band_ratio_db = 0.0
        self.fresh = False
        self.wide_spacing = None

    def measure(self, power, voicing: float) -> bool:
        """Reads one frame's formants when ``voicing`` (0-1) is at least ``measureGate``; returns :attr:`fresh`."""
        self.fresh = False
        self.wide_spacing = None
        if voicing < VOWEL_TUNING["measureGate"]:
            return False
        if self._narrow is not None:
            # Summed bin by bin in order, as the TypeScript loops do.
            low = float(np.cumsum(power[1 : self._band_limit_bin])[-1]) if self._band_limit_bin > 1 else 0.0
            high = float(np.cumsum(power[self._band_limit_bin : self._band_top_bin + 1])[-1])
            ratio = 10 * math.log10((high + 1e-30) / (low + 1e-30))
            self._band_ratio_db += (ratio - self._band_ratio_db) * self._band_rate
        reader = self._narrow if self.band_limited else self._wide
        spacing = reader.measure(power)
        if reader is self._wide:
            self.wide_spacing = spacing
        self.fresh = math.isfinite(spacing)
        return self.fresh


class VowelEstimator:
    """The vowel stage's state; it must see the frames in order.

    Args:
        sample_rate: Sample rate in Hz.
        fft_size: Transform length of the power spectra passed to :meth:`analyse`.
        tracker: A :class:`FormantTracker` the caller measures every frame before :meth:`analyse` (the default model
            shares its own); default a new one, measured by :meth:`analyse`.
    """

    def __init__(self, sample_rate: float, fft_size: int, tracker: "FormantTracker | None" = None) -> None:
        self._owns_tracker = tracker is None
        #: The formant reader (the estimator's own or its owner's).
        self.tracker = tracker if tracker is not None else FormantTracker(sample_rate, fft_size)
        #: Highest spectrum bin the formant reading needs.
        self.top_bin = self.tracker.top_bin
        self._mix = [0.0] * len(VOWEL_NAMES)
        self._level = 0.0
        self._mix_attack = self._mix_release = 1.0
        self._level_attack = self._level_release = 1.0

    @property
    def band_ratio(self) -> float:
        """The tracker's running band ratio in dB."""
        return self.tracker.band_ratio

    @property
    def band_limited(self) -> bool:
        """Whether the voice is read as band-limited."""
        return self.tracker.band_limited

    def set_rates(self, hop_seconds: float, level_attack: float, level_release: float) -> None:
        """Sets the mix's own attack/release per hop (from the table) and the voiced level's rates (0-1 per frame)."""
        if self._owns_tracker:
            self.tracker.set_hop(hop_seconds)
        self._mix_attack = 1 - math.exp(-hop_seconds / (VOWEL_TUNING["attackMs"] / 1000))
        self._mix_release = 1 - math.exp(-hop_seconds / (VOWEL_TUNING["releaseMs"] / 1000))
        self._level_attack = level_attack
        self._level_release = level_release

    def reset(self) -> None:
        """Forgets the mix and the level (all weights 0)."""
        self._mix = [0.0] * len(VOWEL_NAMES)
        self._level = 0.0
        if self._owns_tracker:
            self.tracker.reset()

    def mean_over(self, values: dict) -> float:
        """The mix's mean of one value per vowel class (``values`` by name a i u e o): the sum of share x value
        (0 before any speech frame gave formants)."""
        mean = 0.0
        for c, name in enumerate(VOWEL_NAMES):
            mean += self._mix[c] * values[name]
        return mean

    def analyse(self, power, gamma: float, rounding: float, level_target: float, voicing: float) -> tuple:
        """Analyses one frame and returns its five weights (a, i, u, e, o).

        Args:
            power: Power spectrum of the frame (any scale), bins 0 ... :attr:`top_bin` at least.
            gamma: The vocal-tract factor in use.
            rounding: The frame's rounding in kiss units (0 where kiss starts, 1 full, below 0 spread: the default
                model's rounding score over its span, unclamped; under the paper model its kiss weight).
            level_target: The voiced level this frame calls for (0-1).
            voicing: How surely the frame is speech (0-1); formants are read when it is at least ``measureGate`` (by
                the estimator's own tracker; a shared one was measured by its owner).
        """
        t = VOWEL_TUNING
        fresh = self.tracker.measure(power, voicing) if self._owns_tracker else self.tracker.fresh
        if fresh:
            f = self.tracker.formants
            log_f1 = math.log(f[0] / gamma)
            log_f2 = math.log(f[1] / gamma)
            lowest, highest = t["roundingRange"]
            r = js_min(highest, js_max(lowest, rounding))
            distances = []
            for p_f1, p_f2, p_rounding in _PROTOTYPES:
                d1 = log_f1 - p_f1
                d2 = log_f2 - p_f2
                dr = r - p_rounding
                distances.append(d1 * d1 + d2 * d2 + t["roundingWeight"] * dr * dr)
            nearest = min(distances)
            # Relative to the nearest class, so the exponentials cannot all underflow.
            shares = [math.exp(-(d - nearest) / t["temperature"]) for d in distances]
            total = 0.0
            for share in shares:
                total += share
            mixed = 0.0
            for c, share in enumerate(shares):
                share /= total
                now = self._mix[c]
                self._mix[c] = now + (share - now) * (self._mix_attack if share > now else self._mix_release)
                mixed += self._mix[c]
            # A rising share moves faster than a falling one: rescaled, the five always split the level exactly.
            self._mix = [m / mixed for m in self._mix]
        rate = self._level_attack if level_target > self._level else self._level_release
        self._level += (level_target - self._level) * rate
        level = _clamp01(self._level)
        return tuple(_clamp01(m * level) for m in self._mix)


class PaperVowels:
    """The vowel stage on the paper model's path (opt-in, ``vowels=True``), as ``PaperVowels`` in TypeScript: the
    newest 16 ms of each frame's audio with its own Hann window and transform; the voiced level is the paper's
    mouthOpen times ``paperLevelGain`` (clamped) and gamma the preset's.

    Args:
        sample_rate: Sample rate in Hz.
        history_length: Samples each frame's block holds (the paper's fftSize); the window is at most this long.
        hop_seconds: Hop between frames in s.
    """

    def __init__(self, sample_rate: float, history_length: int, hop_seconds: float) -> None:
        length = max(16, min(history_length, js_round(sample_rate * PAPER_VOWEL_WINDOW_S)))
        size = 32
        while size < length:
            size *= 2
        self._length = length
        self._size = size
        n = np.arange(length, dtype=np.float64)
        self._window = 0.5 - 0.5 * np.cos((2 * np.pi * (n + 0.5)) / length)
        self.estimator = VowelEstimator(sample_rate, size)
        self.estimator.set_rates(hop_seconds, 1.0, 1.0)

    def set_hop(self, hop_seconds: float) -> None:
        """Sets the hop (the vowel mix's time steps)."""
        self.estimator.set_rates(hop_seconds, 1.0, 1.0)

    def stages(self, blocks: np.ndarray, weights: np.ndarray, gamma: float) -> np.ndarray:
        """(frames, 5) vowel weights for (frames, history_length) blocks and the paper's (frames, 3) weights."""
        tail = np.asarray(blocks, dtype=np.float64)[:, blocks.shape[1] - self._length :]
        tail = np.where(np.isfinite(tail), tail, 0.0) * self._window
        spectrum = np.fft.rfft(tail, n=self._size, axis=-1)[..., : self._size >> 1]
        power = (spectrum.real * spectrum.real + spectrum.imag * spectrum.imag) * (4 / (self._length * self._length))
        out = np.empty((power.shape[0], len(VOWEL_NAMES)))
        gain = VOWEL_TUNING["paperLevelGain"]
        for index in range(power.shape[0]):
            kiss, _closed, mouth_open = (float(v) for v in weights[index])
            level = _clamp01(_clamp01(mouth_open) * gain)
            out[index] = self.estimator.analyse(power[index], gamma, _clamp01(kiss), level, level)
        return out
