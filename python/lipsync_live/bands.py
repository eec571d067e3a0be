"""Band edges, sensitivity scaling and band energies of Llorach et al. (2016), ``src/core/bands.ts``."""

from __future__ import annotations

from typing import Sequence

import numpy as np

from .jsmath import js_round


def band_bins(edges_hz: Sequence[float], vocal_tract: float, fft_size: int, sample_rate: float) -> np.ndarray:
    """Band edges in Hz to FFT bin indices, eq. (5) as the authors coded it.

    ``round(f * gamma * bins / (fs / 2))`` with ``bins = fftSize / 2``, clamped to [0, bins];
    band m covers bins [out[m], out[m + 1]).

    Args:
        edges_hz: Increasing band edges in Hz at gamma = 1.
        vocal_tract: Gamma, the vocal-tract length factor that scales every edge.
        fft_size: Transform length in samples.
        sample_rate: Sample rate in Hz.
    """
    bins = int(fft_size) >> 1
    nyquist = sample_rate / 2
    return np.array(
        [min(bins, max(0, js_round((edge * vocal_tract * bins) / nyquist))) for edge in edges_hz], dtype=np.int64
    )


def apply_sensitivity(decibels: np.ndarray, sensitivity: float) -> np.ndarray:
    """Eq. (3): Y^[k] = delta + (Y[k] + 20) / 140 (-inf stays -inf)."""
    return sensitivity + (np.asarray(decibels, dtype=np.float64) + 20) / 140


def band_energies(processed: np.ndarray, bins: Sequence[int]) -> np.ndarray:
    """Eq. (6) as the authors coded it: E[m] = sum of max(0, Y^[j]) / (end - start) over band m.

    The sum runs bin by bin in order (a cumulative sum), as the TypeScript loop does, so both
    engines add the same numbers in the same order. An empty band has energy 0.

    Args:
        processed: (..., bins) sensitivity-scaled spectra.
        bins: Bin index per band edge, from :func:`band_bins`.

    Returns:
        (..., len(bins) - 1) energies.
    """
    processed = np.asarray(processed, dtype=np.float64)
    positive = np.where(processed > 0, processed, 0.0)
    out = np.zeros(processed.shape[:-1] + (len(bins) - 1,))
    for m in range(len(bins) - 1):
        start = int(bins[m])
        end = int(bins[m + 1])
        if end > start:
            out[..., m] = np.cumsum(positive[..., start:end], axis=-1)[..., -1] / (end - start)
    return out
