"""Standard input, the real command: ``analyze -`` streams jsonl as the bytes arrive, ``live --input -`` sends OSC
from a WAV stream or raw PCM. (That both write the Node CLI's bytes is in test_cli_parity.py.)"""

from __future__ import annotations

import json
import os
import struct
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

from conftest import FIXTURES_DIR, PYTHON_DIR
from lipsync_live import analyze_buffer
from lipsync_live.osc import decode_packet
from lipsync_live.wav import read_wav
from test_live import Receiver, run_command

SPEECH = FIXTURES_DIR / "speech-22050.wav"
ENV = {**os.environ, "PYTHONPATH": str(PYTHON_DIR)}


def speech_twice():
    """The fixture twice over (8.8 s): long enough that the interpreter's start-up is a small part of the stream."""
    samples, rate = read_wav(SPEECH)
    return np.concatenate([samples, samples]), rate


def s16le(samples) -> bytes:
    """The fixture's samples back as 16-bit PCM (exact: they were 16-bit)."""
    return np.clip(np.round(np.asarray(samples, dtype=np.float64) * 32768), -32768, 32767).astype("<i2").tobytes()


def test_analyze_streams_jsonl_as_the_bytes_arrive(tmp_path):
    samples, rate = speech_twice()
    pcm = s16le(samples)
    piece = rate // 10 * 2  # 100 ms of 16-bit mono
    pieces = [pcm[at : at + piece] for at in range(0, len(pcm), piece)]
    process = subprocess.Popen(
        [sys.executable, "-m", "lipsync_live", "analyze", "-", "--raw", "s16le", "--sample-rate", str(rate), "-f", "jsonl"],
        stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=ENV,
    )  # fmt: skip
    sent = [0]
    first_line_at = []

    def read_first_line():
        first = process.stdout.readline()
        first_line_at.append(sent[0])
        rest.append(first + process.stdout.read())

    rest = []
    reader = threading.Thread(target=read_first_line)
    reader.start()
    try:
        for chunk in pieces:  # twice real time: 100 ms of audio every 50 ms
            process.stdin.write(chunk)
            process.stdin.flush()
            sent[0] += 1
            time.sleep(0.05)
        process.stdin.close()
        reader.join(timeout=120)
        assert process.wait(timeout=120) == 0, process.stderr.read().decode()
    finally:
        process.kill()
    assert 0 < first_line_at[0] < len(pieces) / 2, f"first line after {first_line_at[0]} of {len(pieces)} pieces"
    path = tmp_path / "same.wav"
    fmt = struct.pack("<HHIIHH", 1, 1, rate, rate * 2, 2, 16)
    path.write_bytes(b"RIFF" + struct.pack("<I", 36 + len(pcm)) + b"WAVEfmt " + struct.pack("<I", 16) + fmt + b"data" + struct.pack("<I", len(pcm)) + pcm)
    file = run_command(["analyze", str(path), "-f", "jsonl"])
    assert file.returncode == 0, file.stderr.decode()
    assert rest[0] == file.stdout
    lines = [json.loads(line) for line in rest[0].decode().splitlines()]
    assert len(lines) == int(len(samples) / rate * 60 + 1e-9) + 1
    assert max(line["mouthOpen"] for line in lines) > 0.3


@pytest.fixture
def receiver():
    instance = Receiver()
    yield instance
    instance.close()


def received_weights(receiver):
    return np.array([dict(decode_packet(packet))["/lipsync/weights"] for packet in receiver.packets])


@pytest.mark.parametrize("kind", ["wav", "wav-pipe", "s16le"])
def test_live_sends_the_frames_of_standard_input(receiver, kind):
    samples, rate = read_wav(SPEECH)
    wav = SPEECH.read_bytes()
    if kind == "wav":
        args, data = [], wav
    elif kind == "wav-pipe":  # the data size ffmpeg leaves in a WAV written to a pipe
        at = wav.find(b"data") + 4
        args, data = [], wav[:at] + b"\xff\xff\xff\xff" + wav[at + 4 :]
    else:
        args, data = ["--raw", "s16le", "--sample-rate", str(rate)], s16le(samples)
    completed = run_command(["live", "--osc", f"127.0.0.1:{receiver.port}", "--input", "-", "--as-fast-as-possible", *args], input=data)
    assert completed.returncode == 0, completed.stderr.decode()
    receiver.close()
    expected = analyze_buffer(samples, rate, causal=True)
    weights = received_weights(receiver)
    assert weights.shape == expected.weights.shape
    # OSC carries float32.
    assert np.abs(weights - expected.weights).max() < 1e-6


@pytest.mark.parametrize(
    "args, data, code, message",
    [
        (["--input", "-", "--raw", "s16le"], b"", 2, "--raw needs --sample-rate HZ"),
        (["--input", "-", "--raw", "u8", "--sample-rate", "16000"], b"", 2, '--raw must be one of s16le, f32le (got "u8")'),
        (["--input", str(SPEECH), "--raw", "s16le", "--sample-rate", "16000"], b"", 2, "--raw describes standard input"),
        (["--input", str(SPEECH), "--sample-rate", "16000"], b"", 2, "--sample-rate describes --raw input or the microphone"),
        (["--input", "-"], b"RIFF\x10\x00\x00\x00WAVEfmt ", 1, "standard input: truncated WAV: the file ends inside a chunk header"),
        (["--input", "-", "--raw", "s16le", "--sample-rate", "16000"], b"\x01\x02\x03", 1, "standard input: truncated stream: it ends inside a sample frame (1 of its 2 bytes)"),
    ],
)
def test_live_standard_input_errors(args, data, code, message):
    completed = run_command(["live", "--osc", "127.0.0.1:9", "--as-fast-as-possible", *args], input=data)
    stderr = completed.stderr.decode()
    assert completed.returncode == code, stderr
    assert f"lipsync-live: {message}" in stderr and "Traceback" not in stderr
