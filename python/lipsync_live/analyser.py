"""A numpy model of the Web Audio AnalyserNode's frequency analysis (``src/core/analyser.ts``).

1. Blackman window (alpha = 0.16) over the most recent fftSize samples;
2. real FFT, magnitude scaled by 1/fftSize: |X[k]|;
3. temporal smoothing on linear magnitude: X^[k] = tau * X^_prev[k] + (1 - tau) * |X[k]|;
4. dB: Y[k] = 20 log10 X^[k] (-inf for an exact zero, never NaN).
"""

from __future__ import annotations

import numpy as np

from .errors import LipSyncError
from .options import assert_fft_size


def blackman_window(length: int, alpha: float = 0.16) -> np.ndarray:
    """The AnalyserNode's periodic Blackman window (divides by N, not N - 1).

    Args:
        length: Window length N in samples (the analyser's fftSize).
        alpha: Blackman alpha; default 0.16, the value the Web Audio spec fixes.

    Returns:
        float64 array of N coefficients.
    """
    a0 = 0.5 * (1 - alpha)
    a1 = 0.5
    a2 = 0.5 * alpha
    phase = (2 * np.pi * np.arange(length, dtype=np.float64)) / length
    return a0 - a1 * np.cos(phase) + a2 * np.cos(2 * phase)


class SpectrumAnalyser:
    """The analyser with its smoothing state; one call to :meth:`analyse` is one spec "computation".

    Args:
        fft_size: Transform length in samples, a power of two in 32 ... 32768; default 2048.
        smoothing_time_constant: Tau in [0, 1]; default 0.8 (the spec's default).
    """

    def __init__(self, fft_size: int = 2048, smoothing_time_constant: float = 0.8) -> None:
        assert_fft_size(fft_size)
        if not (0 <= smoothing_time_constant <= 1):
            raise LipSyncError(
                f"smoothing_time_constant must be a number in [0, 1] (got {smoothing_time_constant!r})"
            )
        self.fft_size = int(fft_size)
        #: Number of frequency bins, fftSize / 2 (bin k is centred on k * fs / fftSize Hz).
        self.frequency_bin_count = self.fft_size >> 1
        #: Tau in [0, 1]; may change between calls.
        self.smoothing_time_constant = float(smoothing_time_constant)
        self.window = blackman_window(self.fft_size)
        #: X^[k], the smoothed linear magnitudes carried between analyses.
        self.smoothed = np.zeros(self.frequency_bin_count)

    def reset(self) -> None:
        """Forgets the smoothing state, as a newly created AnalyserNode."""
        self.smoothed = np.zeros(self.frequency_bin_count)

    def magnitudes(self, blocks: np.ndarray) -> np.ndarray:
        """|X[k]| / fftSize of each block, before smoothing.

        Args:
            blocks: (frames, fftSize) samples, oldest first in each row.

        Returns:
            (frames, fftSize / 2) float64 magnitudes.
        """
        spectrum = np.fft.rfft(np.asarray(blocks, dtype=np.float64) * self.window, axis=-1)
        spectrum = spectrum[..., : self.frequency_bin_count]
        re = spectrum.real
        im = spectrum.imag
        return np.sqrt(re * re + im * im) * (1 / self.fft_size)

    def smooth(self, magnitudes: np.ndarray) -> np.ndarray:
        """Runs the smoothing over frames in order, updating the carried state.

        Args:
            magnitudes: (frames, bins) from :meth:`magnitudes`.

        Returns:
            (frames, bins) smoothed magnitudes X^[k], one row per frame.
        """
        tau = self.smoothing_time_constant
        keep = 1 - tau
        out = np.empty_like(magnitudes)
        state = self.smoothed
        with np.errstate(over="ignore", invalid="ignore"):
            for index in range(magnitudes.shape[0]):
                state = tau * state + keep * magnitudes[index]
                if not np.isfinite(state).all():
                    # The spec resets a non-finite smoothing state so that one bad block cannot poison the rest.
                    state = np.where(np.isfinite(state), state, 0.0)
                out[index] = state
        self.smoothed = state.copy()
        return out

    @staticmethod
    def decibels(smoothed: np.ndarray) -> np.ndarray:
        """Y[k] = 20 log10 X^[k] in dB, -inf where X^[k] is exactly 0."""
        with np.errstate(divide="ignore"):
            return 20 * np.log10(smoothed)

    def analyse(self, block) -> np.ndarray:
        """Analyses one block of fftSize samples and returns its dB spectrum (fftSize / 2 values)."""
        block = np.asarray(block, dtype=np.float64).reshape(1, self.fft_size)
        return self.decibels(self.smooth(self.magnitudes(block)))[0]
