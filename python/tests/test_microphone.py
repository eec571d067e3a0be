"""``live --osc`` from a real microphone path, end to end: PulseAudio with a null sink of this test's own, speech
played into it with ``paplay``, captured by sounddevice (PortAudio, ALSA's ``pulse`` device) in the real command,
sent over OSC to a real UDP receiver, and compared with the file analysis of the same speech.

Skips only when PulseAudio is not installed (``bash scripts/setup.sh`` installs it, PortAudio and sounddevice).
The server is started if none answers, as test/helpers/firefox.ts does; the test leaves the default source alone
(other tests share the server) and points the command at its sink's monitor with ``PULSE_SOURCE``.
"""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from conftest import FIXTURES_DIR, PYTHON_DIR
from lipsync_live import analyze_buffer
from lipsync_live.osc import decode_packet
from lipsync_live.wav import read_wav
from test_live import Receiver

SPEECH = FIXTURES_DIR / "speech-22050.wav"
SINK = "lipsync_live_mic"


def _run(*command: str) -> subprocess.CompletedProcess:
    return subprocess.run(command, capture_output=True, text=True, timeout=30, check=False)


def pulse_sink(rate: int) -> str:
    """Makes sure a PulseAudio server answers and has the null sink :data:`SINK` (mono, ``rate`` Hz, 100 % volume,
    so its monitor carries the played samples unchanged); returns the monitor source's name."""
    missing = [command for command in ("pulseaudio", "pactl", "paplay") if shutil.which(command) is None]
    if missing:
        pytest.skip(f"PulseAudio is not installed ({', '.join(missing)} not found): bash scripts/setup.sh installs it")
    if _run("pactl", "info").returncode != 0:
        # --exit-idle-time=-1: the server stays up for the other tests; -D returns once it is ready (as root it warns).
        started = _run("pulseaudio", "-D", "--exit-idle-time=-1")
        for _ in range(50):
            if _run("pactl", "info").returncode == 0:
                break
            time.sleep(0.1)
        else:
            raise AssertionError(f"could not start a PulseAudio server: {started.stdout}{started.stderr}")
    sinks = [line.split("\t")[1] for line in _run("pactl", "list", "short", "sinks").stdout.splitlines()]
    if SINK not in sinks:
        loaded = _run("pactl", "load-module", "module-null-sink", f"sink_name={SINK}", f"rate={rate}", "channels=1",
                      f"sink_properties=device.description={SINK}")  # fmt: skip
        assert loaded.returncode == 0, f"could not load module-null-sink: {loaded.stderr}"
    assert _run("pactl", "set-sink-volume", SINK, "100%").returncode == 0
    return f"{SINK}.monitor"


def wait_for_capture(monitor: str, process: subprocess.Popen) -> None:
    """Waits until a record stream is open on ``monitor`` (the command has opened the microphone)."""
    sources = dict(line.split("\t")[1::-1][:2] for line in _run("pactl", "list", "short", "sources").stdout.splitlines())
    index = sources[monitor]
    for _ in range(300):
        outputs = [line.split("\t") for line in _run("pactl", "list", "short", "source-outputs").stdout.splitlines()]
        if any(len(fields) > 1 and fields[1] == index for fields in outputs):
            return
        assert process.poll() is None, "the command stopped before it opened the microphone"
        time.sleep(0.1)
    raise AssertionError(f"no record stream opened on {monitor} within 30 s")


def shifted(samples: np.ndarray, offset: int, length: int) -> np.ndarray:
    """What a capture that starts ``offset`` samples into the file (before it, when negative) holds, padded with the
    null sink's silence to ``length`` samples."""
    audio = samples[offset:] if offset >= 0 else np.concatenate([np.zeros(-offset, dtype=np.float32), samples])
    return np.concatenate([audio, np.zeros(max(0, length - audio.shape[0]), dtype=np.float32)])[:length]


def test_live_osc_from_the_microphone_matches_the_file_analysis():
    samples, rate = read_wav(SPEECH)
    monitor = pulse_sink(rate)
    receiver = Receiver()
    command = [sys.executable, "-m", "lipsync_live", "live", "--osc", f"127.0.0.1:{receiver.port}", "--device", "pulse",
               "--sample-rate", str(rate)]  # fmt: skip
    env = {**os.environ, "PYTHONPATH": str(PYTHON_DIR), "PULSE_SOURCE": monitor}
    live = subprocess.Popen(command, stderr=subprocess.PIPE, env=env)
    try:
        banner = live.stderr.readline().decode()
        assert banner.startswith("lipsync-live: sending OSC from the microphone"), banner
        wait_for_capture(monitor, live)
        played_at = time.monotonic()
        player = _run("paplay", f"--device={SINK}", "--volume=65536", str(SPEECH))
        assert player.returncode == 0, player.stderr
        time.sleep(0.5)
    finally:
        live.send_signal(signal.SIGINT)
        try:
            _, rest = live.communicate(timeout=30)
        finally:
            live.kill()
            receiver.close()
    stderr = (banner.encode() + rest).decode()
    assert live.returncode == 0, stderr
    assert "Traceback" not in stderr
    arrivals = receiver.arrivals
    packets = [dict(decode_packet(packet)) for packet in receiver.packets]
    assert len(packets) > 300, f"{len(packets)} frames arrived for 4.4 s of speech: {stderr}"
    weights = np.array([p["/lipsync/weights"] for p in packets], dtype=np.float64)
    times = np.array([p["/lipsync/time"][0] for p in packets])
    count = weights.shape[0]

    # The capture starts at an unknown point of the playback. Coarse: the frame lag that best lines up mouthOpen with
    # the file's causal frames; fine: the sample offset, within two hops of it, whose analysis gives these frames.
    reference = analyze_buffer(samples, rate, causal=True)
    hop = rate / 100
    n = 1 << int(np.ceil(np.log2(count + len(reference) + 1)))
    a = weights[:, 2] - weights[:, 2].mean()
    b = reference.weights[:, 2] - reference.weights[:, 2].mean()
    correlation = np.fft.irfft(np.fft.rfft(a, n) * np.conj(np.fft.rfft(b, n)), n)
    lag = int(np.argmax(correlation))
    lag = lag - n if lag > n // 2 else lag  # received frame j shows file frame j - lag
    centre = int(round(-lag * hop))
    head = min(count, 150)
    length = int(round(times[-1] * rate)) + 1

    def deviation(offset: int, frames: int) -> float:
        # Only the audio those frames analysed: the search runs this some 900 times.
        audio = shifted(samples, offset, int(round(times[frames - 1] * rate)) + 1)
        expected = analyze_buffer(audio, rate, causal=True)
        return float(np.abs(weights[:frames] - expected.weights[:frames]).max())

    candidates = range(centre - int(2 * hop), centre + int(2 * hop) + 1)
    offset = min(candidates, key=lambda o: deviation(o, head))
    worst = deviation(offset, count)
    expected = analyze_buffer(shifted(samples, offset, length), rate, causal=True)
    overflowed = "overflowed" in stderr
    # End to end: when the play started, where each frame's audio was in the file, when its packet arrived.
    position = times + offset / rate
    latency = np.array(arrivals) - (played_at + position)
    speaking = (position > 0) & (position < samples.shape[0] / rate)
    print(
        f"\nmicrophone: {count} frames, capture starts {offset} samples ({offset / rate * 1000:.1f} ms) into the file, "
        f"max deviation from the file analysis {worst:.2e}, overflow reported: {overflowed}; "
        f"play-to-OSC latency while the speech plays: median {np.median(latency[speaking]) * 1000:.0f} ms, "
        f"p95 {np.percentile(latency[speaking], 95) * 1000:.0f} ms"
    )
    assert expected.weights.shape[0] >= count
    assert weights[:, 2].max() > 0.3, "the captured speech should open the mouth"
    if not overflowed:
        # Same sample rate everywhere and 100 % volumes: the monitor carries the file's samples unchanged, so at the
        # right offset the frames are the file analysis' frames, up to OSC's float32.
        assert worst < 1e-6, f"offset {offset}: {worst}"
    else:
        # PortAudio lost audio (a loaded machine): the frames after the loss are shifted; the speech must still be
        # the file's, frame for frame, up to there, and line up overall.
        assert np.corrcoef(weights[:, 2], expected.weights[:count, 2])[0, 1] > 0.5
        assert float(np.abs(weights[:head] - expected.weights[:head]).max()) < 1e-6
