"""A streaming WAV reader (RIFF/WAVE, little-endian): PCM 8/16/24/32-bit, IEEE float 32/64-bit,
WAVE_FORMAT_EXTENSIBLE, any channel count averaged to mono.

The standard library's ``wave`` reads neither float WAVs nor extensible headers, hence this module.
Blocks are read and decoded one at a time, so memory does not grow with the file. Samples are
decoded and mixed as the Node CLI does (channel values in double precision, their mean rounded to
float32), so both CLIs feed the engine the same numbers.
"""

from __future__ import annotations

import math
import struct
from dataclasses import dataclass
from typing import BinaryIO, Iterator

import numpy as np

#: Bytes read per call: the one fixed buffer that bounds memory while decoding.
READ_BLOCK_BYTES = 64 * 1024
#: Data-chunk sizes that a WAV written to a pipe carries because its writer could not seek back to fill in the real
#: one: 0, 0xFFFFFFFF (ffmpeg writes -1) and 0x7FFFF000 (sox); with ``unknown_length`` they mean "to the end".
UNKNOWN_DATA_SIZES = (0, 0xFFFFFFFF, 0x7FFFF000)
#: The largest ``fmt `` chunk accepted, in bytes (a real one is 16, 18 or 40).
MAX_FMT_CHUNK_BYTES = 1024

_PCM = 0x0001
_IEEE_FLOAT = 0x0003
_EXTENSIBLE = 0xFFFE
# Bytes 2..15 of the KSDATAFORMAT_SUBTYPE_* GUIDs; the first two bytes carry the format tag.
_SUBTYPE_GUID_TAIL = bytes([0x00, 0x00, 0x00, 0x00, 0x10, 0x00, 0x80, 0x00, 0x00, 0xAA, 0x00, 0x38, 0x9B, 0x71])
_CODEC_NAMES = {
    0x0002: "Microsoft ADPCM",
    0x0006: "A-law",
    0x0007: "µ-law",
    0x0011: "IMA ADPCM",
    0x0031: "GSM 6.10",
    0x0050: "MPEG",
    0x0055: "MP3",
    0x00FF: "AAC",
    0x0161: "WMA",
    0xF1AC: "FLAC",
}
_SUPPORTED = "supported: PCM 8/16/24/32-bit and IEEE float 32/64-bit"


class WavFormatError(ValueError):
    """A WAV that cannot be decoded; the message says what is wrong, without a prefix or a path."""


@dataclass(frozen=True)
class WavFormat:
    """What the ``fmt `` chunk says.

    Attributes:
        encoding: ``pcm`` (integer) or ``float`` (IEEE 754).
        channels: Interleaved channels (>= 1), averaged to mono.
        sample_rate: Sample rate in Hz.
        bits_per_sample: Bits per stored sample of one channel (8, 16, 24, 32 or 64).
        block_align: Bytes per sample frame (all channels).
    """

    encoding: str
    channels: int
    sample_rate: int
    bits_per_sample: int
    block_align: int


def _four_cc(raw: bytes) -> str:
    return "".join(chr(b) if 0x20 <= b < 0x7F else f"\\x{b:02x}" for b in raw)


def _codec_name(tag: int) -> str:
    name = _CODEC_NAMES.get(tag)
    return f"{name} (0x{tag:04x})" if name else f"0x{tag:04x}"


def parse_fmt_chunk(body: bytes) -> WavFormat:
    """Decodes the body of a ``fmt `` chunk.

    Raises:
        WavFormatError: for a codec, size or layout this reader does not decode.
    """
    if len(body) < 16:
        raise WavFormatError(f"fmt chunk is {len(body)} bytes, needs at least 16")
    tag, channels, sample_rate, _, block_align, bits = struct.unpack_from("<HHIIHH", body)
    if tag == _EXTENSIBLE:
        if len(body) < 40:
            raise WavFormatError(f"WAVE_FORMAT_EXTENSIBLE fmt chunk is {len(body)} bytes, needs 40")
        tag = struct.unpack_from("<H", body, 24)[0]
        if body[26:40] != _SUBTYPE_GUID_TAIL:
            raise WavFormatError("unsupported WAV codec: WAVE_FORMAT_EXTENSIBLE with an unknown sub-format GUID")
    if tag not in (_PCM, _IEEE_FLOAT):
        raise WavFormatError(f"unsupported WAV codec {_codec_name(tag)}; {_SUPPORTED}")
    if channels == 0:
        raise WavFormatError("WAV declares 0 channels")
    if sample_rate == 0:
        raise WavFormatError("WAV declares a sample rate of 0 Hz")
    if block_align == 0 or block_align % channels != 0:
        raise WavFormatError(f"WAV block align {block_align} does not fit {channels} channel(s)")
    container = (block_align // channels) * 8
    encoding = "pcm" if tag == _PCM else "float"
    valid = (8, 16, 24, 32) if encoding == "pcm" else (32, 64)
    if container not in valid or bits == 0 or bits > container:
        kind = "PCM" if encoding == "pcm" else "float"
        raise WavFormatError(f"unsupported WAV sample size: {bits}-bit {kind} in {container}-bit containers; {_SUPPORTED}")
    return WavFormat(encoding, channels, sample_rate, container, block_align)


def decode_frames(raw: bytes, fmt: WavFormat) -> np.ndarray:
    """Whole sample frames to mono float32: each channel in double, their mean rounded to float32."""
    count = len(raw) // fmt.block_align
    width = fmt.bits_per_sample // 8
    data = np.frombuffer(raw, dtype=np.uint8, count=count * fmt.block_align)
    if fmt.encoding == "float":
        dtype = "<f4" if width == 4 else "<f8"
        channels = np.frombuffer(data.tobytes(), dtype=dtype).astype(np.float64).reshape(count, fmt.channels)
    elif width == 1:
        channels = (data.astype(np.float64) - 128) / 128
        channels = channels.reshape(count, fmt.channels)
    elif width == 2:
        channels = np.frombuffer(data.tobytes(), dtype="<i2").astype(np.float64).reshape(count, fmt.channels) / 32768
    elif width == 3:
        triplets = data.reshape(-1, 3).astype(np.int32)
        values = triplets[:, 0] | (triplets[:, 1] << 8) | (triplets[:, 2] << 16)
        values = np.where(values >= 0x800000, values - 0x1000000, values)
        channels = values.astype(np.float64).reshape(count, fmt.channels) / 8388608
    else:
        channels = np.frombuffer(data.tobytes(), dtype="<i4").astype(np.float64).reshape(count, fmt.channels) / 2147483648
    if fmt.channels == 1:
        mono = channels[:, 0]
    else:
        total = channels[:, 0].copy()
        for channel in range(1, fmt.channels):
            total += channels[:, channel]
        mono = total / fmt.channels
    with np.errstate(over="ignore", invalid="ignore"):
        return mono.astype(np.float32)


class WavReader:
    """Reads a WAV stream block by block.

    Example:
        >>> with open("speech.wav", "rb") as handle:       # doctest: +SKIP
        ...     reader = WavReader(handle)
        ...     for block in reader.blocks():
        ...         engine.push(block)

    Args:
        stream: A binary file object positioned at the start of the RIFF header. :meth:`blocks` decodes what each
            ``read`` call returns, so an unbuffered pipe (``open(fd, "rb", buffering=0)``) yields samples as they
            arrive.
        block_bytes: Bytes read per call; default 64 KiB.
        unknown_length: Read a data chunk whose size is one of :data:`UNKNOWN_DATA_SIZES` to the end of the
            stream, as a WAV written to a pipe needs (standard input); default False (a file keeps its declared
            size, so that a lying header is reported as truncated).

    Raises:
        WavFormatError: (from the constructor or :meth:`blocks`) for anything that is not a decodable WAV.
    """

    def __init__(self, stream: BinaryIO, block_bytes: int = READ_BLOCK_BYTES, unknown_length: bool = False) -> None:
        self._stream = stream
        self._unknown_length = unknown_length
        self._block_bytes = block_bytes
        self.bytes_read = 0
        self.frames_decoded = 0
        self.format: WavFormat = None  # type: ignore[assignment]
        self.data_bytes = 0
        self._kind = "WAV"
        self._read_header()

    def _read(self, count: int) -> bytes:
        chunks = []
        while count > 0:
            chunk = self._stream.read(count)
            if not chunk:
                break
            chunks.append(chunk)
            count -= len(chunk)
        data = b"".join(chunks)
        self.bytes_read += len(data)
        return data

    def _skip(self, count: int) -> int:
        skipped = 0
        while skipped < count:
            chunk = self._read(min(self._block_bytes, count - skipped))
            if not chunk:
                break
            skipped += len(chunk)
        return skipped

    def _read_header(self) -> None:
        riff = self._read(12)
        if len(riff) == 0:
            raise WavFormatError("empty file (0 bytes)")
        if len(riff) < 12:
            raise WavFormatError(f"truncated WAV: the file ends inside the 12-byte RIFF header ({len(riff)} bytes)")
        kind = _four_cc(riff[0:4])
        if kind == "RIFX":
            raise WavFormatError("big-endian RIFX WAV is not supported")
        if kind == "RF64":
            raise WavFormatError("RF64 (64-bit) WAV is not supported")
        if kind != "RIFF":
            raise WavFormatError(f'not a WAV file: starts with "{kind}", expected "RIFF"')
        form = _four_cc(riff[8:12])
        if form != "WAVE":
            raise WavFormatError(f'not a WAV file: RIFF form type is "{form}", expected "WAVE"')
        while True:
            header = self._read(8)
            if len(header) == 0:
                missing = "data" if self.format else "fmt"
                raise WavFormatError(f"truncated WAV: the file ends before the {missing} chunk ({self.bytes_read} bytes)")
            if len(header) < 8:
                raise WavFormatError("truncated WAV: the file ends inside a chunk header")
            chunk_id = _four_cc(header[0:4])
            size = struct.unpack_from("<I", header, 4)[0]
            pad = size & 1
            if chunk_id == "fmt ":
                if self.format is not None:
                    raise WavFormatError("WAV has two fmt chunks")
                if size > MAX_FMT_CHUNK_BYTES:
                    raise WavFormatError(f"fmt chunk declares {size} bytes (at most {MAX_FMT_CHUNK_BYTES} expected)")
                if size < 16:
                    raise WavFormatError(f"fmt chunk is {size} bytes, needs at least 16")
                body = self._read(size)
                if len(body) < size:
                    raise WavFormatError("truncated WAV: the file ends inside the fmt chunk")
                self.format = parse_fmt_chunk(body)
                if pad and self._skip(pad) < pad:
                    raise WavFormatError('truncated WAV: chunk "fmt " declares more bytes than the file has (1 missing)')
            elif chunk_id == "data":
                if self.format is None:
                    raise WavFormatError("WAV data chunk comes before the fmt chunk")
                self.data_bytes = None if self._unknown_length and size in UNKNOWN_DATA_SIZES else size
                return
            else:
                skipped = self._skip(size + pad)
                if skipped < size + pad:
                    raise WavFormatError(
                        f'truncated WAV: chunk "{chunk_id}" declares more bytes than the file has ({size + pad - skipped} missing)'
                    )

    def blocks(self) -> Iterator[np.ndarray]:
        """Yields mono float32 blocks until the declared data ends (later bytes are ignored).

        Raises:
            WavFormatError: when the file ends before the declared data does.
        """
        fmt = self.format
        remaining = math.inf if self.data_bytes is None else self.data_bytes
        carry = b""
        while remaining > 0:
            chunk = self._stream.read(int(min(self._block_bytes, remaining)))
            if not chunk:
                if self.data_bytes is None:
                    if carry:
                        raise WavFormatError(
                            f"truncated {self._kind}: it ends inside a sample frame ({len(carry)} of its {fmt.block_align} bytes)"
                        )
                    return
                raise WavFormatError(
                    f"truncated WAV: the data chunk declares {self.data_bytes} bytes but the file ends after {self.data_bytes - remaining}"
                )
            self.bytes_read += len(chunk)
            remaining -= len(chunk)
            raw = carry + chunk
            whole = len(raw) - len(raw) % fmt.block_align
            carry = raw[whole:]
            if whole:
                block = decode_frames(raw[:whole], fmt)
                self.frames_decoded += block.shape[0]
                yield block


def raw_reader(stream: BinaryIO, encoding: str, channels: int, sample_rate: int, block_bytes: int = READ_BLOCK_BYTES) -> WavReader:
    """A :class:`WavReader` over headerless PCM: every byte is sample data, to the end of the stream.

    Args:
        stream: The bytes (an unbuffered pipe yields samples as they arrive).
        encoding: ``s16le`` (signed 16-bit little-endian) or ``f32le`` (32-bit float little-endian).
        channels: Interleaved channels (>= 1), averaged to mono.
        sample_rate: Sample rate in Hz.
        block_bytes: Bytes read per call; default 64 KiB.

    Raises:
        WavFormatError: (from :meth:`WavReader.blocks`) when the stream ends inside a sample frame.
    """
    tag, bits = (_PCM, 16) if encoding == "s16le" else (_IEEE_FLOAT, 32)
    reader = WavReader.__new__(WavReader)
    reader._stream = stream
    reader._block_bytes = block_bytes
    reader._unknown_length = True
    reader._kind = "stream"
    reader.bytes_read = 0
    reader.frames_decoded = 0
    reader.format = parse_fmt_chunk(struct.pack("<HHIIHH", tag, channels, sample_rate, 0, channels * bits // 8, bits))
    reader.data_bytes = None
    return reader


def read_wav(path) -> tuple:
    """Reads a whole WAV file.

    Returns:
        ``(samples, sample_rate)``: mono float32 samples and the rate in Hz.

    Raises:
        WavFormatError: for anything that is not a decodable WAV.
        OSError: when the file cannot be read.
    """
    with open(path, "rb") as handle:
        reader = WavReader(handle)
        blocks = list(reader.blocks())
    samples = np.concatenate(blocks) if blocks else np.zeros(0, dtype=np.float32)
    return samples, reader.format.sample_rate


def write_wav(path, samples, sample_rate: int, encoding: str = "pcm16") -> None:
    """Writes mono samples as a WAV file (``pcm16`` or ``float32``); used by tests and demos."""
    samples = np.asarray(samples, dtype=np.float64)
    if encoding == "pcm16":
        data = np.clip(np.round(samples * 32767), -32768, 32767).astype("<i2").tobytes()
        tag, bits = _PCM, 16
    elif encoding == "float32":
        data = samples.astype("<f4").tobytes()
        tag, bits = _IEEE_FLOAT, 32
    else:
        raise ValueError(f"unknown encoding {encoding!r}; expected pcm16 or float32")
    block = bits // 8
    fmt = struct.pack("<HHIIHH", tag, 1, int(sample_rate), int(sample_rate) * block, block, bits)
    with open(path, "wb") as handle:
        handle.write(b"RIFF" + struct.pack("<I", 4 + 8 + len(fmt) + 8 + len(data)) + b"WAVE")
        handle.write(b"fmt " + struct.pack("<I", len(fmt)) + fmt)
        handle.write(b"data" + struct.pack("<I", len(data)) + data)
