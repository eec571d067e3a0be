"""Number and JSON text exactly as JavaScript writes it, so that both CLIs emit the same bytes.

- :func:`to_fixed` is ``Number.prototype.toFixed``: it rounds the exact binary value, halves away
  from zero (Python's ``'%.4f'`` rounds exact halves to even: 0.03125 gives 0.0312, JS 0.0313).
- :func:`js_number` is ``Number.prototype.toString`` / ``JSON.stringify`` for a number: the shortest
  round-trip digits (as Python's ``repr``) laid out the JavaScript way (``1e-7`` not ``1e-07``,
  ``1`` not ``1.0``, ``1e+21``).
"""

from __future__ import annotations

import json
import math
from decimal import ROUND_HALF_UP, Decimal


def to_fixed(value: float, digits: int) -> str:
    """``value.toFixed(digits)`` for 0 <= digits <= 20."""
    value = float(value)
    if math.isnan(value):
        return "NaN"
    if math.isinf(value):
        return "Infinity" if value > 0 else "-Infinity"
    if abs(value) >= 1e21:
        return js_number(value)
    quantum = Decimal(1).scaleb(-digits)
    text = format(Decimal(value).quantize(quantum, rounding=ROUND_HALF_UP), "f")
    if text.startswith("-") and value == 0:
        text = text[1:]  # (-0).toFixed() is "0", but (-0.00001).toFixed(4) keeps its sign: "-0.0000".
    return text


def fixed4(value: float) -> str:
    """The CLI's weight and time format: 4 decimals, never ``-0.0000``."""
    text = to_fixed(value, 4)
    return "0.0000" if text == "-0.0000" else text


def js_number(value) -> str:
    """How JavaScript prints a number (``String(x)``); NaN and infinities as JSON.stringify writes them, ``null``."""
    if isinstance(value, bool):
        raise TypeError("a boolean is not a number")
    if isinstance(value, int):
        value = float(value)
    if not math.isfinite(value):
        return "null"
    if value == 0:
        return "0"
    sign = "-" if value < 0 else ""
    _, digit_tuple, exponent = Decimal(repr(abs(value))).as_tuple()
    digits = "".join(str(d) for d in digit_tuple).rstrip("0")
    exponent += len(digit_tuple) - len(digits)
    k = len(digits)
    n = k + exponent  # value = 0.digits * 10**n
    if k <= n <= 21:
        body = digits + "0" * (n - k)
    elif 0 < n <= 21:
        body = digits[:n] + "." + digits[n:]
    elif -6 < n <= 0:
        body = "0." + "0" * (-n) + digits
    else:
        e = n - 1
        mantissa = digits if k == 1 else digits[0] + "." + digits[1:]
        body = f"{mantissa}e{'+' if e >= 0 else '-'}{abs(e)}"
    return sign + body


def js_stringify(value) -> str:
    """``JSON.stringify(value)`` (no indentation) for dicts, lists, tuples, strings, numbers, booleans and None."""
    if value is None:
        return "null"
    if value is True:
        return "true"
    if value is False:
        return "false"
    if isinstance(value, (int, float)):
        return js_number(value)
    if isinstance(value, str):
        return json.dumps(value, ensure_ascii=False)
    if isinstance(value, (list, tuple)):
        return "[" + ",".join(js_stringify(item) for item in value) + "]"
    if isinstance(value, dict):
        return "{" + ",".join(json.dumps(str(key), ensure_ascii=False) + ":" + js_stringify(item) for key, item in value.items()) + "}"
    raise TypeError(f"cannot write {type(value).__name__} as JSON")
