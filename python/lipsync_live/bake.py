"""The Blender-independent half of the Blender add-on: analysis at the scene frame rate, which
shape key follows which channel, and the value of every shape key at every keyframe.

Nothing here imports ``bpy``, so it is tested with plain pytest; the add-on only moves these
numbers into Blender.
"""

from __future__ import annotations

import re
from typing import Callable, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple

import numpy as np

from .offline import OfflineAnalysis
from .errors import LipSyncError
from .rigs import RIG_NAMES, RIGS, evaluate_channel
from .track import LipTrack, TrackBuilder, TrackMetadata

#: Value of a per-shape-key choice that leaves the shape key alone.
NO_CHANNEL = "none"
#: Samples pushed between two progress reports (about a second of audio at 48 kHz).
PROGRESS_BLOCK_SAMPLES = 48000


def channel_choices() -> List[Tuple[str, str]]:
    """Every channel a shape key can follow, as ``(id, label)``; ids are ``"<rig>:<channel>"``."""
    choices = [(NO_CHANNEL, "(not animated)")]
    for rig in RIG_NAMES:
        for channel in RIGS[rig]:
            choices.append((f"{rig}:{channel}", f"{channel} ({rig})"))
    return choices


def parse_channel(choice: str) -> Optional[Mapping[str, float]]:
    """A choice id to its channel mapping, None for :data:`NO_CHANNEL`.

    Raises:
        LipSyncError: for an id that names no rig channel.
    """
    if choice == NO_CHANNEL:
        return None
    rig, _, channel = choice.partition(":")
    if rig not in RIGS or channel not in RIGS[rig]:
        raise LipSyncError(f'unknown channel "{choice}"; expected "<rig>:<channel>" such as "paper:mouthOpen"')
    return RIGS[rig][channel]


def normalized(name: str) -> str:
    """Lower case without separators, so ``Mouth_Open``, ``mouth open`` and ``mouthOpen`` compare equal."""
    return re.sub(r"[^0-9a-z]", "", name.lower())


def match_shape_keys(shape_key_names: Sequence[str], rig: str, reference: Optional[str] = None) -> Dict[str, str]:
    """Pairs shape keys with the rig's channels by name (ignoring case and separators).

    Args:
        shape_key_names: The mesh's shape keys, in order.
        rig: ``paper``, ``arkit``, ``oculus`` or ``vrm``.
        reference: The reference ("Basis") key, never animated; default None.

    Returns:
        Shape key name -> choice id (``"<rig>:<channel>"``) for every shape key whose name is a channel's.
    """
    if rig not in RIGS:
        raise LipSyncError(f'unknown rig "{rig}"; expected one of {", ".join(RIG_NAMES)}')
    by_name = {normalized(channel): channel for channel in RIGS[rig]}
    out: Dict[str, str] = {}
    for name in shape_key_names:
        if name == reference:
            continue
        channel = by_name.get(normalized(name))
        if channel is not None:
            out[name] = f"{rig}:{channel}"
    return out


def scene_frame_rate(fps: int, fps_base: float) -> float:
    """Blender's frame rate in Hz: ``render.fps / render.fps_base`` (29.97 is 30 / 1.001)."""
    if not (fps > 0 and fps_base > 0):
        raise LipSyncError(f"the scene frame rate must be > 0 (fps {fps}, fps_base {fps_base})")
    return fps / fps_base


def bake_track(
    samples,
    sample_rate: float,
    frame_rate: float,
    source: str = "",
    progress: Optional[Callable[[float], None]] = None,
    causal: bool = False,
    **options,
) -> LipTrack:
    """Analyses audio and resamples the weights to ``frame_rate`` frames per second.

    Uses the same sample-and-hold as the CLI (see :class:`~lipsync_live.track.TrackBuilder`): frame k
    at ``k / frame_rate`` s holds the latest analysis frame that ended by then. The analysis frames are
    the offline bake, aligned with the audio (see :class:`~lipsync_live.offline.OfflineAnalysis`), unless
    ``causal``.

    Args:
        samples: Mono samples, full scale +-1.
        sample_rate: Their rate in Hz.
        frame_rate: Keyframes per second (the scene's frame rate), Hz.
        source: Name written into the track's metadata.
        progress: Called with the fraction of the audio analysed, 0 ... 1.
        causal: True for the live engine's frames (late by the analysis delay); default False.
        **options: Engine options (preset, sensitivity, smoothing, vocal_tract, vowels, ...); ``vowels`` (default:
            the preset's, on for ``default``, off for the paper presets) decides whether the vowel channels of the
            VRM, Oculus and ARKit rigs follow the vowel weights or the rig's fixed mix of the three weights.
    """
    samples = np.asarray(samples, dtype=np.float32).reshape(-1)
    if samples.shape[0] == 0:
        raise LipSyncError("the sound has no samples")
    analysis = OfflineAnalysis(sample_rate, causal=causal, **options)
    builder = TrackBuilder(frame_rate, 0.5 / sample_rate)
    total = samples.shape[0]
    for at in range(0, total, PROGRESS_BLOCK_SAMPLES):
        frames = analysis.push(samples[at : at + PROGRESS_BLOCK_SAMPLES])
        builder.add_block(frames.time, frames.weights, frames.vowels)
        if progress is not None:
            progress(min(1.0, (at + PROGRESS_BLOCK_SAMPLES) / total))
    frames = analysis.finish()
    builder.add_block(frames.time, frames.weights, frames.vowels)
    resolved = analysis.engine.options
    metadata = TrackMetadata(
        source=source,
        duration=total / sample_rate,
        sample_rate=sample_rate,
        frame_rate=frame_rate,
        preset=resolved.preset,
        params={"sensitivity": resolved.sensitivity, "smoothing": resolved.smoothing, "vocalTract": resolved.vocal_tract},
        causal=analysis.causal,
        shift=analysis.delay_seconds,
    )
    return builder.finish(metadata)


def shape_key_curves(track: LipTrack, assignments: Mapping[str, str]) -> Dict[str, np.ndarray]:
    """The value of every assigned shape key at every output frame.

    Args:
        track: From :func:`bake_track`.
        assignments: Shape key name -> choice id; :data:`NO_CHANNEL` entries are skipped.

    Returns:
        Shape key name -> (frames,) values in [0, 1].
    """
    weights = track.weights.astype(np.float64)
    vowels = None if track.vowels is None else track.vowels.astype(np.float64)
    curves: Dict[str, np.ndarray] = {}
    for name, choice in assignments.items():
        mapping = parse_channel(choice)
        if mapping is not None:
            curves[name] = evaluate_channel(mapping, weights, vowels)
    return curves


def keyframe_points(values: np.ndarray, first_frame: float) -> np.ndarray:
    """Flat ``[frame0, value0, frame1, value1, ...]`` for ``FCurve.keyframe_points.foreach_set("co", ...)``."""
    values = np.asarray(values, dtype=np.float64)
    frames = first_frame + np.arange(values.shape[0], dtype=np.float64)
    return np.stack([frames, values], axis=-1).reshape(-1)


def decimate(values: np.ndarray, tolerance: float = 0.0) -> np.ndarray:
    """Indices of the keyframes to keep: drops a key equal (within ``tolerance``) to both neighbours.

    A held value (sample-and-hold at a frame rate above the analysis rate) needs no key on every frame.
    """
    values = np.asarray(values, dtype=np.float64)
    if values.shape[0] <= 2:
        return np.arange(values.shape[0])
    same_as_prev = np.abs(values[1:-1] - values[:-2]) <= tolerance
    same_as_next = np.abs(values[1:-1] - values[2:]) <= tolerance
    keep = np.concatenate([[True], ~(same_as_prev & same_as_next), [True]])
    return np.flatnonzero(keep)


def summary(curves: Mapping[str, np.ndarray]) -> Iterable[str]:
    """One line per shape key: name, peak value."""
    for name, values in curves.items():
        yield f"{name}: peak {float(values.max()) if values.size else 0.0:.2f}"
