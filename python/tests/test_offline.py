"""The offline bake aligned with the audio (``lipsync_live.offline``), mirroring test/core/offline.test.ts."""

import math

import numpy as np
import pytest

from lipsync_live import (
    PRESET_NAMES,
    LipSyncEngine,
    LipSyncError,
    OfflineAnalysis,
    analysis_delay_seconds,
    analyze_buffer,
    resolve_options,
)
from lipsync_live.wav import read_wav

from conftest import FIXTURES_DIR


def burst(rate, before, seconds, after):
    """A vowel-like harmonic tone (F1 800 Hz) with silence before and after."""
    out = np.zeros(round(rate * (before + seconds + after)))
    first, count = round(rate * before), round(rate * seconds)
    n = np.arange(count)
    for h in range(1, 27):
        f = h * 150
        gain = sum(1 / (1 + ((f - formant) / 120) ** 2) for formant in (800, 1200, 2500)) / h
        out[first : first + count] += 0.1 * gain * np.sin(2 * np.pi * f * n / rate)
    return out.astype(np.float32)


def centre(frames):
    return float(np.sum(frames.weights[:, 2] * frames.time) / np.sum(frames.weights[:, 2]))


def test_delay_from_the_preset_parameters():
    for rate in (16000, 44100):
        paper = resolve_options(preset="paper")
        assert analysis_delay_seconds(paper, 1024, rate, 1 / 60) == pytest.approx(512 / rate + 1.5 / 60, abs=1e-12)
    release = -1 / 60 / math.log(0.4)
    poles = [math.exp(-0.01 / t) / (1 - math.exp(-0.01 / t)) for t in (release / 2, release)]
    expected = 128 / 16000 + (poles[0] + poles[1]) / 2 * 0.01
    delay = analysis_delay_seconds(resolve_options(preset="default"), 256, 16000, 0.01)
    assert delay == pytest.approx(expected, abs=1e-12)
    assert OfflineAnalysis(16000).delay_seconds == pytest.approx(0.017319, abs=1e-9)
    assert OfflineAnalysis(16000, smoothing=0).delay_seconds == 0.008
    assert OfflineAnalysis(16000, causal=True).delay_seconds == 0


def test_causal_is_the_live_engine_and_offline_keeps_the_grid():
    samples, rate = read_wav(FIXTURES_DIR / "speech-22050.wav")
    for preset in PRESET_NAMES:
        live = LipSyncEngine(rate, preset=preset).push(samples)
        causal = analyze_buffer(samples, rate, preset=preset, causal=True)
        assert np.array_equal(causal.weights, live.weights) and np.array_equal(causal.time, live.time)
        offline = analyze_buffer(samples, rate, preset=preset)
        assert np.array_equal(offline.time, live.time) and np.array_equal(offline.end, live.end)
        assert not np.array_equal(offline.weights, live.weights)


def test_offline_weights_are_the_causal_run_at_t_plus_delay():
    samples, rate = read_wav(FIXTURES_DIR / "speech-22050.wav")
    for preset in PRESET_NAMES:
        offline = analyze_buffer(samples, rate, preset=preset)
        delay = OfflineAnalysis(rate, preset=preset).delay_seconds
        padded = LipSyncEngine(rate, preset=preset).push(np.concatenate([samples, np.zeros(rate // 5)]))
        for i in (0, 1, 2, 100, len(offline) - 2, len(offline) - 1):
            target = offline.time[i] + delay
            j = int(np.searchsorted(padded.time, target, side="right")) - 1
            f = (target - padded.time[j]) / (padded.time[j + 1] - padded.time[j])
            a, b = padded.weights[j], padded.weights[j + 1]
            assert np.array_equal(offline.weights[i], a + (b - a) * f), f"{preset} frame {i}"


def test_streaming_gives_the_whole_buffer_frames():
    samples, rate = read_wav(FIXTURES_DIR / "speech-22050.wav")
    whole = analyze_buffer(samples, rate, include_energies=True)
    analysis = OfflineAnalysis(rate, include_energies=True)
    blocks, at, sizes = [], 0, [1, 127, 4096, 5, 1000, 3, 220, 221]
    for index in range(10**6):
        if at >= len(samples):
            break
        size = sizes[index % len(sizes)]
        blocks.append(analysis.push(samples[at : at + size]))
        at += size
    blocks.append(analysis.finish())
    assert np.array_equal(np.concatenate([b.weights for b in blocks]), whole.weights)
    assert np.array_equal(np.concatenate([b.energies for b in blocks]), whole.energies)
    assert np.array_equal(np.concatenate([b.time for b in blocks]), whole.time)
    with pytest.raises(LipSyncError, match="push after finish"):
        analysis.push(np.zeros(1))


def test_a_burst_is_centred_where_it_is():
    for preset, rate in (("default", 16000), ("default", 48000), ("paper", 16000), ("paper", 44100)):
        samples = burst(rate, 0.3, 0.2, 0.3)
        causal = centre(analyze_buffer(samples, rate, preset=preset, causal=True))
        offline = centre(analyze_buffer(samples, rate, preset=preset))
        assert causal - offline == pytest.approx(OfflineAnalysis(rate, preset=preset).delay_seconds, abs=1e-3)
        assert abs(offline - 0.4) < (1 / 60 if preset == "paper" else 0.01)


def test_the_last_frames_of_a_file_ending_in_speech_are_produced():
    samples = burst(16000, 0.2, 0.3, 0)
    offline = analyze_buffer(samples, 16000)
    assert len(offline) == len(analyze_buffer(samples, 16000, causal=True))
    assert offline.time[-1] == 0.5 and offline.weights[-2, 2] > 0.3


def test_causal_must_be_a_boolean():
    with pytest.raises(LipSyncError, match="causal must be true or false"):
        analyze_buffer(np.zeros(100), 16000, causal="yes")
