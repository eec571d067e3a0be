"""The package's tables are the repository's: ``lipsync_live/tables/*.json`` equals ``src/core/tables/*.json``.

The JSON in ``src/core/tables`` is the one place the presets, rigs, band edges and tunings are written; the
TypeScript package reads it through generated modules and this package through its copy (which the wheel
ships). ``npm run build`` or ``node scripts/tables.mjs`` refreshes the copy. Skips outside the repository.
"""

from __future__ import annotations

import pytest

from conftest import REPO_ROOT
from lipsync_live.tables_data import TABLES_DIR, load_table

CANONICAL_DIR = REPO_ROOT / "src" / "core" / "tables"


def canonical_names():
    if not CANONICAL_DIR.is_dir():
        pytest.skip(f"{CANONICAL_DIR} is missing: not in the repository")
    return sorted(path.name for path in CANONICAL_DIR.glob("*.json"))


def test_the_package_carries_every_table():
    assert sorted(path.name for path in TABLES_DIR.glob("*.json")) == canonical_names()


def test_each_copy_is_byte_identical():
    for name in canonical_names():
        assert (TABLES_DIR / name).read_bytes() == (CANONICAL_DIR / name).read_bytes(), (
            f"python/lipsync_live/tables/{name} differs from src/core/tables/{name}: run node scripts/tables.mjs"
        )


def test_doc_keys_are_dropped_and_tables_are_read_only():
    rigs = load_table("rigs")
    assert "//kiss" not in rigs["paper"]
    assert dict(rigs["paper"]["kiss"]) == {"kiss": 1}
    with pytest.raises(TypeError):
        rigs["paper"]["kiss"]["kiss"] = 2  # type: ignore[index]
    assert isinstance(load_table("bands")["paperBandEdgesHz"], tuple)
