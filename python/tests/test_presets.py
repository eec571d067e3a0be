"""The Python presets must equal the TypeScript ones, name for name and value for value.

Reads ``PRESET_NAMES`` / ``PRESETS`` from the built package (``dist/core/index.js``) and the default model's
constants from ``dist/core/default-model.js`` through Node and, for every preset, runs both engines on
the same speech clip. Skips with the reason when Node or the
build is missing (run ``npm run build`` in the repository root first).
"""

from __future__ import annotations

import json
import subprocess

import numpy as np
import pytest

from conftest import REPO_ROOT, VECTORS_DIR, load_json, node_binary
from lipsync_live import DEFAULT_PRESET, PRESET_NAMES, PRESETS, __version__, analyze_buffer
from lipsync_live.default_model import DEFAULT_MODEL_TUNING

DIST_INDEX = REPO_ROOT / "dist" / "core" / "index.js"


def run_node(script: str, stdin: str = "") -> str:
    node = node_binary()
    if node is None:
        pytest.skip("node is not installed: cannot read the TypeScript presets")
    if not DIST_INDEX.exists():
        pytest.skip(f"{DIST_INDEX} is missing: run `npm run build` in {REPO_ROOT}")
    completed = subprocess.run(
        [node, "--input-type=module", "-e", script],
        input=stdin, capture_output=True, text=True, cwd=REPO_ROOT, timeout=60, check=False,
    )  # fmt: skip
    assert completed.returncode == 0, completed.stderr
    return completed.stdout


def test_preset_tables_match_typescript():
    output = run_node(
        "const m = await import('./dist/core/index.js');"
        "process.stdout.write(JSON.stringify({ names: m.PRESET_NAMES, presets: m.PRESETS, fallback: m.DEFAULT_PRESET }));"
    )
    typescript = json.loads(output)
    assert list(PRESET_NAMES) == typescript["names"], "the preset lists differ: run node scripts/tables.mjs"
    assert DEFAULT_PRESET == typescript["fallback"]
    for name in PRESET_NAMES:
        python_values = {key: list(value) if isinstance(value, tuple) else value for key, value in PRESETS[name].items()}
        assert python_values == typescript["presets"][name], f"preset {name} differs from src/core/tables/presets.json"


def test_every_typescript_preset_gives_the_same_weights():
    clip = load_json(VECTORS_DIR / "inputs" / "speech.json")
    output = run_node(
        "const m = await import('./dist/core/index.js');"
        "const { readFileSync } = await import('node:fs');"
        "const clip = JSON.parse(readFileSync(0, 'utf8'));"
        "const out = {};"
        "for (const preset of m.PRESET_NAMES) {"
        "  out[preset] = m.analyzeBuffer(Float32Array.from(clip.samples), clip.sampleRate, { preset })"
        "    .map((f) => [f.time, f.kiss, f.lipsClosed, f.mouthOpen]);"
        "}"
        "process.stdout.write(JSON.stringify(out));",
        stdin=json.dumps(clip),
    )
    typescript = json.loads(output)
    assert sorted(typescript) == sorted(PRESET_NAMES)
    for preset, rows in typescript.items():
        frames = analyze_buffer(clip["samples"], clip["sampleRate"], preset=preset)
        expected = np.array(rows)
        assert frames.time.tolist() == expected[:, 0].tolist(), f"preset {preset}: frame times differ"
        assert np.abs(frames.weights - expected[:, 1:]).max() <= 1e-9, f"preset {preset}: weights differ"


def test_version_matches_the_npm_package():
    package = load_json(REPO_ROOT / "package.json")
    assert __version__ == package["version"]
    pyproject = (REPO_ROOT / "python" / "pyproject.toml").read_text(encoding="utf-8")
    assert f'version = "{__version__}"' in pyproject


def test_default_model_tuning_matches_typescript():
    output = run_node(
        "const m = await import('./dist/core/default-model.js');"
        "process.stdout.write(JSON.stringify(m.DEFAULT_MODEL_TUNING));"
    )
    typescript = json.loads(output)
    python_values = {key: list(value) if isinstance(value, tuple) else value for key, value in DEFAULT_MODEL_TUNING.items()}
    assert python_values == typescript, "DEFAULT_MODEL_TUNING differs: run node scripts/tables.mjs (or npm run build)"


def test_vocal_tract_estimation_matches_typescript():
    from lipsync_live.vocal_tract import REFERENCE_FORMANT_SPACING_HZ, VOCAL_TRACT_ESTIMATION

    output = run_node(
        "const m = await import('./dist/core/dsp.js');"
        "process.stdout.write(JSON.stringify([m.VOCAL_TRACT_ESTIMATION, m.REFERENCE_FORMANT_SPACING_HZ]));"
    )
    constants, reference = json.loads(output)
    python_values = {key: list(value) if isinstance(value, tuple) else value for key, value in VOCAL_TRACT_ESTIMATION.items()}
    assert python_values == constants, "VOCAL_TRACT_ESTIMATION differs: run node scripts/tables.mjs (or npm run build)"
    assert REFERENCE_FORMANT_SPACING_HZ == reference
