"""Parity with the TypeScript engine on the language-neutral vectors in ../test-vectors.

Each expected vector is checked stage by stage in pipeline order (frame clock, band bins,
magnitudes, smoothed, decibels, processed, energies, weights), and the first stage that drifts
fails the test with its name, so a porting mistake points at where it happened. The vocal-tract
vectors check the default model's estimator the same way: formants, formant spacing, which frames
are vowel nuclei, the running gamma estimate.
"""

from __future__ import annotations

import numpy as np
import pytest

from conftest import PARITY_DEVIATIONS, VECTORS_DIR, load_json
from lipsync_live import LipSyncEngine, PaperModel, analyze_buffer, blackman_window, resolve_options
from lipsync_live.default_model import DEFAULT_MODEL_TUNING, DefaultModel
from lipsync_live.vocal_tract import FormantSpacing, VocalTractEstimator

MANIFEST = load_json(VECTORS_DIR / "manifest.json")
STAGES = ("magnitudes", "smoothed", "decibels", "processed", "energies", "weights")


def expected_array(values) -> np.ndarray:
    """JSON numbers to float64, with null (an exact zero magnitude in dB) as -inf."""
    return np.array([-np.inf if value is None else value for value in values], dtype=np.float64)


def check_stage(stage: str, actual, expected, tolerance: float, context: str) -> None:
    actual = np.asarray(actual, dtype=np.float64)
    expected = np.asarray(expected, dtype=np.float64)
    assert actual.shape == expected.shape, f"{context}: stage {stage} has shape {actual.shape}, expected {expected.shape}"
    minus_infinity = np.isneginf(expected)
    mismatched_infinity = minus_infinity != np.isneginf(actual)
    assert not mismatched_infinity.any(), (
        f"{context}: stage {stage} drifts: -inf (null) at {np.flatnonzero(mismatched_infinity)[:5]} differs"
    )
    finite = ~minus_infinity
    assert np.isfinite(actual[finite]).all(), f"{context}: stage {stage} has a non-finite value where a number is expected"
    deviation = np.abs(actual[finite] - expected[finite]) / np.maximum(1.0, np.abs(expected[finite]))
    worst = float(deviation.max()) if deviation.size else 0.0
    PARITY_DEVIATIONS[stage] = max(PARITY_DEVIATIONS.get(stage, 0.0), worst)
    assert worst <= tolerance, f"{context}: stage {stage} drifts by {worst:.3e} (tolerance {tolerance:.0e})"


@pytest.mark.parametrize("name", MANIFEST["windows"])
def test_window(name, tolerances):
    vector = load_json(VECTORS_DIR / name)
    assert vector["alpha"] == 0.16
    check_stage("window", blackman_window(vector["fftSize"], vector["alpha"]), vector["window"], tolerances["window"], name)


@pytest.mark.parametrize("name", MANIFEST["expected"])
def test_expected_vector(name, tolerances):
    verify_vector(name, tolerances)


def test_a_port_mistake_fails_at_the_stage_where_it_happens(monkeypatch, tolerances):
    import lipsync_live.analyser as analyser_module
    import lipsync_live.engine as engine_module

    # The deliberately broken runs below must not count in the parity summary.
    monkeypatch.setattr(__name__ + ".PARITY_DEVIATIONS", {})

    # A Blackman window with the wrong alpha: the frame clock and bins still agree, the magnitudes do not.
    real_window = analyser_module.blackman_window
    with monkeypatch.context() as patch:
        patch.setattr(analyser_module, "blackman_window", lambda length, alpha=0.16: real_window(length, 0.2))
        with pytest.raises(AssertionError, match="stage magnitudes drifts"):
            verify_vector("expected/paper--speech.json", tolerances)
    # Smoothing in dB instead of on linear magnitudes: the magnitudes agree, the smoothed values do not.
    real_smooth = analyser_module.SpectrumAnalyser.smooth

    def smooth_in_decibels(self, magnitudes):
        with np.errstate(divide="ignore"):
            decibels = 20 * np.log10(magnitudes)
        return 10 ** (real_smooth(self, np.where(np.isfinite(decibels), decibels, 0.0)) / 20)

    with monkeypatch.context() as patch:
        patch.setattr(analyser_module.SpectrumAnalyser, "smooth", smooth_in_decibels)
        with pytest.raises(AssertionError, match="stage smoothed drifts"):
            verify_vector("expected/paper--speech.json", tolerances)
    # Band edges one bin off: caught by the band-bin check before any spectrum is compared.
    real_bins = engine_module.band_bins
    with monkeypatch.context() as patch:
        patch.setattr(engine_module, "band_bins", lambda *args: real_bins(*args) + 1)
        with pytest.raises(AssertionError, match="band bins differ"):
            verify_vector("expected/paper--speech.json", tolerances)


@pytest.mark.parametrize("name", MANIFEST["vowels"])
def test_paper_vowel_vector(name, tolerances):
    """The opt-in vowel stage on the paper model's path: the paper's weights unchanged, the five vowel weights."""
    vector, samples, sample_rate = load_vector(name)
    frames = analyze_buffer(samples, sample_rate, preset=vector["preset"], vowels=True, causal=True)
    assert frames.end.tolist() == vector["frames"]["end"], f"{name}: the frame clock differs"
    plain = analyze_buffer(samples, sample_rate, preset=vector["preset"], causal=True)
    assert np.array_equal(frames.weights, plain.weights), f"{name}: the vowel stage changed the paper's weights"
    assert plain.vowels is None
    check_stage("weights", frames.weights, vector["frames"]["weights"], tolerances["weights"], name)
    check_stage("vowels", frames.vowels, vector["frames"]["vowels"], tolerances["vowels"], name)


def load_vector(name):
    """An expected-output vector, its input samples (float64) and their sample rate."""
    vector = load_json(VECTORS_DIR / name)
    source = load_json(VECTORS_DIR / vector["input"])
    return vector, np.array(source["samples"], dtype=np.float64), vector["sampleRate"]


def verify_vector(name, tolerances):
    vector, samples, sample_rate = load_vector(name)
    options = resolve_options(preset=vector["preset"])
    assert options.fft_size == vector["params"]["fftSize"] and options.frame_rate == vector["params"]["frameRate"]
    assert options.model == vector["params"]["model"]
    is_default_model = options.model == "default"

    frames = analyze_buffer(samples, sample_rate, preset=vector["preset"], include_energies=True, include_spectrum=is_default_model, causal=True)
    expected_ends = vector["frames"]["end"]
    assert frames.end.tolist() == expected_ends, f"{name}: the frame clock (end sample of each frame) differs"
    assert frames.time.tolist() == vector["frames"]["time"], f"{name}: frame times differ"

    if is_default_model:
        # The default model's stages: the power spectrum of three frames, then its six features and the weights of every frame.
        for spectrum in vector["spectra"]:
            index = spectrum["frame"]
            check_stage("powerDb", frames.spectrum[index], spectrum["powerDb"], tolerances["powerDb"], f"{name} frame {index}")
        check_stage("features", frames.energies, vector["frames"]["energies"], tolerances["energies"], f"{name} (every frame)")
        check_stage("weights", frames.weights, vector["frames"]["weights"], tolerances["weights"], f"{name} (every frame)")
        check_stage("vowels", frames.vowels, vector["frames"]["vowels"], tolerances["vowels"], f"{name} (every frame)")
        return

    model = PaperModel(options, sample_rate)
    assert model.bins.tolist() == vector["bandBins"], f"{name}: band bins differ"

    # Every frame runs through the chain (smoothing links them); the picked ones are compared stage by stage.
    size = options.fft_size
    padded = np.concatenate([np.zeros(size), samples.astype(np.float32).astype(np.float64)])
    blocks = np.stack([padded[end : end + size] for end in expected_ends])
    stages = model.stages(blocks)
    for spectrum in vector["spectra"]:
        index = spectrum["frame"]
        for stage in STAGES:
            check_stage(stage, stages[stage][index], expected_array(spectrum[stage]), tolerances[stage], f"{name} frame {index}")

    check_stage("energies", frames.energies, vector["frames"]["energies"], tolerances["energies"], f"{name} (every frame)")
    check_stage("weights", frames.weights, vector["frames"]["weights"], tolerances["weights"], f"{name} (every frame)")


@pytest.mark.parametrize("name", MANIFEST["vocalTract"])
def test_vocal_tract_vector(name, tolerances):
    verify_vocal_tract(name, tolerances)


def test_an_estimator_port_mistake_fails_at_its_stage(monkeypatch, tolerances):
    import lipsync_live.vocal_tract as vocal_tract_module

    monkeypatch.setattr(__name__ + ".PARITY_DEVIATIONS", {})
    # No pre-emphasis: the LPC sees a steeper spectrum and reads other formants.
    changed = dict(vocal_tract_module.VOCAL_TRACT_ESTIMATION, preEmphasis=0.0)
    with monkeypatch.context() as patch:
        patch.setattr(vocal_tract_module, "VOCAL_TRACT_ESTIMATION", changed)
        with pytest.raises(AssertionError, match="stage (formants|formantSpacing) drifts"):
            verify_vocal_tract("expected/vocal-tract--child-vowels.json", tolerances)
    # A reference vocal tract of 15 cm instead of 17: the formants agree, the estimate does not.
    with monkeypatch.context() as patch:
        patch.setattr(vocal_tract_module, "REFERENCE_FORMANT_SPACING_HZ", 35000 / 30)
        with pytest.raises(AssertionError, match="stage gammaEstimate drifts"):
            verify_vocal_tract("expected/vocal-tract--child-vowels.json", tolerances)


def verify_vocal_tract(name, tolerances):
    vector, samples, sample_rate = load_vector(name)
    stages = vector["frames"]
    options = resolve_options(preset="default", include_energies=True, include_spectrum=True)
    hop = 1 / options.frame_rate
    engine = LipSyncEngine(sample_rate, preset="default", include_energies=True, include_spectrum=True)
    frames = engine.push(samples)
    assert frames.end.tolist() == stages["end"], f"{name}: the frame clock (end sample of each frame) differs"

    # The power spectrum of every frame, as the model computes it, then FormantSpacing.measure on each.
    model = DefaultModel(options, sample_rate, hop)
    assert (model.history_length, model.fft_size) == (vector["windowLength"], vector["fftSize"])
    length = model.history_length
    padded = np.concatenate([np.zeros(length), samples.astype(np.float32).astype(np.float64)])
    power = model.power_spectra(np.stack([padded[end : end + length] for end in stages["end"]]))
    assert np.array_equal(10 * np.log10(power + 1e-14), frames.spectrum), f"{name}: the rebuilt spectra are not the engine's"
    spacing = FormantSpacing(sample_rate / model.fft_size, model.fft_size >> 1)
    assert spacing.top_bin == vector["topBin"], f"{name}: the analysis band's top bin differs"
    measured, formants = [], []
    for index, row in enumerate(power):
        value = spacing.measure(row)
        measured.append(value)
        expected_formants = stages["formants"][index]
        if expected_formants is not None and np.isfinite(value):
            formants.append((list(spacing.formants), expected_formants))
    measured = np.array(measured)
    expected_spacing = np.array([np.nan if v is None else v for v in stages["formantSpacing"]])
    missing = np.isnan(measured) != np.isnan(expected_spacing)
    assert not missing.any(), f"{name}: stage formantSpacing drifts: three formants found or not at frames {np.flatnonzero(missing)[:5]}"
    if formants:
        check_stage("formants", [f for f, _ in formants], [f for _, f in formants], tolerances["formants"], name)
    finite = ~np.isnan(expected_spacing)
    check_stage("formantSpacing", measured[finite], expected_spacing[finite], tolerances["formantSpacing"], name)

    # The running estimate from the spacing of the vector's vowel frames, then the engine's own vowel frames
    # (from its gate and jaw-band level), which fed the same estimate to its model.
    estimator = VocalTractEstimator()
    estimates = []
    for index, is_vowel in enumerate(stages["vowel"]):
        if is_vowel:
            estimator.add_spacing(measured[index], hop)
        estimates.append(estimator.gamma)
    check_stage("gammaEstimate", estimates, stages["gamma"], tolerances["gammaEstimate"], name)
    t = DEFAULT_MODEL_TUNING
    open_level = np.clip((frames.energies[:, 1] + t["openRangeDb"]) / t["openRangeDb"], 0, 1)
    vowel = (frames.energies[:, 4] >= t["vowelGate"]) & (open_level >= t["vowelLevel"])
    assert vowel.tolist() == stages["vowel"], f"{name}: the vowel frames differ at {np.flatnonzero(vowel != stages['vowel'])[:5]}"
    assert engine.model.vocal_tract.gamma == estimator.gamma, f"{name}: the engine's estimate differs"
