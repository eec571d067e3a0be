"""The streaming engine and ``analyze_buffer``, mirroring ``src/core/engine.ts`` and ``paper-model.ts``.

Frame i (i = 1, 2, ...) ends at sample ``i * hop_size``, or at ``Math.round(i * sampleRate / frameRate)``
when a frame rate is set, and analyses the fftSize samples before its end (silence before the first
sample). Samples are held as float32, as the TypeScript engine's ring buffer holds them, and
non-finite samples count as silence. Frames are computed a batch at a time with numpy; the
smoothing, which links each frame to the one before, runs frame by frame.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Iterator, List, Optional

import numpy as np

from .analyser import SpectrumAnalyser
from .bands import apply_sensitivity, band_bins, band_energies
from .default_model import DefaultModel
from .errors import LipSyncError
from .jsmath import js_round
from .options import ResolvedOptions, assert_sample_rate, resolve_options
from .rules import paper_rules
from .vowels import PaperVowels

#: Frames analysed per numpy batch: bounds memory (about 16 MB at fftSize 1024) whatever the input length.
BATCH_FRAMES = 2048


@dataclass
class Frame:
    """One analysis frame: the three weights at an instant of audio time.

    Attributes:
        time: End of the analysed audio in seconds since the first sample pushed.
        kiss: Lip rounding weight in [0, 1].
        lips_closed: Lips-pressed weight in [0, 1].
        mouth_open: Jaw-opening weight in [0, 1].
        energies: Band energies E[m] when ``include_energies`` is set, else None.
        spectrum: Processed spectrum per FFT bin when ``include_spectrum`` is set, else None.
        vowels: The five vowel weights (a, i, u, e, o), each in [0, 1], when the option ``vowels`` is on, else None.
    """

    time: float
    kiss: float
    lips_closed: float
    mouth_open: float
    energies: Optional[np.ndarray] = None
    spectrum: Optional[np.ndarray] = None
    vowels: Optional[np.ndarray] = None


@dataclass
class FrameBlock:
    """Consecutive frames as arrays (what :meth:`LipSyncEngine.push` and :func:`analyze_buffer` return).

    Attributes:
        end: (n,) end sample of each frame, counted from the first sample pushed.
        time: (n,) end of the analysed audio in seconds.
        weights: (n, 3) kiss, lipsClosed, mouthOpen, each in [0, 1].
        energies: (n, bands) band energies, or None unless ``include_energies``.
        spectrum: (n, fftSize / 2) processed spectrum, or None unless ``include_spectrum``.
        vowels: (n, 5) vowel weights a i u e o, each in [0, 1], or None unless the option ``vowels`` is on.
    """

    end: np.ndarray
    time: np.ndarray
    weights: np.ndarray
    energies: Optional[np.ndarray] = None
    spectrum: Optional[np.ndarray] = None
    vowels: Optional[np.ndarray] = None

    def __len__(self) -> int:
        return int(self.end.shape[0])

    def __iter__(self) -> Iterator[Frame]:
        for index in range(len(self)):
            kiss, lips_closed, mouth_open = (float(v) for v in self.weights[index])
            yield Frame(
                time=float(self.time[index]),
                kiss=kiss,
                lips_closed=lips_closed,
                mouth_open=mouth_open,
                energies=None if self.energies is None else self.energies[index].copy(),
                spectrum=None if self.spectrum is None else self.spectrum[index].copy(),
                vowels=None if self.vowels is None else self.vowels[index].copy(),
            )

    @staticmethod
    def concatenate(blocks: List["FrameBlock"], bands: int, bins: int) -> "FrameBlock":
        """Joins blocks in order (an empty list gives an empty block with the given widths)."""

        def join(name, width):
            parts = [getattr(block, name) for block in blocks]
            if any(part is None for part in parts):
                return None
            return np.concatenate(parts) if parts else np.zeros((0, width))

        return FrameBlock(
            end=np.concatenate([b.end for b in blocks]) if blocks else np.zeros(0, dtype=np.int64),
            time=np.concatenate([b.time for b in blocks]) if blocks else np.zeros(0),
            weights=np.concatenate([b.weights for b in blocks]) if blocks else np.zeros((0, 3)),
            energies=join("energies", bands) if blocks else None,
            spectrum=join("spectrum", bins) if blocks else None,
            vowels=join("vowels", 5) if blocks else None,
        )


class PaperModel:
    """Spectrum (eqs. 1-2) -> sensitivity (3) -> band bins (4-5) -> energies (6) -> rules (7-9).

    Holds the analyser's smoothing state, so it must see the frames in order.

    Args:
        options: Resolved engine options.
        sample_rate: Sample rate in Hz.
        hop_seconds: Hop between frames in s (the opt-in vowel stage's time step); default 1/60.
    """

    def __init__(self, options: ResolvedOptions, sample_rate: float, hop_seconds: float = 1 / 60) -> None:
        self.analyser = SpectrumAnalyser(options.fft_size, options.smoothing)
        self.sensitivity = options.sensitivity
        self.bins = band_bins(options.band_edges, options.vocal_tract, options.fft_size, sample_rate)
        self.sample_rate = sample_rate
        self.vocal_tract = options.vocal_tract
        #: The opt-in vowel stage, or None unless the option ``vowels`` is on.
        self.vowel_stage = None
        self._configure_vowels(options, hop_seconds)

    def _configure_vowels(self, options: ResolvedOptions, hop_seconds: float) -> None:
        if not options.vowels:
            self.vowel_stage = None
        elif self.vowel_stage is not None:
            self.vowel_stage.set_hop(hop_seconds)
        else:
            self.vowel_stage = PaperVowels(self.sample_rate, options.fft_size, hop_seconds)

    @property
    def history_length(self) -> int:
        """Samples of history the model reads per frame (fftSize)."""
        return self.analyser.fft_size

    def update(self, options: ResolvedOptions, sample_rate: float, hop_seconds: Optional[float] = None) -> None:
        """Applies delta, tau and gamma without losing the smoothing state (same fftSize and band count); the
        paper smooths once per frame whatever the hop, which only the opt-in vowel stage uses."""
        if hop_seconds is not None and not (hop_seconds > 0):
            return
        self.analyser.smoothing_time_constant = options.smoothing
        self.sensitivity = options.sensitivity
        self.bins = band_bins(options.band_edges, options.vocal_tract, options.fft_size, sample_rate)
        self.vocal_tract = options.vocal_tract
        if hop_seconds is not None:
            self._configure_vowels(options, hop_seconds)

    def reset(self) -> None:
        """Forgets the smoothing state."""
        self.analyser.reset()
        if self.vowel_stage is not None:
            self.vowel_stage.estimator.reset()

    def stages(self, blocks: np.ndarray) -> dict:
        """Runs every stage over (frames, fftSize) blocks in order and returns each stage's arrays.

        Keys: ``magnitudes``, ``smoothed``, ``decibels``, ``processed``, ``energies``, ``weights``, ``vowels``
        ((frames, 5), or None unless the option ``vowels`` is on).
        """
        magnitudes = self.analyser.magnitudes(blocks)
        smoothed = self.analyser.smooth(magnitudes)
        decibels = self.analyser.decibels(smoothed)
        processed = apply_sensitivity(decibels, self.sensitivity)
        energies = band_energies(processed, self.bins)
        weights = paper_rules(energies)
        return {
            "magnitudes": magnitudes,
            "smoothed": smoothed,
            "decibels": decibels,
            "processed": processed,
            "energies": energies,
            "weights": weights,
            "vowels": None if self.vowel_stage is None else self.vowel_stage.stages(blocks, weights, self.vocal_tract),
        }


class LipSyncEngine:
    """Push blocks of samples of any length, get frames at a fixed hop in audio time.

    Args:
        sample_rate: Sample rate of the pushed audio in Hz, 3000 ... 768000.
        **options: Engine options (see :func:`~lipsync_live.options.resolve_options`); default: the ``paper`` preset.

    Raises:
        LipSyncError: for an invalid sample rate or option.

    Example:
        >>> engine = LipSyncEngine(48000, preset="paper")
        >>> block = engine.push(samples)          # doctest: +SKIP
        >>> block.weights[:, 2]                   # mouthOpen per frame  # doctest: +SKIP
    """

    def __init__(self, sample_rate: float, **options) -> None:
        assert_sample_rate(sample_rate)
        self.sample_rate = sample_rate
        self._options = resolve_options(**options)
        self._model = self._create_model(self._options)
        self._history = np.zeros(self._model.history_length, dtype=np.float32)
        self._samples_in = 0
        self._frame_index = 0
        self._clock_origin = 0
        self._next_frame_end = self._frame_end(1)

    @property
    def options(self) -> ResolvedOptions:
        """The options in force, resolved against the preset."""
        return self._options

    @property
    def samples_processed(self) -> int:
        """Samples pushed since construction or the last :meth:`reset`."""
        return self._samples_in

    @property
    def hop_seconds(self) -> float:
        """Hop between frames in seconds (the mean hop when a frame rate does not divide the sample rate)."""
        if self._options.hop_size is not None:
            return self._options.hop_size / self.sample_rate
        return 1 / self._options.frame_rate

    @property
    def window_samples(self) -> int:
        """Samples each frame analyses: ``fft_size`` for the paper model, 16 ms of audio for the default model."""
        return self._model.history_length

    @property
    def model(self):
        """The analysis model in use (:class:`PaperModel` or :class:`~lipsync_live.default_model.DefaultModel`)."""
        return self._model

    def _create_model(self, options: ResolvedOptions):
        hop = options.hop_size / self.sample_rate if options.hop_size is not None else 1 / options.frame_rate
        if options.model == "default":
            return DefaultModel(options, self.sample_rate, hop)
        return PaperModel(options, self.sample_rate, hop)

    def set_options(self, **changes) -> None:
        """Changes options while running, as ``LipSyncEngine.setOptions`` does in TypeScript.

        Delta, tau, gamma and band edges (same count) change without losing state (a number for gamma fixes
        the default model's bands, ``vocal_tract="auto"`` returns them to the estimate heard so far); a new preset,
        fftSize or band count rebuilds the analysis (its smoothing restarts) but keeps the audio
        history and the frame clock. Unnamed options keep their values unless ``preset`` changes,
        in which case they take the new preset's values.

        Raises:
            LipSyncError: for an invalid option; the engine is then unchanged.
        """
        current = self._options
        unknown = set(changes) - {
            "preset", "sensitivity", "smoothing", "vocal_tract", "fft_size", "frame_rate", "hop_size",
            "band_edges", "include_energies", "include_spectrum", "vowels",
        }  # fmt: skip
        if unknown:
            raise LipSyncError(f'unknown option "{sorted(unknown)[0]}"')
        if changes.get("preset") is not None and changes["preset"] != current.preset:
            merged = {}
        else:
            merged = {
                "preset": current.preset,
                "sensitivity": current.sensitivity,
                "smoothing": current.smoothing,
                "vocal_tract": current.vocal_tract,
                **({"fft_size": current.fft_size, "band_edges": current.band_edges} if current.model == "paper" else {}),
                "include_energies": current.include_energies,
                "include_spectrum": current.include_spectrum,
                "vowels": current.vowels,
            }
            if current.hop_size is not None:
                merged["hop_size"] = current.hop_size
            else:
                merged["frame_rate"] = current.frame_rate
        merged.update(changes)
        if changes.get("hop_size") is not None:
            merged.pop("frame_rate", None)
        if changes.get("frame_rate") is not None:
            merged.pop("hop_size", None)
        nxt = resolve_options(**merged)
        rebuild = (
            nxt.model != current.model
            or nxt.fft_size != current.fft_size
            or len(nxt.band_edges) != len(current.band_edges)
        )
        self._options = nxt
        if rebuild:
            self._model = self._create_model(nxt)
            size = self._model.history_length
            old = self._history.shape[0]
            if size != old:
                keep = min(size, old)
                history = np.zeros(size, dtype=np.float32)
                history[size - keep :] = self._history[old - keep :]
                self._history = history
        else:
            self._model.update(nxt, self.sample_rate, self.hop_seconds)
        if nxt.hop_size != current.hop_size or nxt.frame_rate != current.frame_rate:
            self._frame_index = 0
            self._clock_origin = self._samples_in
            self._next_frame_end = self._frame_end(1)

    def reset(self) -> None:
        """Forgets all audio and smoothing state; the next sample pushed is time 0 again."""
        self._model.reset()
        self._history = np.zeros(self._model.history_length, dtype=np.float32)
        self._samples_in = 0
        self._frame_index = 0
        self._clock_origin = 0
        self._next_frame_end = self._frame_end(1)

    def _frame_end(self, index: int) -> int:
        hop_size = self._options.hop_size
        if hop_size is not None:
            hops = index * hop_size
        else:
            hops = js_round((index * self.sample_rate) / self._options.frame_rate)
        return self._clock_origin + max(hops, 1)

    def push(self, samples) -> FrameBlock:
        """Feeds samples and returns every frame whose end falls inside them, in order.

        Args:
            samples: Mono samples, linear, full scale +-1, any length (0 is fine). Non-finite
                samples (NaN, +-inf) count as silence.

        Returns:
            The frames completed by these samples (possibly none).
        """
        values = np.asarray(samples, dtype=np.float64).reshape(-1)
        # Held as float32 as the TypeScript ring holds them (a finite double beyond float32 becomes
        # infinite there too); then every non-finite sample is read as silence.
        with np.errstate(over="ignore", invalid="ignore"):
            values = values.astype(np.float32)
        values = np.where(np.isfinite(values), values, np.float32(0))
        size = self._model.history_length
        start = self._samples_in
        stop = start + values.shape[0]
        ends = []
        while self._next_frame_end <= stop:
            end = self._next_frame_end
            ends.append(end)
            self._frame_index += 1
            nxt = self._frame_end(self._frame_index + 1)
            # With a frame rate above the sample rate two frames can round to the same sample; keep the hop >= 1.
            while nxt <= end:
                self._frame_index += 1
                nxt = self._frame_end(self._frame_index + 1)
            self._next_frame_end = nxt
        buffer = np.concatenate([self._history, values])
        self._history = buffer[buffer.shape[0] - size :].copy()
        self._samples_in = stop
        end_array = np.array(ends, dtype=np.int64)
        opts = self._options
        bands = 6 if opts.model == "default" else len(opts.band_edges) - 1
        bins = (self._model.fft_size if opts.model == "default" else size) >> 1
        if not ends:
            return FrameBlock(
                end=end_array,
                time=np.zeros(0),
                weights=np.zeros((0, 3)),
                energies=np.zeros((0, bands)) if opts.include_energies else None,
                spectrum=np.zeros((0, bins)) if opts.include_spectrum else None,
                vowels=np.zeros((0, 5)) if opts.vowels else None,
            )
        windows = np.lib.stride_tricks.sliding_window_view(buffer, size)
        # Row r of `windows` holds the `size` samples that end at sample start + r.
        rows = end_array - start
        parts = []
        for first in range(0, rows.shape[0], BATCH_FRAMES):
            chunk = rows[first : first + BATCH_FRAMES]
            stages = self._model.stages(windows[chunk])
            parts.append(
                FrameBlock(
                    end=end_array[first : first + BATCH_FRAMES],
                    time=end_array[first : first + BATCH_FRAMES] / self.sample_rate,
                    weights=stages["weights"],
                    energies=stages["energies"] if opts.include_energies else None,
                    spectrum=stages["processed"] if opts.include_spectrum else None,
                    vowels=stages["vowels"],
                )
            )
        return FrameBlock.concatenate(parts, bands, bins)


def analyze_buffer(samples, sample_rate: float, causal: bool = False, **options) -> FrameBlock:
    """Runs the engine over a whole buffer: :func:`lipsync_live.offline.analyze_buffer` (aligned with the
    audio by default; ``causal=True`` for exactly the live engine's frames)."""
    from .offline import analyze_buffer as offline_analyze_buffer

    return offline_analyze_buffer(samples, sample_rate, causal=causal, **options)
