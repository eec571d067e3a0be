"""The rules of Llorach et al. (2016), eqs. (7)-(9), vectorised (``src/core/rules.ts``)."""

from __future__ import annotations

import numpy as np

#: Column order of every weight array in this package.
WEIGHT_NAMES = ("kiss", "lipsClosed", "mouthOpen")


def clamp01(values):
    """Clamps to [0, 1]; NaN becomes 0."""
    values = np.asarray(values, dtype=np.float64)
    return np.where(values > 1, 1.0, np.where(values > 0, values, 0.0))


def paper_rules(energies: np.ndarray) -> np.ndarray:
    """The three weights from band energies E[0..3], each clipped to [0, 1] after the multiplication.

    - kiss = (0.5 - E[2]) * 2, times 5 * E[1] when E[1] < 0.2;
    - lipsClosed = 3 * E[3];
    - mouthOpen = 0.8 * (E[1] - E[3]).

    Args:
        energies: (..., 4) band energies.

    Returns:
        (..., 3) weights: kiss, lipsClosed, mouthOpen.
    """
    energies = np.asarray(energies, dtype=np.float64)
    e1 = energies[..., 1]
    e2 = energies[..., 2]
    e3 = energies[..., 3]
    kiss = (0.5 - e2) * 2
    kiss = np.where(e1 < 0.2, kiss * (e1 * 5), kiss)
    return np.stack([clamp01(kiss), clamp01(e3 * 3), clamp01(e1 * 0.8 - e3 * 0.8)], axis=-1)
