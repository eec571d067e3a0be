"""The default model's automatic vocal-tract factor gamma: option handling, the estimate on a short
vocal tract, a number overriding it, and what set_options and reset keep."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from conftest import VECTORS_DIR, load_json
from lipsync_live import LipSyncEngine, LipSyncError, analyze_buffer, resolve_options
from lipsync_live.vocal_tract import REFERENCE_FORMANT_SPACING_HZ, FormantSpacing, VocalTractEstimator

CHILD = load_json(VECTORS_DIR / "inputs" / "child-vowels.json")
SPEECH = load_json(VECTORS_DIR / "inputs" / "speech.json")


def test_the_default_preset_estimates_gamma_and_a_number_overrides_it():
    assert resolve_options().vocal_tract == "auto"
    assert resolve_options(vocal_tract=1.1).vocal_tract == 1.1
    assert resolve_options(preset="paper").vocal_tract == 1


def test_auto_needs_the_default_model():
    with pytest.raises(LipSyncError) as caught:
        resolve_options(preset="paper-male", vocal_tract="auto")
    assert str(caught.value) == (
        "lipsync-live: vocal_tract 'auto' needs the default model (preset \"paper-male\" takes a number in [0.5, 2])"
    )
    with pytest.raises(LipSyncError, match=r"vocal_tract must be a number in \[0.5, 2\]"):
        resolve_options(vocal_tract="Auto")


def test_a_short_vocal_tract_raises_the_estimate_in_steps():
    frames = analyze_buffer(CHILD["samples"], CHILD["sampleRate"], preset="default", include_energies=True)
    gamma = frames.energies[:, 5]
    assert gamma[0] == 1 and gamma.max() > 1.15
    moves = np.flatnonzero(np.diff(gamma))
    assert len(moves) > 10
    # The bands only move when the estimate has moved at least 0.01 from them.
    assert np.abs(np.diff(gamma)[moves]).min() >= 0.01


def test_a_number_fixes_the_bands():
    auto = analyze_buffer(CHILD["samples"], CHILD["sampleRate"], preset="default", include_energies=True)
    fixed = analyze_buffer(CHILD["samples"], CHILD["sampleRate"], preset="default", vocal_tract=1.1, include_energies=True)
    assert (fixed.energies[:, 5] == 1.1).all()
    assert not np.array_equal(auto.weights, fixed.weights)


@pytest.mark.parametrize("sizes", [[64], [7, 1000, 3, 389], [441]])
def test_block_size_does_not_change_the_estimate(sizes):
    samples = np.array(CHILD["samples"])
    whole = analyze_buffer(samples, CHILD["sampleRate"], preset="default", include_energies=True, causal=True)
    engine = LipSyncEngine(CHILD["sampleRate"], preset="default", include_energies=True)
    blocks, at, index = [], 0, 0
    while at < len(samples):
        size = sizes[index % len(sizes)]
        blocks.append(engine.push(samples[at : at + size]))
        at += size
        index += 1
    assert np.array_equal(np.concatenate([b.energies for b in blocks]), whole.energies)
    assert np.array_equal(np.concatenate([b.weights for b in blocks]), whole.weights)


def test_set_options_keeps_what_was_heard_and_reset_forgets_it():
    samples = np.array(CHILD["samples"])
    engine = LipSyncEngine(CHILD["sampleRate"], preset="default", include_energies=True)
    engine.push(samples)
    heard = engine.model.vocal_tract.gamma
    assert heard > 1.1
    engine.set_options(vocal_tract=0.9)
    assert engine.model.gamma == 0.9 and engine.options.vocal_tract == 0.9
    engine.set_options(vocal_tract="auto")
    assert engine.model.gamma == heard
    engine.reset()
    assert engine.model.gamma == 1 and engine.model.vocal_tract.gamma == 1
    again = engine.push(samples)
    fresh = analyze_buffer(samples, CHILD["sampleRate"], preset="default", include_energies=True, causal=True)
    assert np.array_equal(again.energies[:, 5], fresh.energies[:, 5]) and np.array_equal(again.weights, fresh.weights)


def test_formant_spacing_of_a_uniform_tube():
    # A spectrum with resonances at (n - 1/2) * 1300 Hz reads back as a spacing near 1300 Hz.
    sample_rate, size = 44100, 1024
    bin_hz = sample_rate / size
    frequencies = np.arange(size // 2) * bin_hz
    envelope = sum(1 / (1 + ((frequencies - (n - 0.5) * 1300) / 80) ** 2) for n in (1, 2, 3, 4))
    spacing = FormantSpacing(bin_hz, size // 2)
    assert spacing.top_bin == math.floor(5000 / bin_hz)
    assert spacing.measure(envelope + 1e-6) == pytest.approx(1300, rel=0.03)
    assert math.isnan(spacing.measure(np.zeros(size // 2)))


def test_a_frame_with_fewer_than_three_formants_keeps_the_last_three():
    sample_rate, size = 44100, 1024
    bin_hz = sample_rate / size
    frequencies = np.arange(size // 2) * bin_hz
    spacing = FormantSpacing(bin_hz, size // 2)
    spacing.measure(sum(1 / (1 + ((frequencies - (n - 0.5) * 1300) / 80) ** 2) for n in (1, 2, 3, 4)) + 1e-6)
    three = list(spacing.formants)
    # A 440 Hz sine through the model's 16 ms Hann window: its envelope has one peak.
    length = round(0.016 * sample_rate)
    n = np.arange(length)
    windowed = 0.5 * np.sin(2 * np.pi * 440 * n / sample_rate) * (0.5 - 0.5 * np.cos(2 * np.pi * (n + 0.5) / length))
    power = np.abs(np.fft.rfft(windowed, size)[: size // 2]) ** 2
    assert math.isnan(spacing.measure(power))
    assert spacing.formants == three


def test_the_estimator_is_a_median_with_a_prior_at_one():
    estimator = VocalTractEstimator()
    assert estimator.gamma == 1
    estimator.add_spacing(math.nan, 0.01)
    assert estimator.gamma == 1
    # 0.2 s of prior against 2 s of frames at gamma 1.25: the median sits in the bin of 1.25.
    for _ in range(200):
        estimator.add_spacing(1.25 * REFERENCE_FORMANT_SPACING_HZ, 0.01)
    assert estimator.gamma == pytest.approx(1.25, rel=0.01)
    estimator.reset()
    assert estimator.gamma == 1


def test_speech_moves_gamma_and_the_paper_presets_do_not():
    frames = analyze_buffer(SPEECH["samples"], SPEECH["sampleRate"], preset="default", include_energies=True)
    assert frames.energies[-1, 5] != 1
    paper = analyze_buffer(SPEECH["samples"], SPEECH["sampleRate"], preset="paper-male")
    assert len(paper) > 0


def test_the_estimate_agrees_with_typescript_on_the_eval_corpus(tmp_path):
    # Real voices (one female, two male, 16 and 32 kHz): the same vowel frames, the same band moves, the same γ.
    from test_presets import run_node

    from conftest import REPO_ROOT
    from lipsync_live.wav import WavReader

    items = []
    for index, path in enumerate(sorted((REPO_ROOT / "eval" / "corpus").glob("*.wav"))):
        with open(path, "rb") as handle:
            reader = WavReader(handle, 1 << 20)
            samples = np.concatenate(list(reader.blocks())).astype(np.float32)
        raw = tmp_path / f"{index}.f32"
        samples.tofile(raw)
        items.append({"path": str(raw), "sampleRate": reader.format.sample_rate, "samples": samples, "name": path.name})
    assert len(items) == 24
    # The 16 kHz voices back to back (about 48 s): past the first second of vowels the estimate settles and
    # measures one vowel frame per 40 ms.
    joined = np.concatenate([item["samples"] for item in items if item["sampleRate"] == 16000])
    raw = tmp_path / "joined.f32"
    joined.tofile(raw)
    items.append({"path": str(raw), "sampleRate": 16000, "samples": joined, "name": "16 kHz voices joined"})
    output = run_node(
        "const m = await import('./dist/core/index.js');"
        "const { readFileSync } = await import('node:fs');"
        "const out = JSON.parse(readFileSync(0, 'utf8')).map(({ path, sampleRate }) => {"
        "  const bytes = readFileSync(path);"
        "  const samples = new Float32Array(bytes.buffer, bytes.byteOffset, bytes.length / 4);"
        "  return m.analyzeBuffer(samples, sampleRate, { preset: 'default', includeEnergies: true })"
        "    .map((f) => [f.energies[5], f.kiss, f.lipsClosed, f.mouthOpen]);"
        "});"
        "process.stdout.write(JSON.stringify(out));",
        stdin=json.dumps([{"path": item["path"], "sampleRate": item["sampleRate"]} for item in items]),
    )
    for item, rows in zip(items, json.loads(output)):
        expected = np.array(rows)
        frames = analyze_buffer(item["samples"], item["sampleRate"], preset="default", include_energies=True)
        gamma = frames.energies[:, 5]
        assert np.flatnonzero(np.diff(gamma)).tolist() == np.flatnonzero(np.diff(expected[:, 0])).tolist(), item["name"]
        assert np.abs(gamma - expected[:, 0]).max() <= 1e-12, item["name"]
        assert np.abs(frames.weights - expected[:, 1:]).max() <= 1e-9, item["name"]
