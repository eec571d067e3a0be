"""The WAV reader: every supported layout decodes to the right samples; every broken file gives a clear error."""

from __future__ import annotations

import io

import numpy as np
import pytest

from lipsync_live.wav import WavFormatError, WavReader, read_wav, write_wav
from wavs import wav_bytes

SIGNAL = np.sin(np.linspace(0, 20, 2000)) * 0.8


@pytest.mark.parametrize(
    "kind, tolerance", [("pcm8", 1 / 100), ("pcm16", 1 / 30000), ("pcm24", 1e-6), ("pcm32", 1e-7), ("float32", 1e-7), ("float64", 1e-7)]
)
@pytest.mark.parametrize("extensible", [False, True])
def test_every_layout_decodes(kind, tolerance, extensible):
    stereo = np.stack([SIGNAL, -0.5 * SIGNAL], axis=-1)
    reader = WavReader(io.BytesIO(wav_bytes(stereo, 22050, kind, extensible=extensible)), block_bytes=777)
    samples = np.concatenate(list(reader.blocks()))
    assert reader.format.sample_rate == 22050 and reader.format.channels == 2
    assert samples.dtype == np.float32 and samples.shape == (2000,)
    assert np.abs(samples - (SIGNAL - 0.5 * SIGNAL) / 2).max() <= tolerance


def test_unknown_chunks_and_pad_bytes_are_skipped():
    data = wav_bytes(SIGNAL, 16000, "pcm16", extra_chunk=True)
    samples = np.concatenate(list(WavReader(io.BytesIO(data)).blocks()))
    assert samples.shape == (2000,)


def test_round_trip_through_write_wav(tmp_path):
    write_wav(tmp_path / "a.wav", SIGNAL, 48000, "float32")
    samples, rate = read_wav(tmp_path / "a.wav")
    assert rate == 48000 and np.array_equal(samples, SIGNAL.astype(np.float32))


GOOD = wav_bytes(np.zeros(100), 16000)


@pytest.mark.parametrize(
    "data, message",
    [
        (b"", "empty file (0 bytes)"),
        (b"RIFF\0\0", "truncated WAV: the file ends inside the 12-byte RIFF header"),
        (b"hello world, this is text", 'not a WAV file: starts with "hell"'),
        (b"RIFX" + GOOD[4:], "big-endian RIFX"),
        (b"RF64" + GOOD[4:], "RF64"),
        (GOOD[:8] + b"AVI " + GOOD[12:], 'RIFF form type is "AVI "'),
        (GOOD[:12], "truncated WAV: the file ends before the fmt chunk (12 bytes)"),
        (GOOD[:36], "truncated WAV: the file ends before the data chunk (36 bytes)"),
        (GOOD[:30], "the file ends inside the fmt chunk"),
        (GOOD[:20] + b"\x55\x00" + GOOD[22:], "unsupported WAV codec MP3 (0x0055)"),
        (GOOD[:22] + b"\x00\x00" + GOOD[24:], "WAV declares 0 channels"),
        (GOOD[:34] + b"\x18\x00" + GOOD[36:], "unsupported WAV sample size: 24-bit PCM in 16-bit containers"),
        (GOOD[:16] + b"\xff\xff\xff\xff" + GOOD[20:], "fmt chunk declares 4294967295 bytes"),
        (GOOD[:12] + b"data" + GOOD[40:], "data chunk comes before the fmt chunk"),
    ],
)
def test_broken_headers(data, message):
    with pytest.raises(WavFormatError) as caught:
        list(WavReader(io.BytesIO(data)).blocks())
    assert message in str(caught.value)


def test_data_shorter_than_declared():
    with pytest.raises(WavFormatError, match="the data chunk declares 200 bytes but the file ends after 100"):
        list(WavReader(io.BytesIO(GOOD[:-100])).blocks())


def test_a_4_gb_data_chunk_on_a_small_file_is_truncated_not_a_hang():
    data = GOOD[:40] + b"\xff\xff\xff\xff" + GOOD[44:]
    with pytest.raises(WavFormatError, match="declares 4294967295 bytes but the file ends after 200"):
        list(WavReader(io.BytesIO(data)).blocks())


def test_mutated_files_never_escape_the_error_type():
    rng = np.random.default_rng(1)
    base = bytearray(wav_bytes(np.sin(np.arange(300)) * 0.5, 8000, "pcm16", extra_chunk=True))
    for _ in range(2000):
        data = bytearray(base)
        for _ in range(rng.integers(1, 6)):
            data[rng.integers(0, 60)] = rng.integers(0, 256)
        data = bytes(data[: rng.integers(0, len(data) + 1)])
        try:
            for block in WavReader(io.BytesIO(data), block_bytes=64).blocks():
                assert block.dtype == np.float32
        except WavFormatError as error:
            assert str(error)
