"""Live OSC / VMC output: a real UDP receiver on 127.0.0.1 fed by the real command from a WAV."""

from __future__ import annotations

import os
import socket
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

from conftest import FIXTURES_DIR, PYTHON_DIR
from lipsync_live import LipSyncEngine, analyze_buffer
from lipsync_live.live import VMC_SHAPES, osc_messages, run_live, vmc_messages
from lipsync_live.osc import decode_packet, encode_bundle, encode_message, parse_host_port
from lipsync_live.rigs import ARKIT_RIG, VRM_RIG, apply_rig
from lipsync_live.wav import read_wav
from lipsync_live.errors import LipSyncError

SPEECH = FIXTURES_DIR / "speech-22050.wav"


class Receiver:
    """Collects every datagram sent to a UDP port on 127.0.0.1 until the sender is done."""

    def __init__(self) -> None:
        self.socket = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.socket.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 8 * 1024 * 1024)
        self.socket.bind(("127.0.0.1", 0))
        self.socket.settimeout(0.2)
        self.port = self.socket.getsockname()[1]
        self.packets = []
        #: time.monotonic() when each packet was received.
        self.arrivals = []
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def _run(self) -> None:
        while not self._stop.is_set():
            try:
                packet = self.socket.recvfrom(65536)[0]
                self.arrivals.append(time.monotonic())
                self.packets.append(packet)
            except socket.timeout:
                continue

    def close(self) -> None:
        self._stop.set()
        self._thread.join()
        self.socket.close()


def run_command(args, **kwargs):
    return subprocess.run(
        [sys.executable, "-m", "lipsync_live", *args], capture_output=True, timeout=120, check=False,
        env={**os.environ, "PYTHONPATH": str(PYTHON_DIR)}, **kwargs,
    )  # fmt: skip


@pytest.fixture
def receiver():
    instance = Receiver()
    yield instance
    instance.close()


def expected_frames():
    samples, rate = read_wav(SPEECH)
    return analyze_buffer(samples, rate, causal=True)


def test_osc_weights_arrive_every_frame(receiver):
    completed = run_command(["live", "--osc", f"127.0.0.1:{receiver.port}", "--input", str(SPEECH), "--as-fast-as-possible", "--rig", "arkit"])
    assert completed.returncode == 0, completed.stderr.decode()
    frames = expected_frames()
    receiver.close()
    assert len(receiver.packets) == len(frames)
    for index, packet in enumerate(receiver.packets):
        messages = dict((address, arguments) for address, arguments in decode_packet(packet))
        assert np.allclose(messages["/lipsync/weights"], frames.weights[index], atol=1e-7)
        assert messages["/lipsync/time"][0] == pytest.approx(frames.time[index], abs=1e-6)
        channels = apply_rig(frames.weights[index], "arkit", frames.vowels[index])
        assert [a for a in messages if a not in ("/lipsync/weights", "/lipsync/time")] == [f"/lipsync/{c}" for c in ARKIT_RIG]
        for channel, value in channels.items():
            assert messages[f"/lipsync/{channel}"][0] == pytest.approx(value, abs=1e-7)
    mouth = np.array([dict(decode_packet(p))["/lipsync/weights"][2] for p in receiver.packets])
    assert mouth.max() > 0.1, "speech should open the mouth"


def test_vmc_blend_values_then_apply(receiver):
    completed = run_command(["live", "--osc", f"127.0.0.1:{receiver.port}", "--vmc", "--input", str(SPEECH), "--as-fast-as-possible"])
    assert completed.returncode == 0, completed.stderr.decode()
    frames = expected_frames()
    receiver.close()
    assert len(receiver.packets) == len(frames)
    for index, packet in enumerate(receiver.packets):
        messages = decode_packet(packet)
        assert [address for address, _ in messages] == ["/VMC/Ext/Blend/Val"] * 5 + ["/VMC/Ext/Blend/Apply"]
        assert [arguments[0] for _, arguments in messages[:5]] == ["A", "I", "U", "E", "O"]
        # The five expressions follow the vowel weights (issue 14), which the frames carry under the default model.
        vrm = apply_rig(frames.weights[index], "vrm", frames.vowels[index])
        for (_, (name, value)) in messages[:5]:
            assert value == pytest.approx(vrm[VMC_SHAPES[name]], abs=1e-7)


def test_vmc_follows_vowels_on_under_the_paper_preset(receiver):
    completed = run_command(
        ["live", "--osc", f"127.0.0.1:{receiver.port}", "--vmc", "--input", str(SPEECH), "--as-fast-as-possible", "--preset", "paper", "--vowels", "on"]
    )  # fmt: skip
    assert completed.returncode == 0, completed.stderr.decode()
    samples, rate = read_wav(SPEECH)
    frames = analyze_buffer(samples, rate, causal=True, preset="paper", vowels=True)
    receiver.close()
    assert len(receiver.packets) == len(frames)
    differs = 0
    for index, packet in enumerate(receiver.packets):
        values = {VMC_SHAPES[name]: value for _, (name, value) in decode_packet(packet)[:5]}
        vrm = apply_rig(frames.weights[index], "vrm", frames.vowels[index])
        fallback = apply_rig(frames.weights[index], "vrm")
        for expression, value in values.items():
            assert value == pytest.approx(vrm[expression], abs=1e-7)
        differs += any(abs(values[e] - fallback[e]) > 1e-3 for e in values)
    assert differs > len(frames) / 4, "the expressions should follow the vowel weights, not the three-weight fallback"


def test_live_refuses_a_bad_vowels_value():
    completed = run_command(["live", "--osc", "127.0.0.1:9", "--input", str(SPEECH), "--vowels", "yes"])
    assert completed.returncode == 2
    assert completed.stderr.decode().splitlines()[0] == 'lipsync-live: --vowels must be one of on, off (got "yes")'


def test_stdin_float32_stream(receiver):
    samples, rate = read_wav(SPEECH)
    completed = run_command(
        ["live", "--osc", f"127.0.0.1:{receiver.port}", "--stdin", "--sample-rate", str(rate), "--as-fast-as-possible"],
        input=samples.astype("<f4").tobytes(),
    )
    assert completed.returncode == 0, completed.stderr.decode()
    receiver.close()
    frames = expected_frames()
    assert len(receiver.packets) == len(frames)
    last = dict(decode_packet(receiver.packets[-1]))["/lipsync/weights"]
    assert np.allclose(last, frames.weights[-1], atol=1e-7)


def test_pacing_follows_audio_time():
    samples, rate = read_wav(SPEECH)
    now = [0.0]
    sends = []

    def sleep(seconds):
        now[0] += seconds

    engine = LipSyncEngine(rate)
    sent = run_live(engine, [samples[:5000], samples[5000:]], lambda packet: sends.append((now[0], packet)), clock=lambda: now[0], sleep=sleep)
    frames = analyze_buffer(samples, rate, causal=True)
    assert sent == len(frames) == len(sends)
    assert [at for at, _ in sends] == pytest.approx(frames.time.tolist(), abs=1e-12)


def test_osc_encoding_follows_the_spec():
    # OSC 1.0: address and type tags null-terminated and padded to 4 bytes, float32 big-endian.
    assert encode_message("/a", [1.0]) == b"/a\0\0,f\0\0\x3f\x80\x00\x00"
    assert encode_message("/abc", ["hi", 2]) == b"/abc\0\0\0\0,si\0hi\0\0\x00\x00\x00\x02"
    bundle = encode_bundle([("/x", []), ("/y", [0.5])])
    assert bundle.startswith(b"#bundle\0" + (1).to_bytes(8, "big"))
    assert decode_packet(bundle) == [("/x", []), ("/y", [0.5])]
    assert osc_messages("/p", 0.5, np.array([0.25, 0.5, 1.0]), {"kiss": {"kiss": 1}})[0] == ("/p/weights", [0.25, 0.5, 1.0])
    assert [m[1][0] for m in vmc_messages(np.zeros(3))[:5]] == list(VMC_SHAPES)
    assert set(VMC_SHAPES.values()) == set(VRM_RIG)


@pytest.mark.parametrize("text", ["nohost", "host:", ":9000", "h:0", "h:70000", "h:port"])
def test_bad_osc_targets(text):
    with pytest.raises(LipSyncError):
        parse_host_port(text)
    completed = run_command(["live", "--osc", text, "--input", str(SPEECH)])
    assert completed.returncode == 2
    assert completed.stderr.decode().startswith("lipsync-live: ") and "Traceback" not in completed.stderr.decode()


def test_live_bad_input_file(tmp_path):
    bad = tmp_path / "bad.wav"
    bad.write_bytes(b"RIFF\0\0\0\0WAVEjunk")
    completed = run_command(["live", "--osc", "127.0.0.1:9", "--input", str(bad)])
    assert completed.returncode == 1
    assert completed.stderr.decode().startswith("lipsync-live: ") and "Traceback" not in completed.stderr.decode()


def test_microphone_without_sounddevice_is_a_clear_error():
    import importlib.util

    if importlib.util.find_spec("sounddevice") is not None:
        pytest.skip("sounddevice is installed: this checks the message shown when it is not")
    completed = run_command(["live", "--osc", "127.0.0.1:9"])
    stderr = completed.stderr.decode()
    assert completed.returncode == 1
    assert "lipsync-live: the microphone needs the sounddevice package" in stderr and "Traceback" not in stderr
