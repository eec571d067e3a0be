"""Arithmetic that must round the way JavaScript does, so that both engines pick the same samples."""

import math


def js_round(value: float) -> int:
    """``Math.round``: the nearest integer, halves towards +infinity (``floor(x + 0.5)``).

    Python's ``round`` rounds halves to even, which would move some frame ends and band edges
    by one sample or bin (e.g. ``round(2.5)`` is 2 in Python and 3 in JavaScript).
    """
    return math.floor(value + 0.5)


def js_max(a: float, b: float) -> float:
    """Math.max of two numbers: NaN if either is NaN (Python's max() depends on the argument order)."""
    return math.nan if a != a or b != b else (a if a >= b else b)


def js_min(a: float, b: float) -> float:
    """Math.min of two numbers: NaN if either is NaN."""
    return math.nan if a != a or b != b else (a if a <= b else b)
