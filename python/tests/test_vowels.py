"""The vowel stage (``lipsync_live.vowels``): options, the paper path's opt-in, the offline shift. The TypeScript
parity of every frame's five weights is checked by the test vectors (``test_vectors.py``)."""

import math

import numpy as np
import pytest

from lipsync_live import LipSyncError
from lipsync_live.engine import LipSyncEngine
from lipsync_live.offline import OfflineAnalysis, analyze_buffer
from lipsync_live.options import resolve_options

from conftest import FIXTURES_DIR
from lipsync_live.wav import read_wav


def speech_samples():
    return read_wav(FIXTURES_DIR / "speech-22050.wav")


def speech_power_frames(size=512):
    """The speech fixture's 16 ms Hann-windowed power spectra every 10 ms (the default model's scale), and its rate."""
    samples, rate = speech_samples()
    length = round(0.016 * rate)
    window = 0.5 - 0.5 * np.cos(2 * np.pi * (np.arange(length) + 0.5) / length)
    frames = []
    for end in range(length, len(samples), round(0.01 * rate)):
        spectrum = np.fft.rfft(samples[end - length : end] * window, n=size)[: size >> 1]
        frames.append((spectrum.real**2 + spectrum.imag**2) * (4 / (length * length)))
    return frames, rate


def test_vowels_are_on_under_the_default_model_and_opt_in_under_the_paper_model():
    assert resolve_options(preset="default").vowels is True
    assert resolve_options(preset="paper").vowels is False
    assert resolve_options(preset="default", vowels=False).vowels is False
    assert resolve_options(preset="paper", vowels=True).vowels is True


def test_a_vowels_option_other_than_true_or_false_is_refused():
    with pytest.raises(LipSyncError, match=r"^lipsync-live: vowels must be true or false \(got 1\)"):
        resolve_options(vowels=1)


def test_opting_in_leaves_the_paper_weights_bit_exact():
    samples, rate = speech_samples()
    plain = analyze_buffer(samples, rate, preset="paper", causal=True)
    opted = analyze_buffer(samples, rate, preset="paper", vowels=True, causal=True)
    assert plain.vowels is None
    assert np.array_equal(plain.weights, opted.weights)
    assert opted.vowels.shape == (len(opted), 5)


def test_the_weights_stay_in_range_and_share_the_voiced_level():
    samples, rate = speech_samples()
    frames = analyze_buffer(samples, rate, preset="default", causal=True)
    assert frames.vowels.min() >= 0 and frames.vowels.max() <= 1
    assert frames.vowels.sum(axis=1).max() <= 1 + 1e-12
    # Before the first sound every weight is 0.
    assert frames.vowels[0].tolist() == [0.0] * 5


def test_the_offline_bake_shifts_the_vowels_with_the_weights():
    samples, rate = speech_samples()
    live = analyze_buffer(samples, rate, preset="default", causal=True)
    baked = analyze_buffer(samples, rate, preset="default")
    delay = OfflineAnalysis(rate, preset="default").delay_seconds
    # The baked frame at t is the live frame at t + delay, linearly interpolated: the weights and the vowels alike.
    # (The last frames read the silence the bake appends after the audio, which the live run never hears.)
    inside = baked.time + delay <= live.time[-1]
    target = baked.time[inside] + delay
    for column in range(3):
        shifted = np.interp(target, live.time, live.weights[:, column])
        assert np.allclose(baked.weights[inside, column], shifted, atol=1e-12)
    for column in range(5):
        shifted = np.interp(target, live.time, live.vowels[:, column])
        assert np.allclose(baked.vowels[inside, column], shifted, atol=1e-12)
    assert inside.sum() > 0.9 * len(baked)


def test_switching_vowels_off_and_on_while_running():
    samples, rate = speech_samples()
    engine = LipSyncEngine(rate, preset="default")
    assert engine.push(samples[:4000]).vowels is not None
    engine.set_options(vowels=False)
    assert engine.push(samples[4000:6000]).vowels is None
    engine.set_options(vowels=True)
    assert engine.push(samples[6000:8000]).vowels is not None


def test_the_formant_tracker_reads_speech_frames_only_and_the_default_model_shares_it(monkeypatch):
    from lipsync_live.vocal_tract import FormantSpacing
    from lipsync_live.vowels import VOWEL_TUNING, FormantTracker

    samples, rate = speech_samples()
    powers, _ = speech_power_frames()
    tracker = FormantTracker(rate, 512)
    tracker.set_hop(0.01)
    assert list(tracker.formants) == [0.0, 0.0, 0.0]
    read = 0
    for power in powers:
        kept = list(tracker.formants)
        # Below measureGate nothing is read and the last formants stay.
        assert tracker.measure(power, VOWEL_TUNING["measureGate"] - 0.01) is False
        assert list(tracker.formants) == kept and tracker.fresh is False
        if tracker.measure(power, 1.0):
            read += 1
            f1, f2, f3 = tracker.formants
            assert 0 < f1 < f2 < f3 < 5000
    assert read > 20

    calls = []
    original = FormantSpacing.measure

    def counted(self, power):
        calls.append(1)
        return original(self, power)

    monkeypatch.setattr(FormantSpacing, "measure", counted)

    def count(vowels):
        calls.clear()
        # gamma fixed: its own estimator reads formants too, and is not what is counted here.
        analyze_buffer(samples, rate, preset="default", vocal_tract=1, vowels=vowels, causal=True)
        return len(calls)

    with_vowels = count(True)
    assert with_vowels > 50
    assert count(False) == with_vowels


def test_the_tracker_lends_the_gamma_estimator_its_reading(monkeypatch):
    from lipsync_live.vocal_tract import FormantSpacing
    from lipsync_live.vowels import VOWEL_TUNING, FormantTracker

    samples, rate = speech_samples()
    powers, _ = speech_power_frames()
    tracker = FormantTracker(rate, 512)
    tracker.set_hop(0.01)
    same = FormantSpacing(rate / 512, 256)
    assert (tracker.wide_reader.order, tracker.wide_reader.top_bin) == (same.order, same.top_bin)
    assert tracker.wide_spacing is None
    compared = 0
    for power in powers:
        assert tracker.measure(power, VOWEL_TUNING["measureGate"] - 0.01) is False
        assert tracker.wide_spacing is None
        tracker.measure(power, 1.0)
        expected = same.measure(power)
        assert tracker.wide_spacing == expected or (math.isnan(tracker.wide_spacing) and math.isnan(expected))
        compared += math.isfinite(expected)
    assert compared > 20

    # With gamma auto the default model's estimator measures no frame of its own: one reader sees every call.
    readers = set()
    original = FormantSpacing.measure

    def recorded(self, power):
        readers.add(id(self))
        return original(self, power)

    monkeypatch.setattr(FormantSpacing, "measure", recorded)
    frames = analyze_buffer(samples, rate, preset="default", vocal_tract="auto", include_energies=True, causal=True)
    assert len(readers) == 1
    # The last feature is the gamma in use: the estimator did get the spacings.
    assert frames.energies[-1, 5] != 1
