"""The add-on in real Blender: ``bpy`` from PyPI (Blender as a Python module), headless.

Builds the add-on zip, installs and enables it the way a user does (``preferences.addon_install``),
bakes meshes with shape keys and checks every keyframe against the pure bake module. Skips, with
the reason, when this Python has no ``bpy`` (the wheel exists for one Python version per Blender
release: bpy 5.0 is CPython 3.11 only).
"""

from __future__ import annotations

import importlib.util
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from conftest import FIXTURES_DIR, PYTHON_DIR
from lipsync_live import bake
from lipsync_live.wav import read_wav

sys.path.insert(0, str(PYTHON_DIR / "blender"))
import build_addon  # noqa: E402

SPEECH = FIXTURES_DIR / "speech-22050.wav"


@pytest.fixture(scope="module")
def session(tmp_path_factory):
    if importlib.util.find_spec("bpy") is None:
        pytest.skip("bpy is not installed in this Python (pip install bpy, CPython 3.11): cannot run the add-on in Blender")
    home = tmp_path_factory.mktemp("blender-home")
    archive = build_addon.build(home / "dist")
    # A private home and resource folder: installing the add-on must not touch the user's Blender setup.
    env = {**os.environ, "HOME": str(home), "BLENDER_USER_RESOURCES": str(home / "resources")}
    completed = subprocess.run(
        [sys.executable, str(Path(__file__).with_name("blender_session.py")), str(archive), str(SPEECH)],
        capture_output=True, text=True, timeout=600, env=env, check=False,
    )  # fmt: skip
    lines = [line for line in completed.stdout.splitlines() if line.startswith("RESULTS ")]
    assert completed.returncode == 0 and lines, completed.stdout[-3000:] + completed.stderr[-3000:]
    return json.loads(lines[-1][len("RESULTS ") :])


def expected_curves(frame_rate, assignments, **options):
    samples, rate = read_wav(SPEECH)
    track = bake.bake_track(samples, rate, frame_rate, **options)
    return bake.shape_key_curves(track, assignments)


def assert_keys_match(keys, curves, first_frame):
    assert sorted(keys) == sorted(curves)
    for name, values in curves.items():
        points = np.array(keys[name]["points"])
        keep = bake.decimate(values)
        assert points[:, 0].tolist() == (first_frame + keep).astype(float).tolist(), f"{name}: keyframe frames"
        assert np.allclose(points[:, 1], values[keep], atol=1e-6), f"{name}: keyframe values"
        assert keys[name]["interpolation"] == ["LINEAR"]


def test_addon_installs_from_the_zip(session):
    assert session["addon_enabled"] and session["panel_registered"]


def test_file_source_paper_mapping_at_24_fps(session):
    assert session["paper_result"] == ["FINISHED"]
    curves = expected_curves(24, {"kiss": "paper:kiss", "lipsClosed": "paper:lipsClosed", "mouthOpen": "paper:mouthOpen"}, preset="paper")
    assert_keys_match(session["paper_keys"], curves, first_frame=1)
    assert "blink" not in session["paper_keys"]
    assert max(point[1] for point in session["paper_keys"]["mouthOpen"]["points"]) > 0.1
    assert session["paper_progress"] == pytest.approx(100)


def test_sound_strip_arkit_mapping_at_30_fps(session):
    assert session["arkit_result"] == ["FINISHED"]
    assert session["preset_applied"] == [0.5, pytest.approx(0.8), False]
    curves = expected_curves(
        30, {"jawOpen": "arkit:jawOpen", "mouthPucker": "arkit:mouthPucker", "mouthClose": "arkit:mouthClose"},
        preset="paper-male", smoothing=0.3,
    )  # fmt: skip
    assert_keys_match(session["arkit_keys"], curves, first_frame=10)


def test_per_shape_key_mapping(session):
    assert session["custom_listed"] == [["Jaw", "none"], ["Lips", "none"], ["Unused", "none"]]
    assert session["custom_result"] == ["FINISHED"]
    curves = expected_curves(25, {"Jaw": "vrm:aa", "Lips": "paper:lipsClosed"}, preset="paper")
    assert_keys_match(session["custom_keys"], curves, first_frame=1)


def test_no_matching_shape_key_is_a_clear_error(session):
    assert session["nomatch_result"][0] == "ERROR"
    assert "lipsync-live: no shape key of NoMatch matches the paper mapping" in session["nomatch_result"][1]
    assert session["nomatch_keys"] == {}


def test_rebaking_replaces_the_keys(session):
    assert session["rebake_keys"] == session["paper_keys"]


def test_default_preset(session):
    assert session["default_result"] == ["FINISHED"]
    # The default preset estimates γ from the voice.
    assert session["default_values"] == [0.5, pytest.approx(0.4), True]
    curves = expected_curves(24, {"kiss": "paper:kiss", "lipsClosed": "paper:lipsClosed", "mouthOpen": "paper:mouthOpen"}, preset="default")
    assert_keys_match(session["default_keys"], curves, first_frame=1)


def test_a_flac_decodes_through_blender(session):
    # Blender's decoder scales 16-bit samples slightly differently from the WAV reader (within one LSB),
    # so the keys are close to, not equal to, those of the WAV.
    assert session["flac_result"] == ["FINISHED"]
    for name, wav_key in session["paper_keys"].items():
        flac = np.array(session["flac_keys"][name]["evaluated"])
        wav = np.array(wav_key["evaluated"])
        assert wav.max() > 0.05, name
        assert np.abs(flac - wav).max() < 0.02, name


def test_vowel_weights_follow_the_preset_and_the_switch(session):
    assert session["vowels_default"] is True and session["vowels_paper"] is False
    assert session["vrm_fallback_result"] == session["vrm_vowels_result"] == ["FINISHED"]
    assignments = {name: f"vrm:{name}" for name in ("aa", "ih", "ou", "ee", "oh")}
    fallback = expected_curves(24, assignments, preset="paper")
    vowels = expected_curves(24, assignments, preset="paper", vowels=True)
    assert_keys_match(session["vrm_fallback_keys"], fallback, first_frame=1)
    assert_keys_match(session["vrm_vowels_keys"], vowels, first_frame=1)
    assert any(not np.allclose(fallback[name], vowels[name]) for name in assignments)
