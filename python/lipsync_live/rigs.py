"""Rig mapping tables, mirroring ``src/core/rigs.ts``: how each channel follows the weights.

A channel is ``clamp01(bias + kiss*kiss + lipsClosed*lipsClosed + mouthOpen*mouthOpen + a*a + i*i + u*u + e*e + o*o)``
with the frame's five vowel weights a i u e o; a missing coefficient is 0. Frames without vowel weights (the paper
model unless ``vowels=True``) use the channel's ``withoutVowels`` mapping when it has one. The tables are data, read from ``tables/rigs.json`` (a copy of ``src/core/tables/rigs.json``,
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

#: Keys a channel mapping may hold besides ``withoutVowels``: the three weights, the bias and the five vowels.
MAPPING_KEYS = ("kiss", "lipsClosed", "mouthOpen", "bias", "a", "i", "u", "e", "o")
#: The vowel keys, in the order their terms are added (as in TypeScript).
VOWEL_KEYS = ("a", "i", "u", "e", "o")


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
        _check_mapping(channel, mapping, outer=True)
    return rig


def _check_mapping(channel: str, mapping, outer: bool) -> None:
    if not isinstance(mapping, Mapping):
        raise LipSyncError(f'rig channel "{channel}" must be a mapping such as {{"mouthOpen": 1}}', "invalid-rig")
    for key, value in mapping.items():
        if key == "withoutVowels" and outer:
            _check_mapping(channel, value, outer=False)
            for name in VOWEL_KEYS:
                if name in value:
                    raise LipSyncError(
                        f'rig channel "{channel}": withoutVowels is for frames without vowel weights and cannot use "{name}"',
                        "invalid-rig",
                    )
            continue
        if key not in MAPPING_KEYS:
            alternatives = " or withoutVowels" if outer else ""
            raise LipSyncError(
                f'rig channel "{channel}" has unknown key "{key}"; expected kiss, lipsClosed, mouthOpen, bias, the vowels'
                f" a i u e o{alternatives}",
                "invalid-rig",
            )
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not np.isfinite(value):
            raise LipSyncError(f'rig channel "{channel}" key "{key}" must be a finite number, got {value!r}', "invalid-rig")


def evaluate_channel(mapping: Mapping[str, float], weights: np.ndarray, vowels: np.ndarray | None = None) -> np.ndarray:
    """One channel over (..., 3) weights (kiss, lipsClosed, mouthOpen) and, when given, (..., 5) vowel weights
    (a, i, u, e, o), clamped to [0, 1]. Without vowels the mapping's ``withoutVowels`` applies when it has one.

    The terms are added in the TypeScript order (bias, kiss, lipsClosed, mouthOpen, then a i u e o) so that both
    implementations produce the same doubles.
    """
    if vowels is None and "withoutVowels" in mapping:
        return evaluate_channel(mapping["withoutVowels"], weights)
    weights = clamp01(weights)
    total = (
        mapping.get("bias", 0)
        + mapping.get("kiss", 0) * weights[..., 0]
        + mapping.get("lipsClosed", 0) * weights[..., 1]
        + mapping.get("mouthOpen", 0) * weights[..., 2]
    )
    if vowels is not None:
        vowels = clamp01(np.asarray(vowels, dtype=np.float64))
        for index, name in enumerate(VOWEL_KEYS):
            if name in mapping:
                total = total + mapping[name] * vowels[..., index]
    return clamp01(total)


def apply_rig(weights, rig: RigLike = "paper", vowels=None) -> dict:
    """Maps weights onto every channel of a rig.

    Args:
        weights: (3,) or (n, 3) kiss, lipsClosed, mouthOpen (clamped to [0, 1]; NaN counts as 0).
        rig: A built-in rig name or a custom mapping.
        vowels: (5,) or (n, 5) vowel weights a i u e o (``FrameBlock.vowels``), or None when the frames have none.

    Returns:
        Channel name -> value (a float for one frame, an (n,) array for several), in table order.
    """
    table = resolve_rig(rig)
    weights = np.asarray(weights, dtype=np.float64)
    out = {}
    for channel, mapping in table.items():
        value = evaluate_channel(mapping, weights, None if vowels is None else np.asarray(vowels, dtype=np.float64))
        out[channel] = float(value) if np.ndim(value) == 0 else value
    return out
