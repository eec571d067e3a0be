"""Baked tracks: analysis frames resampled onto an output frame rate (``src/core/formats/track.ts``)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping, Optional

import numpy as np

#: Tolerance in seconds when comparing an analysis frame's time with an output frame's time.
TIME_EPSILON = 1e-9


@dataclass(frozen=True)
class TrackMetadata:
    """Where a track came from and how it was made.

    Attributes:
        source: The input's file name without folders.
        duration: Length of the decoded audio in seconds.
        sample_rate: Sample rate of the audio in Hz.
        frame_rate: Output frames per second, in Hz.
        preset: Engine preset name.
        params: Engine parameters in force (sensitivity, smoothing, vocalTract as a number or ``"auto"``, fftSize,
            analysisFrameRate in Hz, bandEdges in Hz).
        generator: Name and version of the writer, e.g. ``lipsync-live 0.1.0``.
        causal: True for the live engine's frames, False for the offline bake aligned with the audio;
            None (not written) for tracks made without saying.
        shift: How much earlier than the live engine's the weights were taken, in seconds.
    """

    source: str
    duration: float
    sample_rate: float
    frame_rate: float
    preset: str
    params: Mapping = field(default_factory=dict)
    generator: str = ""
    causal: Optional[bool] = None
    shift: Optional[float] = None

    def as_json_object(self) -> dict:
        """The metadata under the JSON format's key names, in its order."""
        return {
            "source": self.source,
            "duration": self.duration,
            "sampleRate": self.sample_rate,
            "frameRate": self.frame_rate,
            "preset": self.preset,
            "params": dict(self.params),
            **({} if self.causal is None else {"causal": self.causal}),
            **({} if self.shift is None else {"shift": self.shift}),
            "generator": self.generator,
        }


@dataclass(frozen=True)
class LipTrack:
    """The three weights at a fixed output rate; frame k is at ``k / frame_rate`` seconds.

    Attributes:
        metadata: Provenance and parameters.
        weights: (frames, 3) kiss, lipsClosed, mouthOpen, stored as float32 as the Node CLI stores them.
        vowels: (frames, 5) vowel weights a i u e o (float32), or None when the analysis had none.
    """

    metadata: TrackMetadata
    weights: np.ndarray
    vowels: Optional[np.ndarray] = None

    @property
    def frame_count(self) -> int:
        """Number of output frames."""
        return int(self.weights.shape[0])

    def times(self) -> np.ndarray:
        """(frames,) time of every output frame in seconds."""
        return np.arange(self.frame_count, dtype=np.float64) / self.metadata.frame_rate


class TrackBuilder:
    """Sample-and-hold resampling of analysis frames onto output frames.

    Output frame k at ``t_k = k / frame_rate`` takes the weights of the latest analysis frame whose
    time (end of its analysed audio) is at or before ``t_k`` (within the tolerance), and zeros
    (the rest pose) before the first one; output frames run from 0 to the last ``t_k <= duration``.

    Args:
        frame_rate: Output frames per second in Hz, finite and > 0.
        tolerance_seconds: How much later than ``t_k`` an analysis frame may end and still count for
            frame k, in seconds, in [0, 1 / frame_rate); default 1e-9 (float rounding only). The
            CLI passes half a sample, as the Node CLI does.
        on_output_frames: Called as ``on_output_frames(first_index, weights, vowels)`` with each run of output
            frames as soon as they are decided (by the first analysis frame after them, or by :meth:`finish`): the
            index of the first, their (n, 3) float32 weights and (n, 5) float32 vowel weights (None while the track
            carries none), for output that streams; default none.
    """

    def __init__(self, frame_rate: float, tolerance_seconds: float = TIME_EPSILON, on_output_frames=None) -> None:
        if not (np.isfinite(frame_rate) and frame_rate > 0):
            raise ValueError(f"frame_rate must be > 0 Hz (got {frame_rate!r})")
        if not (0 <= tolerance_seconds < 1 / frame_rate):
            raise ValueError(f"tolerance_seconds must be in [0, 1/frame_rate) (got {tolerance_seconds!r})")
        self.frame_rate = frame_rate
        self.tolerance = tolerance_seconds
        self._parts = []
        self._vowel_parts = []
        self._count = 0
        self._held = np.zeros(3, dtype=np.float32)
        self._on_output_frames = on_output_frames
        self._held_vowels = np.zeros(5, dtype=np.float32)
        self._with_vowels = False

    @property
    def frame_count(self) -> int:
        """Output frames so far."""
        return self._count

    def _emit_until(self, time: float, inclusive: bool) -> None:
        start = self._count
        count = start
        # Bounded scan: the while-loop of the TypeScript builder, one comparison per output frame.
        while True:
            t = count / self.frame_rate
            if (t > time + TIME_EPSILON) if inclusive else (t + self.tolerance >= time):
                break
            count += 1
        if count > start:
            part = np.repeat(self._held[None, :], count - start, axis=0)
            vowel_part = np.repeat(self._held_vowels[None, :], count - start, axis=0)
            self._parts.append(part)
            self._vowel_parts.append(vowel_part)
            self._count = count
            if self._on_output_frames is not None:
                self._on_output_frames(start, part, vowel_part if self._with_vowels else None)

    def add_block(self, times, weights, vowels=None) -> None:
        """Adds analysis frames in time order: their times (s), (n, 3) weights and, when the model gives them, (n, 5)
        vowel weights (the track then carries them, 0 before the first)."""
        weights = np.asarray(weights, dtype=np.float64)
        times = np.asarray(times, dtype=np.float64)
        if vowels is not None:
            self._with_vowels = True
            vowels = np.asarray(vowels, dtype=np.float64)
        for index, (time, row) in enumerate(zip(times, weights)):
            self._emit_until(float(time), False)
            self._held = row.astype(np.float32)
            if vowels is not None:
                self._held_vowels = vowels[index].astype(np.float32)

    def finish(self, metadata: TrackMetadata) -> LipTrack:
        """Emits the output frames up to the audio's duration and returns the track."""
        self._emit_until(metadata.duration, True)
        weights = np.concatenate(self._parts) if self._parts else np.zeros((0, 3), dtype=np.float32)
        vowels = None
        if self._with_vowels:
            vowels = np.concatenate(self._vowel_parts) if self._vowel_parts else np.zeros((0, 5), dtype=np.float32)
        return LipTrack(metadata=metadata, weights=weights, vowels=vowels)
