"""Shared paths and the vector-parity summary printed after every run."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

PYTHON_DIR = Path(__file__).resolve().parents[1]
REPO_ROOT = PYTHON_DIR.parent
VECTORS_DIR = REPO_ROOT / "test-vectors"
FIXTURES_DIR = REPO_ROOT / "test" / "fixtures"

#: stage -> largest deviation |actual - expected| / max(1, |expected|) seen over every vector.
PARITY_DEVIATIONS: dict = {}


def load_json(path: Path):
    with open(path, encoding="utf-8") as handle:
        return json.load(handle)


def node_binary():
    """The node executable, or None when Node is not installed."""
    return shutil.which("node")


def pytest_terminal_summary(terminalreporter):
    if not PARITY_DEVIATIONS:
        return
    terminalreporter.write_sep("-", "vector parity: max deviation per stage (relative to max(1, |expected|))")
    tolerances = load_json(VECTORS_DIR / "tolerances.json")
    for stage, deviation in PARITY_DEVIATIONS.items():
        terminalreporter.write_line(f"{stage:>11}: {deviation:.3e}  (tolerance {tolerances.get(stage, tolerances['energies']):.0e})")


@pytest.fixture(scope="session")
def tolerances():
    return load_json(VECTORS_DIR / "tolerances.json")
