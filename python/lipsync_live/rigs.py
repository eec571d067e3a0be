"""Rig mapping tables, mirroring ``src/core/rigs.ts``: how each channel follows the three weights.

A channel is ``clamp01(bias + kiss*kiss + lipsClosed*lipsClosed + mouthOpen*mouthOpen)``; a missing
coefficient is 0. The tables are data, in the TypeScript order; ``tests/test_rigs.py`` compares them
with the built TypeScript package when it is present.
"""

from __future__ import annotations

from types import MappingProxyType
from typing import Mapping, Union

import numpy as np

from .errors import LipSyncError
from .rules import clamp01

#: Keys a channel mapping may hold.
MAPPING_KEYS = ("kiss", "lipsClosed", "mouthOpen", "bias")


def _rig(**channels) -> Mapping[str, Mapping[str, float]]:
    return MappingProxyType({name: MappingProxyType(mapping) for name, mapping in channels.items()})


#: The paper's three blend shapes, one to one.
PAPER_RIG = _rig(kiss={"kiss": 1}, lipsClosed={"lipsClosed": 1}, mouthOpen={"mouthOpen": 1})

#: Apple ARKit mouth and jaw blend shapes that speech moves.
ARKIT_RIG = _rig(
    jawOpen={"mouthOpen": 0.7},
    mouthClose={"lipsClosed": 0.3},
    mouthFunnel={"kiss": 0.5, "mouthOpen": 0.2},
    mouthPucker={"kiss": 0.8, "mouthOpen": -0.2},
    mouthPressLeft={"lipsClosed": 0.6},
    mouthPressRight={"lipsClosed": 0.6},
    mouthRollLower={"lipsClosed": 0.4},
    mouthRollUpper={"lipsClosed": 0.25},
    mouthLowerDownLeft={"mouthOpen": 0.3, "lipsClosed": -0.3},
    mouthLowerDownRight={"mouthOpen": 0.3, "lipsClosed": -0.3},
    mouthUpperUpLeft={"mouthOpen": 0.2, "lipsClosed": -0.2},
    mouthUpperUpRight={"mouthOpen": 0.2, "lipsClosed": -0.2},
    mouthStretchLeft={"mouthOpen": 0.15, "kiss": -0.3},
    mouthStretchRight={"mouthOpen": 0.15, "kiss": -0.3},
)

#: The 15 Oculus (Meta) OVR LipSync visemes.
OCULUS_RIG = _rig(
    viseme_sil={"bias": 1, "kiss": -2, "lipsClosed": -2, "mouthOpen": -2},
    viseme_PP={"lipsClosed": 0.6, "mouthOpen": -0.5},
    viseme_FF={"lipsClosed": 0.5, "kiss": -0.3},
    viseme_TH={"lipsClosed": 0.2, "mouthOpen": 0.15},
    viseme_DD={"mouthOpen": 0.3, "kiss": -0.2},
    viseme_kk={"mouthOpen": 0.25, "kiss": -0.2},
    viseme_CH={"lipsClosed": 0.4, "kiss": 0.3},
    viseme_SS={"lipsClosed": 0.7, "kiss": -0.4, "mouthOpen": -0.2},
    viseme_nn={"mouthOpen": 0.2, "lipsClosed": 0.1},
    viseme_RR={"kiss": 0.35, "mouthOpen": 0.1},
    viseme_aa={"mouthOpen": 1, "kiss": -0.6},
    viseme_E={"mouthOpen": 0.5, "lipsClosed": 0.3, "kiss": -0.4},
    viseme_I={"lipsClosed": 0.5, "mouthOpen": 0.2, "kiss": -0.5},
    viseme_O={"kiss": 0.7, "mouthOpen": 0.5},
    viseme_U={"kiss": 1, "mouthOpen": -0.4},
)

#: The five VRM 1.0 mouth expressions (VRM 0.x calls them A I U E O).
VRM_RIG = _rig(
    aa={"mouthOpen": 1, "kiss": -0.6},
    ih={"lipsClosed": 0.5, "kiss": -0.5},
    ou={"kiss": 0.9, "mouthOpen": -0.3},
    ee={"mouthOpen": 0.4, "lipsClosed": 0.3, "kiss": -0.4},
    oh={"kiss": 0.6, "mouthOpen": 0.5},
)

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
