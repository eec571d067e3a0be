"""Engine options: resolved against a preset and validated, as ``src/core/options.ts`` does."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional, Sequence, Tuple, Union

from .errors import LipSyncError
from .jsformat import js_number
from .presets import DEFAULT_PRESET, PRESET_NAMES, PRESETS

#: Smallest fftSize the Web Audio spec allows for an AnalyserNode, in samples.
MIN_FFT_SIZE = 32
#: Largest fftSize the Web Audio spec allows for an AnalyserNode, in samples.
MAX_FFT_SIZE = 32768
#: Lowest sample rate the engine accepts, in Hz (the Web Audio API's minimum).
MIN_SAMPLE_RATE = 3000
#: Highest sample rate the engine accepts, in Hz (the Web Audio API's maximum).
MAX_SAMPLE_RATE = 768000

#: The option names :func:`resolve_options` accepts.
KNOWN_OPTIONS = (
    "preset",
    "sensitivity",
    "smoothing",
    "vocal_tract",
    "fft_size",
    "frame_rate",
    "hop_size",
    "band_edges",
    "include_energies",
    "include_spectrum",
    "vowels",
)


@dataclass(frozen=True)
class ResolvedOptions:
    """Options with every field resolved against the preset and validated.

    Attributes:
        preset: The preset the options started from.
        model: The analysis model of the preset.
        sensitivity: Sensitivity delta of eq. (3), dimensionless.
        smoothing: Smoothing tau per analysis frame, in [0, 0.999].
        vocal_tract: Vocal-tract factor gamma in [0.5, 2], or ``'auto'`` (default model only: estimated from the voice).
        fft_size: Window length in samples.
        frame_rate: Analysis frames per second of audio time (Hz), or None when ``hop_size`` is set.
        hop_size: Hop in samples, or None when frames follow ``frame_rate``.
        band_edges: Band edges in Hz at gamma = 1.
        include_energies: Whether frames carry the band energies.
        include_spectrum: Whether frames carry the processed spectrum.
        vowels: Whether frames carry the five vowel weights a i u e o.
    """

    preset: str
    model: str
    sensitivity: float
    smoothing: float
    vocal_tract: Union[float, str]
    fft_size: int
    frame_rate: Optional[float]
    hop_size: Optional[int]
    band_edges: Tuple[float, ...]
    include_energies: bool
    include_spectrum: bool
    vowels: bool


def _is_number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _js_text(value) -> str:
    # The value as TypeScript's String(value) writes it, so that both engines print the same message.
    if not _is_number(value):
        return repr(value)
    if math.isnan(value):
        return "NaN"
    if math.isinf(value):
        return "Infinity" if value > 0 else "-Infinity"
    return js_number(value)


def _finite_in_range(name: str, value, low: float, high: float, unit: str = ""):
    if not _is_number(value) or not math.isfinite(value) or value < low or value > high:
        raise LipSyncError(f"{name} must be a number in [{_js_text(low)}, {_js_text(high)}]{unit} (got {_js_text(value)})")
    return value


def _resolve_vocal_tract(value, model: str, preset: str):
    if value != "auto":
        return _finite_in_range("vocal_tract", value, 0.5, 2)
    if model != "default":
        raise LipSyncError(f"vocal_tract 'auto' needs the default model (preset \"{preset}\" takes a number in [0.5, 2])")
    return value


def assert_fft_size(fft_size) -> None:
    """Raises :class:`LipSyncError` unless ``fft_size`` is a power of two in [32, 32768] samples."""
    is_power_of_two = (
        _is_number(fft_size) and float(fft_size).is_integer() and fft_size > 0 and (int(fft_size) & (int(fft_size) - 1)) == 0
    )
    if not is_power_of_two or fft_size < MIN_FFT_SIZE or fft_size > MAX_FFT_SIZE:
        raise LipSyncError(
            f"fft_size must be a power of two between {MIN_FFT_SIZE} and {MAX_FFT_SIZE} (got {fft_size!r})"
        )


def assert_sample_rate(sample_rate) -> None:
    """Raises :class:`LipSyncError` unless the sample rate is a finite number in [3000, 768000] Hz."""
    _finite_in_range("sample_rate", sample_rate, MIN_SAMPLE_RATE, MAX_SAMPLE_RATE, " Hz")


def resolve_options(
    preset: Optional[str] = None,
    sensitivity: Optional[float] = None,
    smoothing: Optional[float] = None,
    vocal_tract: Optional[Union[float, str]] = None,
    fft_size: Optional[int] = None,
    frame_rate: Optional[float] = None,
    hop_size: Optional[int] = None,
    band_edges: Optional[Sequence[float]] = None,
    include_energies: bool = False,
    include_spectrum: bool = False,
    vowels: Optional[bool] = None,
) -> ResolvedOptions:
    """Resolves options against their preset and validates them.

    Args:
        preset: Preset name, one of :data:`~lipsync_live.presets.PRESET_NAMES`; default ``paper``.
        sensitivity: Delta (dimensionless) in [-10, 10]; default: the preset's (paper 0.5).
        smoothing: Tau in [0, 0.999], once per analysis frame; default: the preset's (paper 0.6).
        vocal_tract: Gamma in [0.5, 2], scales the band edges, or ``'auto'`` (default model only) to estimate it
            from the voice's formant spacing as it speaks; default: the preset's (default ``'auto'``, paper 1).
            A number overrides the estimate.
        fft_size: Window in samples, a power of two in 32 ... 32768; default: the preset's (paper 1024).
        frame_rate: Analysis frames per second of audio time (Hz, > 0); default: the preset's (paper 60).
        hop_size: Hop between frames in samples (integer >= 1); default None (use ``frame_rate``).
        band_edges: Increasing band edges in Hz at gamma = 1, at least two; default: the preset's.
        include_energies: Attach the band energies E[m] to every frame; default False.
        include_spectrum: Attach the processed spectrum to every frame; default False.
        vowels: Estimate the five vowel weights a i u e o (``FrameBlock.vowels``) and drive the rigs' vowel channels
            with them; default: True under the default model, False under the paper model (an opt-in there: the
            paper's three weights stay bit-exact either way).

    Raises:
        LipSyncError: naming the first invalid field, its valid range and the value received.
    """
    preset_name = DEFAULT_PRESET if preset is None else preset
    if not isinstance(preset_name, str) or preset_name not in PRESETS:
        raise LipSyncError(f'unknown preset "{preset_name}" (known: {", ".join(PRESET_NAMES)})')
    values = PRESETS[preset_name]
    size = values["fftSize"] if fft_size is None else fft_size
    assert_fft_size(size)
    if hop_size is not None and frame_rate is not None:
        raise LipSyncError("set either hop_size (samples) or frame_rate (Hz), not both")
    resolved_hop = None
    resolved_rate = None
    if hop_size is not None:
        if not _is_number(hop_size) or not float(hop_size).is_integer() or hop_size < 1:
            raise LipSyncError(f"hop_size must be a whole number of samples >= 1 (got {hop_size!r})")
        resolved_hop = int(hop_size)
    else:
        resolved_rate = _finite_in_range(
            "frame_rate", values["frameRate"] if frame_rate is None else frame_rate, 0.001, 100000, " Hz"
        )
    edges = values["bandEdges"] if band_edges is None else band_edges
    try:
        edges = tuple(edges)
    except TypeError:
        raise LipSyncError("band_edges must be a list of at least two frequencies in Hz") from None
    if len(edges) < 2:
        raise LipSyncError("band_edges must be a list of at least two frequencies in Hz")
    for index, edge in enumerate(edges):
        if not _is_number(edge) or not math.isfinite(edge) or edge < 0 or (index > 0 and edge <= edges[index - 1]):
            raise LipSyncError(f"band_edges must be increasing frequencies >= 0 Hz (got {list(edges)})")
    # The default model sizes its window in milliseconds (16 ms at any rate) and places its bands itself: a window
    # length or band edges given for it would be silently ignored, so they are refused.
    if values["model"] == "default":
        for name, given in (("fft_size", fft_size), ("band_edges", band_edges)):
            if given is not None:
                raise LipSyncError(
                    f'{name} does not apply to the default model (preset "{preset_name}" uses a 16 ms window and'
                    ' its own bands); use preset "paper" to set it'
                )
    return ResolvedOptions(
        preset=preset_name,
        model=values["model"],
        sensitivity=_finite_in_range(
            "sensitivity", values["sensitivity"] if sensitivity is None else sensitivity, -10, 10
        ),
        smoothing=_finite_in_range("smoothing", values["smoothing"] if smoothing is None else smoothing, 0, 0.999),
        vocal_tract=_resolve_vocal_tract(
            values["vocalTract"] if vocal_tract is None else vocal_tract, values["model"], preset_name
        ),
        fft_size=int(size),
        frame_rate=resolved_rate,
        hop_size=resolved_hop,
        band_edges=edges,
        include_energies=include_energies is True,
        include_spectrum=include_spectrum is True,
        vowels=_resolve_vowels(vowels, values["model"]),
    )


def _resolve_vowels(value, model: str) -> bool:
    if value is None:
        return model == "default"
    if not isinstance(value, bool):
        raise LipSyncError(f"vowels must be true or false (got {_js_text(value)})")
    return value
