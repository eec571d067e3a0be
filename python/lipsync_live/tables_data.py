"""The tables shared with the TypeScript package, read from JSON.

Presets, rigs, band edges and the tuning of the default model and of the vocal-tract estimator are written once,
in ``src/core/tables/*.json`` of the repository; ``scripts/tables.mjs`` (run by ``npm run build``) copies them
byte for byte into ``lipsync_live/tables/``, which the wheel ships as package data, and ``tests/test_tables.py``
fails while a copy differs. A key ``"//name"`` documents its sibling ``"name"`` and is dropped here.
"""

from __future__ import annotations

import json
from pathlib import Path
from types import MappingProxyType

#: Directory of the package's copy of the tables.
TABLES_DIR = Path(__file__).resolve().parent / "tables"


def _freeze(value):
    if isinstance(value, dict):
        return MappingProxyType({key: _freeze(item) for key, item in value.items() if not key.startswith("//")})
    if isinstance(value, list):
        return tuple(_freeze(item) for item in value)
    return value


def load_table(name: str):
    """One table, read-only: objects become ``MappingProxyType`` (in file order), arrays tuples."""
    with open(TABLES_DIR / f"{name}.json", encoding="utf-8") as file:
        return _freeze(json.load(file))
