"""The offline bake aligned with the audio, mirroring ``src/core/delay.ts`` and ``src/core/offline.ts``.

The live engine's frames are late by half its analysis window and by its smoothing. Offline the whole
audio is known, so :class:`OfflineAnalysis` keeps the engine's frame grid (frame i at the end of hop i)
but gives each frame the weights the engine reached :attr:`OfflineAnalysis.delay_seconds` later (linear
interpolation between the two engine frames around ``t + delay``; energies and spectrum of the earlier
one), padding the audio with silence so the last frames are produced. ``causal=True`` gives the live
frames unchanged.
"""

from __future__ import annotations

import math
from typing import Optional

import numpy as np

from .default_model import DEFAULT_MODEL_TUNING
from .engine import FrameBlock, LipSyncEngine
from .errors import LipSyncError
from .jsmath import js_round
from .options import ResolvedOptions


def _one_pole_delay_hops(rate: float) -> float:
    """DC group delay, in hops, of ``y += (x - y) * rate`` applied once per hop: ``(1 - rate) / rate``."""
    return 0.0 if rate >= 1 else (1 - rate) / rate


def analysis_delay_seconds(
    options: ResolvedOptions, history_length: int, sample_rate: float, hop_seconds: float
) -> float:
    """How late the engine's frames are against their audio, in seconds, from the preset's parameters.

    Half the analysis window (``history_length / 2`` samples: a frame's time is the end of its window)
    plus the smoothing's group delay: for the paper model tau / (1 - tau) frames (one-pole smoothing of
    the magnitude spectrum per frame); for the default model the mean of the delays of its attack and
    release poles (release -(1/60) / ln tau s, attack ``attackRatio`` of it, rate 1 - e^(-hop/T)).
    """
    window = history_length / 2 / sample_rate
    tau = options.smoothing
    if options.model == "paper":
        return window + (tau / (1 - tau)) * hop_seconds
    release_s = -1 / 60 / math.log(tau) if tau > 0 else 0
    attack_s = release_s * DEFAULT_MODEL_TUNING["attackRatio"]

    def rate(seconds: float) -> float:
        return 1 - math.exp(-hop_seconds / seconds) if seconds > 0 else 1

    smoothing_hops = (_one_pole_delay_hops(rate(attack_s)) + _one_pole_delay_hops(rate(release_s))) / 2
    return window + smoothing_hops * hop_seconds


def engine_delay_seconds(engine: LipSyncEngine) -> float:
    """:func:`analysis_delay_seconds` for an engine's options in force (``LipSyncEngine.delaySeconds``)."""
    return analysis_delay_seconds(engine.options, engine.model.history_length, engine.sample_rate, engine.hop_seconds)


class OfflineAnalysis:
    """The engine over audio whose whole length is known: frames aligned with the audio unless ``causal``.

    Args:
        sample_rate: Sample rate in Hz.
        causal: True for exactly the live engine's frames; default False (aligned).
        **options: Engine options.

    Attributes:
        engine: The causal engine underneath.
        causal: Whether the frames are the live ones.
        delay_seconds: The shift applied in seconds, rounded to 1 microsecond (0 when causal).
    """

    def __init__(self, sample_rate: float, causal: bool = False, **options) -> None:
        if not isinstance(causal, bool):
            raise LipSyncError(f"causal must be true or false (got {causal!r})")
        self.engine = LipSyncEngine(sample_rate, **options)
        self.causal = causal
        self.delay_seconds = 0.0 if causal else js_round(engine_delay_seconds(self.engine) * 1e6) / 1e6
        self._history: Optional[FrameBlock] = None
        self._pending_end = np.zeros(0, dtype=np.int64)
        self._pending_time = np.zeros(0)
        self._finished = False

    def _widths(self):
        opts = self.engine.options
        bands = 6 if opts.model == "default" else len(opts.band_edges) - 1
        model = self.engine.model
        bins = (model.fft_size if opts.model == "default" else model.history_length) >> 1
        return bands, bins

    def _empty(self) -> FrameBlock:
        bands, bins = self._widths()
        opts = self.engine.options
        return FrameBlock(
            end=np.zeros(0, dtype=np.int64),
            time=np.zeros(0),
            weights=np.zeros((0, 3)),
            energies=np.zeros((0, bands)) if opts.include_energies else None,
            spectrum=np.zeros((0, bins)) if opts.include_spectrum else None,
            vowels=np.zeros((0, 5)) if opts.vowels else None,
        )

    def push(self, samples) -> FrameBlock:
        """Feeds samples; returns the frames whose weights are known by now."""
        if self._finished:
            raise LipSyncError("push after finish")
        block = self.engine.push(samples)
        if self.causal:
            return block
        self._keep(block, pending=True)
        return self._drain(final=False)

    def finish(self) -> FrameBlock:
        """Runs the engine on enough silence after the audio and returns the remaining frames (none when causal)."""
        if self._finished or self.causal:
            self._finished = True
            return self._empty()
        self._finished = True
        rate = self.engine.sample_rate
        pad = math.ceil(self.delay_seconds * rate) + math.ceil(self.engine.hop_seconds * rate) + 1
        self._keep(self.engine.push(np.zeros(pad)), pending=False)
        return self._drain(final=True)

    def _keep(self, block: FrameBlock, pending: bool) -> None:
        bands, bins = self._widths()
        self._history = block if self._history is None else FrameBlock.concatenate([self._history, block], bands, bins)
        if pending:
            self._pending_end = np.concatenate([self._pending_end, block.end])
            self._pending_time = np.concatenate([self._pending_time, block.time])

    def _drain(self, final: bool) -> FrameBlock:
        history = self._history
        if history is None or len(history) == 0 or self._pending_time.shape[0] == 0:
            return self._empty()
        targets = self._pending_time + self.delay_seconds
        ready = targets.shape[0] if final else int(np.searchsorted(targets, history.time[-1], side="left"))
        if ready == 0:
            return self._empty()
        target = targets[:ready]
        count = len(history)
        # The latest engine frame at or before each target (-1: before the first one).
        before = np.searchsorted(history.time, target, side="right") - 1
        low = np.clip(before, 0, count - 1)
        high = np.clip(before + 1, 0, count - 1)
        between = (before >= 0) & (before < count - 1)
        a = history.weights[low]
        b = history.weights[high]
        with np.errstate(invalid="ignore", divide="ignore"):
            f = (target - history.time[low]) / (history.time[high] - history.time[low])
        weights = a.copy()
        weights[between] = (a + (b - a) * f[:, None])[between]
        vowels = None
        if history.vowels is not None:
            va = history.vowels[low]
            vb = history.vowels[high]
            vowels = va.copy()
            vowels[between] = (va + (vb - va) * f[:, None])[between]
        out = FrameBlock(
            end=self._pending_end[:ready],
            time=self._pending_time[:ready],
            weights=weights,
            energies=None if history.energies is None else history.energies[low],
            spectrum=None if history.spectrum is None else history.spectrum[low],
            vowels=vowels,
        )
        self._pending_end = self._pending_end[ready:]
        self._pending_time = self._pending_time[ready:]
        keep = int(low[-1])
        self._history = FrameBlock(
            end=history.end[keep:],
            time=history.time[keep:],
            weights=history.weights[keep:],
            energies=None if history.energies is None else history.energies[keep:],
            spectrum=None if history.spectrum is None else history.spectrum[keep:],
            vowels=None if history.vowels is None else history.vowels[keep:],
        )
        return out


def analyze_buffer(samples, sample_rate: float, causal: bool = False, **options) -> FrameBlock:
    """Runs the engine over a whole buffer and returns every frame, aligned with the audio unless ``causal``.

    Args:
        samples: Mono samples, linear, full scale +-1.
        sample_rate: Sample rate in Hz, 3000 ... 768000.
        causal: True for exactly the live engine's frames (late by :attr:`OfflineAnalysis.delay_seconds`);
            default False: the same frame grid, weights shifted earlier by the model's group delay.
        **options: Engine options (see :func:`~lipsync_live.options.resolve_options`).

    Returns:
        One frame per hop; a trailing part shorter than a hop yields no frame.

    Raises:
        LipSyncError: for invalid arguments.
    """
    try:
        array = np.asarray(samples, dtype=np.float64)
    except (TypeError, ValueError):
        raise LipSyncError("samples must be a sequence of numbers") from None
    if array.ndim != 1:
        raise LipSyncError(f"samples must be one-dimensional mono audio (got shape {array.shape})")
    analysis = OfflineAnalysis(sample_rate, causal=causal, **options)
    bands, bins = analysis._widths()
    return FrameBlock.concatenate([analysis.push(array), analysis.finish()], bands, bins)
