"""The Python rig tables equal the TypeScript ones (``dist/core/rigs.js`` once built) and map as documented."""

from __future__ import annotations

import json
import subprocess

import numpy as np
import pytest

from conftest import REPO_ROOT, node_binary
from lipsync_live.rigs import RIG_NAMES, RIGS, apply_rig, resolve_rig
from lipsync_live.errors import LipSyncError

DIST_RIGS = REPO_ROOT / "dist" / "core" / "rigs.js"


def test_rig_tables_match_typescript():
    node = node_binary()
    if node is None:
        pytest.skip("node is not installed")
    if not DIST_RIGS.exists():
        pytest.skip(f"{DIST_RIGS} is missing: the TypeScript rig tables are not built on this branch yet")
    completed = subprocess.run(
        [node, "--input-type=module", "-e", "const m = await import('./dist/core/rigs.js'); process.stdout.write(JSON.stringify({ names: m.RIG_NAMES, rigs: m.RIGS }));"],
        capture_output=True, text=True, cwd=REPO_ROOT, timeout=60, check=True,
    )  # fmt: skip
    typescript = json.loads(completed.stdout)
    assert list(RIG_NAMES) == typescript["names"]
    for name in RIG_NAMES:
        assert list(RIGS[name]) == list(typescript["rigs"][name]), f"rig {name}: channel order differs"
        assert {c: dict(m) for c, m in RIGS[name].items()} == typescript["rigs"][name], f"rig {name} differs"


def test_apply_rig_clamps_and_maps():
    values = apply_rig([0, 0, 1], "arkit")
    assert values["jawOpen"] == pytest.approx(0.7)
    assert apply_rig([0, 0, 0], "oculus")["viseme_sil"] == 1
    assert apply_rig([1, 1, 1], "oculus")["viseme_sil"] == 0
    many = apply_rig(np.array([[0, 0, 1], [np.nan, 2, -1]]), "paper")
    assert many["mouthOpen"].tolist() == [1, 0] and many["lipsClosed"].tolist() == [0, 1] and many["kiss"].tolist() == [0, 0]


def test_bad_rigs():
    with pytest.raises(LipSyncError, match="unknown rig"):
        resolve_rig("nope")
    with pytest.raises(LipSyncError, match="unknown key"):
        resolve_rig({"a": {"smile": 1}})
    with pytest.raises(LipSyncError, match="finite number"):
        resolve_rig({"a": {"kiss": float("nan")}})


def test_format_tables_match_typescript():
    node = node_binary()
    formats = REPO_ROOT / "dist" / "core" / "formats" / "index.js"
    if node is None:
        pytest.skip("node is not installed")
    if not formats.exists():
        pytest.skip(f"{formats} is missing: the TypeScript formats are not built on this branch yet")
    from lipsync_live.formats import FORMAT_NAMES, SHAPE_THRESHOLDS

    completed = subprocess.run(
        [node, "--input-type=module", "-e", "const m = await import('./dist/core/formats/index.js'); process.stdout.write(JSON.stringify({ names: m.FORMAT_NAMES, thresholds: m.SHAPE_THRESHOLDS }));"],
        capture_output=True, text=True, cwd=REPO_ROOT, timeout=60, check=True,
    )  # fmt: skip
    typescript = json.loads(completed.stdout)
    assert list(FORMAT_NAMES) == typescript["names"]
    assert SHAPE_THRESHOLDS == typescript["thresholds"], "the Rhubarb shape thresholds differ from src/core/formats/rhubarb.ts"
