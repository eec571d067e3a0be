"""Live output: audio in (file, standard input or microphone), weights out over OSC every analysis frame.

Two message layouts (see ``python/README.md``):

- ``osc`` (default): one bundle per frame with ``<prefix>/weights f f f`` (kiss, lipsClosed,
  mouthOpen), ``<prefix>/time f`` (end of the analysed audio, s) and ``<prefix>/<channel> f`` for
  every channel of the chosen rig;
- ``vmc``: the VMC protocol's ``/VMC/Ext/Blend/Val s f`` for the VRM 0.x mouth shapes A I U E O,
  then ``/VMC/Ext/Blend/Apply``, one bundle per frame.
"""

from __future__ import annotations

import time
from types import MappingProxyType
from typing import BinaryIO, Callable, Iterator, List, Mapping

import numpy as np

from .engine import LipSyncEngine
from .errors import LipSyncError
from .osc import Message, encode_bundle
from .rigs import VRM_RIG, evaluate_channel, resolve_rig

#: VMC blend-shape name -> the VRM 1.0 expression whose row of :data:`~lipsync_live.rigs.VRM_RIG` drives it.
VMC_SHAPES = MappingProxyType({"A": "aa", "I": "ih", "U": "ou", "E": "ee", "O": "oh"})

#: Samples read per block from a file or stdin: small enough that frames go out as soon as they are due.
LIVE_BLOCK_SAMPLES = 256


def osc_messages(prefix: str, time_s: float, weights: np.ndarray, rig: Mapping, vowels=None) -> List[Message]:
    """The ``osc`` layout for one frame (``vowels``: its five vowel weights, or None when the model gives none)."""
    kiss, lips_closed, mouth_open = (float(v) for v in weights)
    messages: List[Message] = [
        (f"{prefix}/weights", [kiss, lips_closed, mouth_open]),
        (f"{prefix}/time", [float(time_s)]),
    ]
    for channel, mapping in rig.items():
        messages.append((f"{prefix}/{channel}", [float(evaluate_channel(mapping, weights, vowels))]))
    return messages


def vmc_messages(weights: np.ndarray, vowels=None) -> List[Message]:
    """The ``vmc`` layout for one frame: five ``/VMC/Ext/Blend/Val`` then ``/VMC/Ext/Blend/Apply``."""
    messages: List[Message] = [
        ("/VMC/Ext/Blend/Val", [name, float(evaluate_channel(VRM_RIG[expression], weights, vowels))])
        for name, expression in VMC_SHAPES.items()
    ]
    messages.append(("/VMC/Ext/Blend/Apply", []))
    return messages


def wav_blocks(path: str) -> tuple:
    """``(sample_rate, blocks)`` for a WAV file read in :data:`LIVE_BLOCK_SAMPLES` blocks."""
    from .wav import WavFormatError, WavReader

    try:
        handle = open(path, "rb")
    except OSError as error:
        raise LipSyncError(f"{path}: {error.strerror or error}") from None
    try:
        reader = WavReader(handle)
    except WavFormatError as error:
        handle.close()
        raise LipSyncError(f"{path}: {error}") from None

    def blocks() -> Iterator[np.ndarray]:
        try:
            for block in reader.blocks():
                for at in range(0, block.shape[0], LIVE_BLOCK_SAMPLES):
                    yield block[at : at + LIVE_BLOCK_SAMPLES]
        except WavFormatError as error:
            raise LipSyncError(f"{path}: {error}") from None
        finally:
            handle.close()

    return reader.format.sample_rate, blocks()


def stream_blocks(stream: BinaryIO, raw=None, name: str = "standard input") -> tuple:
    """``(sample_rate, blocks)`` for audio arriving on a byte stream (``--input -``), decoded as it arrives.

    Args:
        stream: The bytes; an unbuffered pipe (``open(fd, "rb", buffering=0)``) yields samples as they arrive.
        raw: ``(encoding, sample_rate, channels)`` for headerless PCM (``s16le`` or ``f32le``), or None for a WAV
            stream (whose data size may be a pipe's placeholder, see :data:`~lipsync_live.wav.UNKNOWN_DATA_SIZES`).
        name: What the stream is called in messages.

    Raises:
        LipSyncError: (at once for a bad WAV header, or from the blocks) naming the problem.
    """
    from .wav import READ_BLOCK_BYTES, WavFormatError, WavReader, raw_reader

    try:
        if raw is None:
            reader = WavReader(stream, READ_BLOCK_BYTES, unknown_length=True)
        else:
            reader = raw_reader(stream, raw[0], raw[2], raw[1], READ_BLOCK_BYTES)
    except WavFormatError as error:
        raise LipSyncError(f"{name}: {error}") from None

    def blocks() -> Iterator[np.ndarray]:
        try:
            for block in reader.blocks():
                for at in range(0, block.shape[0], LIVE_BLOCK_SAMPLES):
                    yield block[at : at + LIVE_BLOCK_SAMPLES]
        except WavFormatError as error:
            raise LipSyncError(f"{name}: {error}") from None

    return reader.format.sample_rate, blocks()


class MicrophoneBlocks:
    """Blocks from an input device through ``sounddevice``, until interrupted; iterate over it once.

    Attributes:
        overflows: Callbacks in which PortAudio reported an input overflow (audio lost because this process did
            not keep up); the command reports them when it stops.
    """

    def __init__(self, sample_rate: int, device=None) -> None:
        try:
            import sounddevice  # optional dependency, only for the microphone
        except ImportError:
            raise LipSyncError("the microphone needs the sounddevice package: pip install 'lipsync-live[mic]'") from None
        self._sounddevice = sounddevice
        self.sample_rate = sample_rate
        self.device = device
        self.overflows = 0

    def __iter__(self) -> Iterator[np.ndarray]:
        import queue

        pending: "queue.Queue[np.ndarray]" = queue.Queue()

        def on_audio(data, frames, time_info, status):  # sounddevice's callback signature
            if status.input_overflow:
                self.overflows += 1
            pending.put(data[:, 0].copy())

        try:
            stream = self._sounddevice.InputStream(
                samplerate=self.sample_rate, channels=1, dtype="float32", blocksize=LIVE_BLOCK_SAMPLES,
                device=self.device, callback=on_audio,
            )  # fmt: skip
        except Exception as error:  # PortAudio reports a missing or busy device with its own error types
            raise LipSyncError(f"cannot open the microphone ({error})") from None
        with stream:
            while True:
                yield pending.get()


def microphone_blocks(sample_rate: int, device=None) -> MicrophoneBlocks:
    """Blocks from the default (or given) input device through ``sounddevice``; runs until interrupted.

    Args:
        sample_rate: The rate to open the device at, in Hz (PortAudio and the sound server convert).
        device: A sounddevice device name or index (e.g. ``pulse``); default the system's default input.

    Raises:
        LipSyncError: at once (not on the first block) when ``sounddevice`` is not installed.
    """
    return MicrophoneBlocks(sample_rate, device)


def run_live(
    engine: LipSyncEngine,
    blocks,
    send: Callable[[bytes], None],
    mode: str = "osc",
    rig="paper",
    prefix: str = "/lipsync",
    pace: bool = True,
    clock: Callable[[], float] = time.monotonic,
    sleep: Callable[[float], None] = time.sleep,
) -> int:
    """Pushes blocks through the engine and sends one OSC bundle per frame.

    Args:
        engine: The engine (its sample rate is the blocks' rate).
        blocks: Iterable of mono sample blocks.
        send: Sends one packet (e.g. :meth:`~lipsync_live.osc.OscSender.send`).
        mode: ``osc`` or ``vmc``.
        rig: Rig whose channels the ``osc`` layout adds (name or mapping); default ``paper``.
        prefix: Address prefix of the ``osc`` layout; default ``/lipsync``.
        pace: Send each frame when its audio time has elapsed on ``clock`` (a file plays in real
            time); False sends as fast as the engine runs.
        clock: Seconds, monotonic; default :func:`time.monotonic`.
        sleep: Waits a number of seconds; default :func:`time.sleep`.

    Returns:
        The number of frames sent.
    """
    if mode not in ("osc", "vmc"):
        raise LipSyncError(f'mode must be "osc" or "vmc" (got "{mode}")')
    table = resolve_rig(rig)
    start = clock()
    sent = 0
    for block in blocks:
        frames = engine.push(block)
        for index in range(len(frames)):
            frame_time = float(frames.time[index])
            if pace:
                delay = start + frame_time - clock()
                if delay > 0:
                    sleep(delay)
            weights = frames.weights[index]
            vowels = None if frames.vowels is None else frames.vowels[index]
            messages = (
                vmc_messages(weights, vowels)
                if mode == "vmc"
                else osc_messages(prefix, frame_time, weights, table, vowels)
            )
            send(encode_bundle(messages))
            sent += 1
    return sent
