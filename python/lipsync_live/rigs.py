"""Rig mapping tables, mirroring ``src/core/rigs.ts``: how each channel follows the three weights.

A channel is ``clamp01(bias + kiss*kiss + lipsClosed*lipsClosed + mouthOpen*mouthOpen)``; a missing
coefficient is 0. The tables are data, read from ``tables/rigs.json`` (a copy of ``src/core/tables/rigs.json``,
which the TypeScript package reads too, with a comment on every channel); ``tests/test_rigs.py`` still compares
them with the built TypeScript package when it is present.
"""

from __future__ import annotations

from types import MappingProxyType
from typing import Mapping, Union

import numpy as np

from .errors import LipSyncError
from .rules import clamp01
from .tables_data import load_table

#: Keys a channel mapping may hold.
MAPPING_KEYS = ("kiss", "lipsClosed", "mouthOpen", "bias")


_TABLE = load_table("rigs")

#: The paper's three blend shapes, one to one.
PAPER_RIG = _TABLE["paper"]
#: Apple ARKit mouth and jaw blend shapes that speech moves.
ARKIT_RIG = _TABLE["arkit"]
#: The 15 Oculus (Meta) OVR LipSync visemes.
OCULUS_RIG = _TABLE["oculus"]
#: The five VRM 1.0 mouth expressions (VRM 0.x calls them A I U E O).
VRM_RIG = _TABLE["vrm"]

#: Every built-in rig by name, in documentation order.
RIGS = MappingProxyType({"paper": PAPER_RIG, "arkit": ARKIT_RIG, "oculus": OCULUS_RIG, "vrm": VRM_RIG})
#: Every built-in rig name.
RIG_NAMES = tuple(RIGS)

RigLike = Union[str, Mapping[str, Mapping[str, float]]]


def resolve_rig(rig: RigLike) -> Mapping[str, Mapping[str, float]]:
    """A rig name to its table; a mapping passes through after validation.

    Raises:
        LipSyncError: (``invalid-rig``) for an unknown name or a bad coefficient.
    """
    if isinstance(rig, str):
        if rig not in RIGS:
            raise LipSyncError(f'unknown rig "{rig}"; expected one of {", ".join(RIG_NAMES)}', "invalid-rig")
        return RIGS[rig]
    if not isinstance(rig, Mapping):
        raise LipSyncError(f"a rig must be a rig name or a mapping, got {type(rig).__name__}", "invalid-rig")
    for channel, mapping in rig.items():
        if not isinstance(mapping, Mapping):
            raise LipSyncError(f'rig channel "{channel}" must be a mapping such as {{"mouthOpen": 1}}', "invalid-rig")
        for key, value in mapping.items():
            if key not in MAPPING_KEYS:
                raise LipSyncError(
                    f'rig channel "{channel}" has unknown key "{key}"; expected kiss, lipsClosed, mouthOpen or bias',
                    "invalid-rig",
                )
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not np.isfinite(value):
                raise LipSyncError(f'rig channel "{channel}" key "{key}" must be a finite number, got {value!r}', "invalid-rig")
    return rig


def evaluate_channel(mapping: Mapping[str, float], weights: np.ndarray) -> np.ndarray:
    """One channel over (..., 3) weights (kiss, lipsClosed, mouthOpen), clamped to [0, 1].

    The terms are added in the TypeScript order (bias, kiss, lipsClosed, mouthOpen) so that both
    implementations produce the same doubles.
    """
    weights = clamp01(weights)
    return clamp01(
        mapping.get("bias", 0)
        + mapping.get("kiss", 0) * weights[..., 0]
        + mapping.get("lipsClosed", 0) * weights[..., 1]
        + mapping.get("mouthOpen", 0) * weights[..., 2]
    )


def apply_rig(weights, rig: RigLike = "paper") -> dict:
    """Maps weights onto every channel of a rig.

    Args:
        weights: (3,) or (n, 3) kiss, lipsClosed, mouthOpen (clamped to [0, 1]; NaN counts as 0).
        rig: A built-in rig name or a custom mapping.

    Returns:
        Channel name -> value (a float for one frame, an (n,) array for several), in table order.
    """
    table = resolve_rig(rig)
    weights = np.asarray(weights, dtype=np.float64)
    out = {}
    for channel, mapping in table.items():
        value = evaluate_channel(mapping, weights)
        out[channel] = float(value) if value.ndim == 0 else value
    return out
