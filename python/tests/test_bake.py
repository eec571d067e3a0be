"""The add-on's Blender-independent parts: mapping, shape-key matching, resampling to the scene rate."""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest

from conftest import FIXTURES_DIR, PYTHON_DIR
from lipsync_live import LipSyncError, analyze_buffer, bake
from lipsync_live.rigs import RIGS
from lipsync_live.wav import read_wav


def test_channel_choices_cover_every_rig_channel():
    ids = [ident for ident, _ in bake.channel_choices()]
    assert ids[0] == bake.NO_CHANNEL
    assert len(ids) == 1 + sum(len(table) for table in RIGS.values())
    for ident in ids[1:]:
        assert bake.parse_channel(ident) is not None
    assert bake.parse_channel(bake.NO_CHANNEL) is None
    with pytest.raises(LipSyncError):
        bake.parse_channel("paper:smile")


def test_shape_keys_match_by_name_ignoring_case_and_separators():
    names = ["Basis", "Mouth_Open", "KISS", "lips closed", "blink"]
    assert bake.match_shape_keys(names, "paper", reference="Basis") == {
        "Mouth_Open": "paper:mouthOpen",
        "KISS": "paper:kiss",
        "lips closed": "paper:lipsClosed",
    }
    assert bake.match_shape_keys(["jawOpen", "mouthPucker", "eyeBlinkLeft"], "arkit") == {
        "jawOpen": "arkit:jawOpen",
        "mouthPucker": "arkit:mouthPucker",
    }
    with pytest.raises(LipSyncError):
        bake.match_shape_keys(["a"], "unknown")


def test_scene_frame_rate():
    assert bake.scene_frame_rate(24, 1.0) == 24
    assert bake.scene_frame_rate(30, 1.001) == pytest.approx(29.97, abs=1e-3)
    with pytest.raises(LipSyncError):
        bake.scene_frame_rate(0, 1)


def test_bake_track_holds_the_latest_analysis_frame():
    samples, rate = read_wav(FIXTURES_DIR / "speech-22050.wav")
    progress = []
    track = bake.bake_track(samples, rate, 24, progress=progress.append)
    assert progress[-1] == 1.0 and progress == sorted(progress)
    frames = analyze_buffer(samples, rate)
    assert track.frame_count == int(np.floor(len(samples) / rate * 24 + 1e-9)) + 1
    for k in (0, 1, 7, 50, track.frame_count - 1):
        t = k / 24
        done = np.flatnonzero(frames.time <= t + 0.5 / rate)
        expected = np.zeros(3) if done.size == 0 else frames.weights[done[-1]]
        assert np.allclose(track.weights[k], expected, atol=1e-7), f"output frame {k}"


@pytest.mark.parametrize("preset, vowels", [("paper", True), ("paper", False), ("default", False), ("default", None)])
def test_bake_follows_the_vowels_option_as_the_cli_flag_does(preset, vowels):
    """A VRM bake keys what ``analyze --rig vrm --vowels on|off`` writes (issue 14); the three weights stay as they are."""
    speech = FIXTURES_DIR / "speech-22050.wav"
    samples, rate = read_wav(speech)
    options = {} if vowels is None else {"vowels": vowels}
    track = bake.bake_track(samples, rate, 24, preset=preset, **options)
    assert (track.vowels is not None) == (vowels is not False)
    assert np.array_equal(track.weights, bake.bake_track(samples, rate, 24, preset=preset).weights)
    flag = [] if vowels is None else ["--vowels", "on" if vowels else "off"]
    completed = subprocess.run(
        [sys.executable, "-m", "lipsync_live", "analyze", str(speech), "-f", "csv", "--rig", "vrm", "--frame-rate", "24", "--preset", preset, *flag],
        capture_output=True, text=True, timeout=120, check=True, env={**os.environ, "PYTHONPATH": str(PYTHON_DIR)},
    )  # fmt: skip
    lines = completed.stdout.strip().splitlines()
    assert lines[0] == "time,aa,ih,ou,ee,oh"
    table = np.array([[float(x) for x in line.split(",")[1:]] for line in lines[1:]])
    curves = bake.shape_key_curves(track, {name: f"vrm:{name}" for name in ("aa", "ih", "ou", "ee", "oh")})
    assert table.shape == (track.frame_count, 5)
    for column, name in enumerate(("aa", "ih", "ou", "ee", "oh")):
        assert np.abs(table[:, column] - curves[name]).max() <= 5.01e-5, name


def test_curves_and_keyframe_points():
    samples, rate = read_wav(FIXTURES_DIR / "speech-22050.wav")
    track = bake.bake_track(samples, rate, 25)
    curves = bake.shape_key_curves(track, {"Jaw": "vrm:aa", "Off": bake.NO_CHANNEL})
    assert list(curves) == ["Jaw"]
    assert curves["Jaw"].shape == (track.frame_count,)
    assert ((curves["Jaw"] >= 0) & (curves["Jaw"] <= 1)).all()
    points = bake.keyframe_points(np.array([0.1, 0.2]), 10)
    assert points.tolist() == [10, 0.1, 11, 0.2]


def test_decimate_drops_only_keys_that_change_nothing():
    values = np.array([0, 0, 0, 0.5, 0.5, 0.5, 1, 1])
    keep = bake.decimate(values)
    assert keep.tolist() == [0, 2, 3, 5, 6, 7]
    # Linear interpolation through the kept keys reproduces every value.
    assert np.interp(np.arange(len(values)), keep, values[keep]).tolist() == values.tolist()


def test_empty_sound_is_an_error():
    with pytest.raises(LipSyncError, match="no samples"):
        bake.bake_track(np.zeros(0), 16000, 24)
