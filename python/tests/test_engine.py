"""Streaming behaviour of the engine: block sizes, reset, set_options, bad input."""

from __future__ import annotations

import numpy as np
import pytest

from conftest import VECTORS_DIR, load_json
from lipsync_live import LipSyncEngine, LipSyncError, analyze_buffer
from lipsync_live.jsmath import js_round

CLIP = load_json(VECTORS_DIR / "inputs" / "speech.json")


def push_in_blocks(engine, samples, sizes):
    blocks = []
    at = 0
    index = 0
    while at < len(samples):
        size = sizes[index % len(sizes)]
        blocks.append(engine.push(samples[at : at + size]))
        at += size
        index += 1
    return blocks


@pytest.mark.parametrize("preset", ["paper", "default"])
def test_block_size_does_not_change_the_frames(preset):
    whole = analyze_buffer(CLIP["samples"], CLIP["sampleRate"], preset=preset, causal=True)
    for sizes in ([1], [128], [7, 1000, 3, 389], [len(CLIP["samples"])]):
        engine = LipSyncEngine(CLIP["sampleRate"], preset=preset)
        blocks = push_in_blocks(engine, CLIP["samples"], sizes)
        ends = np.concatenate([block.end for block in blocks])
        weights = np.concatenate([block.weights for block in blocks])
        assert ends.tolist() == whole.end.tolist()
        assert np.array_equal(weights, whole.weights), f"block sizes {sizes} change the weights"


def test_frame_ends_follow_js_rounding():
    # 44100 / 120 = 367.5: JavaScript's Math.round takes 368 where Python's round would take 368 too,
    # but 3 * 367.5 = 1102.5 rounds to 1103 in JavaScript and 1102 in Python.
    frames = analyze_buffer(np.zeros(44100), 44100, frame_rate=120)
    assert frames.end[:3].tolist() == [368, 735, 1103]
    assert js_round(2.5) == 3 and js_round(-2.5) == -2


def test_reset_restarts_time_and_smoothing():
    engine = LipSyncEngine(CLIP["sampleRate"])
    first = engine.push(CLIP["samples"])
    engine.reset()
    again = engine.push(CLIP["samples"])
    assert again.time.tolist() == first.time.tolist()
    assert np.array_equal(again.weights, first.weights)


def test_non_finite_samples_count_as_silence():
    samples = np.array(CLIP["samples"])
    poisoned = samples.copy()
    poisoned[100:200] = np.nan
    poisoned[300] = np.inf
    cleaned = samples.copy()
    cleaned[100:200] = 0
    cleaned[300] = 0
    got = analyze_buffer(poisoned, CLIP["sampleRate"])
    assert np.isfinite(got.weights).all()
    assert np.array_equal(got.weights, analyze_buffer(cleaned, CLIP["sampleRate"]).weights)


def test_set_options_changes_parameters_without_losing_state():
    samples = np.array(CLIP["samples"])
    half = len(samples) // 2
    engine = LipSyncEngine(CLIP["sampleRate"], preset="paper")
    engine.push(samples[:half])
    engine.set_options(sensitivity=0.7)
    assert engine.options.sensitivity == 0.7 and engine.options.smoothing == 0.6
    second = engine.push(samples[half:])
    assert len(second) > 0 and np.isfinite(second.weights).all()
    engine.set_options(preset="paper-male")
    assert engine.options.vocal_tract == 0.8 and engine.options.sensitivity == 0.5
    with pytest.raises(LipSyncError):
        engine.set_options(smoothing=2)
    assert engine.options.smoothing == 0.6


def test_hop_size_and_energies_and_spectrum():
    frames = analyze_buffer(CLIP["samples"], CLIP["sampleRate"], preset="paper", hop_size=256, include_energies=True, include_spectrum=True, causal=True)
    assert frames.end[:3].tolist() == [256, 512, 768]
    assert frames.energies.shape == (len(frames), 4)
    assert frames.spectrum.shape == (len(frames), 512)
    frame = next(iter(frames))
    assert frame.time == 256 / CLIP["sampleRate"] and frame.energies.shape == (4,)
    # The default model: six features per frame and the power spectrum of its 16 ms window (353 samples -> 512).
    frames = analyze_buffer(CLIP["samples"], CLIP["sampleRate"], preset="default", include_energies=True, include_spectrum=True, causal=True)
    assert frames.energies.shape == (len(frames), 6) and frames.spectrum.shape == (len(frames), 256)
    assert frames.end[:2].tolist() == [221, 441]  # 22050 / 100 = 220.5 rounds up, as in JavaScript


@pytest.mark.parametrize(
    "kwargs, fragment",
    [
        ({"preset": "nope"}, 'unknown preset "nope"'),
        ({"fft_size": 1000}, "fft_size must be a power of two"),
        ({"smoothing": 1.5}, "smoothing must be a number in [0, 0.999]"),
        ({"frame_rate": 60, "hop_size": 10}, "not both"),
        ({"band_edges": [0, 500, 400]}, "band_edges must be increasing"),
        ({"vocal_tract": float("nan")}, "vocal_tract must be a number"),
    ],
)
def test_bad_options_raise_prefixed_errors(kwargs, fragment):
    with pytest.raises(LipSyncError) as caught:
        analyze_buffer(np.zeros(100), 16000, **kwargs)
    assert str(caught.value).startswith("lipsync-live: ") and fragment in str(caught.value)


def test_bad_sample_rate():
    with pytest.raises(LipSyncError, match="sample_rate must be a number in"):
        LipSyncEngine(100)


@pytest.mark.parametrize("options, name", [({"fft_size": 2048}, "fft_size"), ({"band_edges": [0, 400, 800]}, "band_edges")])
def test_options_that_do_not_apply_to_the_default_model_are_refused(options, name):
    with pytest.raises(LipSyncError, match=f"{name} does not apply to the default model"):
        LipSyncEngine(44100, **options)
    engine = LipSyncEngine(44100, preset="paper")
    with pytest.raises(LipSyncError, match="does not apply to the default model"):
        engine.set_options(preset="default", **options)
    assert engine.options.preset == "paper"
    assert LipSyncEngine(44100, preset="paper", **options).options.preset == "paper"
    default = LipSyncEngine(44100)
    default.set_options(sensitivity=0.6)
    assert default.options.sensitivity == 0.6


def test_the_rounding_reference_never_rises_above_its_start():
    """A dark /u/ said for 8 s keeps its kiss (as in TypeScript's default-model test): the running median of the
    vowels' rounding balance lies far above the reference's start, and following it would fade the kiss."""
    fs, segment = 16000, 0.4
    state, noise = 3, []
    for _ in range(fs * 8):
        state = (state * 1664525 + 1013904223) % 2**32
        noise.append(1e-4 * (state / 2**31 - 1))
    flat = np.array(noise)
    n = np.arange(flat.size)
    for s in range(int(8 / segment)):
        start, end = round(s * segment * fs), min(flat.size, round((s + 0.7) * segment * fs))
        for h in range(1, 47):
            f = h * 150
            gain = sum(1 / (1 + ((f - formant) / 100) ** 2) for formant in (300, 700, 2500)) / h
            flat[start:end] += 0.1 * gain * np.sin(2 * np.pi * f * n[start:end] / fs)
    pole = np.exp(-2 * np.pi * 500 / fs)
    dark, level = np.empty_like(flat), 0.0
    for i, x in enumerate(flat):
        level = (1 - pole) * x + pole * level
        dark[i] = 3 * level
    frames = analyze_buffer(dark.astype(np.float32), fs)

    def kiss_between(lo, hi):
        inside = [f.kiss for f in frames if lo < f.time < hi and 0.05 < (f.time - 0.05) % segment < 0.25]
        return sum(inside) / len(inside)

    early = kiss_between(1, 2)
    assert early > 0.6
    assert kiss_between(7, 8) > 0.95 * early


def test_a_sibilant_between_two_vowels_keeps_the_teeth_a_little_apart(monkeypatch):
    """The fricative jaw floor (as in TypeScript's default-model test): a dense comb of sines at 3-8 kHz between two
    vowels has nothing in the jaw band, so the jaw level alone would close the mouth; the floor keeps
    fricativeJawFloor times the fricative weight."""
    from types import MappingProxyType

    from lipsync_live import default_model
    from lipsync_live.default_model import DEFAULT_MODEL_TUNING

    fs = 48000
    samples = np.zeros(round(fs * 1.8))
    n = np.arange(samples.size)

    def vowel(start, end):
        lo, hi = round(start * fs), round(end * fs)
        for h in range(1, 27):
            f = h * 150
            gain = sum(1 / (1 + ((f - formant) / 120) ** 2) for formant in (800, 1200, 2500)) / h
            samples[lo:hi] += 0.1 * gain * np.sin(2 * np.pi * f * n[lo:hi] / fs)

    vowel(0.5, 0.8)
    state, lo, hi = 7, round(0.8 * fs), round(1.0 * fs)
    for k, f in enumerate(range(3000, 8001, 25)):
        state = (state * 1664525 + 1013904223) % 2**32
        phase = np.pi * (state / 2**31 - 1)
        samples[lo:hi] += 0.003 * np.sin(2 * np.pi * f * n[lo:hi] / fs + phase)
    vowel(1.0, 1.3)
    signal = samples.astype(np.float32)

    floor = DEFAULT_MODEL_TUNING["fricativeJawFloor"]
    assert floor > 0
    on = analyze_buffer(signal, fs, causal=True)
    without = MappingProxyType({**DEFAULT_MODEL_TUNING, "fricativeJawFloor": 0})
    monkeypatch.setattr(default_model, "DEFAULT_MODEL_TUNING", without)
    off = analyze_buffer(signal, fs, causal=True)
    kiss, closed, mouth = on.weights.T
    _, closed_off, mouth_off = off.weights.T
    # Only ever raised, only where the fricative weight is up, and the fricative weight itself unchanged.
    assert (mouth >= mouth_off - 1e-12).all()
    assert np.array_equal(closed, closed_off)
    assert (closed[mouth > mouth_off + 1e-9] > 0).all()
    hiss = (on.time > 0.86) & (on.time < 1.0)
    assert (closed[hiss] > 0.7).all()
    assert mouth_off[hiss].max() < 0.03
    assert (mouth[hiss] > 0.7 * floor).all()
    late = (on.time > 0.92) & (on.time < 1.0)
    assert np.abs(mouth[late] - floor * closed[late]).max() < 0.005
    assert (mouth[on.time < 0.5] == 0).all()
    assert mouth[(on.time > 0.6) & (on.time < 0.8)].min() > 0.3
