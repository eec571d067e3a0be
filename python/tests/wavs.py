"""Writes WAV files of any layout the reader supports, for tests (bytes built by hand, independently of the reader)."""

from __future__ import annotations

import struct

import numpy as np

EXTENSIBLE_GUID_TAIL = bytes([0x00, 0x00, 0x00, 0x00, 0x10, 0x00, 0x80, 0x00, 0x00, 0xAA, 0x00, 0x38, 0x9B, 0x71])


def encode_samples(channels: np.ndarray, kind: str) -> bytes:
    """(frames, channels) samples in [-1, 1] to interleaved little-endian bytes."""
    if kind == "pcm8":
        return (np.clip(np.round(channels * 127), -128, 127) + 128).astype(np.uint8).tobytes()
    if kind == "pcm16":
        return np.clip(np.round(channels * 32767), -32768, 32767).astype("<i2").tobytes()
    if kind == "pcm24":
        values = np.clip(np.round(channels * 8388607), -8388608, 8388607).astype(np.int64).reshape(-1)
        values = values & 0xFFFFFF
        return np.stack([values & 0xFF, (values >> 8) & 0xFF, (values >> 16) & 0xFF], axis=-1).astype(np.uint8).tobytes()
    if kind == "pcm32":
        return np.clip(np.round(channels * 2147483647), -2147483648, 2147483647).astype("<i4").tobytes()
    if kind == "float32":
        return channels.astype("<f4").tobytes()
    if kind == "float64":
        return channels.astype("<f8").tobytes()
    raise ValueError(kind)


BITS = {"pcm8": 8, "pcm16": 16, "pcm24": 24, "pcm32": 32, "float32": 32, "float64": 64}


def wav_bytes(channels: np.ndarray, sample_rate: int, kind: str = "pcm16", extensible: bool = False, extra_chunk: bool = False) -> bytes:
    channels = np.asarray(channels, dtype=np.float64)
    if channels.ndim == 1:
        channels = channels[:, None]
    count = channels.shape[1]
    bits = BITS[kind]
    block = count * bits // 8
    tag = 3 if kind.startswith("float") else 1
    if extensible:
        fmt = struct.pack("<HHIIHH", 0xFFFE, count, sample_rate, sample_rate * block, block, bits)
        fmt += struct.pack("<HHI", 22, bits, 0) + struct.pack("<H", tag) + EXTENSIBLE_GUID_TAIL
    else:
        fmt = struct.pack("<HHIIHH", tag, count, sample_rate, sample_rate * block, block, bits)
    data = encode_samples(channels, kind)
    body = b"WAVE" + b"fmt " + struct.pack("<I", len(fmt)) + fmt
    if extra_chunk:
        body += b"LIST" + struct.pack("<I", 5) + b"INFOx" + b"\0"  # odd size: one pad byte
    body += b"data" + struct.pack("<I", len(data)) + data
    return b"RIFF" + struct.pack("<I", len(body)) + body


def speech_like(sample_rate: int, seconds: float, seed: int = 7) -> np.ndarray:
    """A deterministic vowel-ish signal with pauses: harmonics of a gliding pitch, gated on and off."""
    rng = np.random.default_rng(seed)
    t = np.arange(int(sample_rate * seconds)) / sample_rate
    pitch = 140 + 40 * np.sin(2 * np.pi * 0.7 * t)
    phase = 2 * np.pi * np.cumsum(pitch) / sample_rate
    voice = sum(np.sin(h * phase) / h for h in range(1, 12))
    gate = (np.sin(2 * np.pi * 2.3 * t) > -0.3).astype(np.float64)
    hiss = rng.uniform(-1, 1, t.shape) * (np.sin(2 * np.pi * 1.1 * t) > 0.8)
    return 0.25 * (voice * gate + 0.3 * hiss) / 3
