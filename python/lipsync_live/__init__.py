"""lipsync-live for Python: the twin of the TypeScript engine (Llorach et al. 2016).

Speech audio in, three lip weights (kiss, lipsClosed, mouthOpen) per frame out, with the same
numbers as the web and Node engines; plus offline formats, live OSC / VMC output and a Blender add-on.
"""

from .analyser import SpectrumAnalyser, blackman_window
from .bands import apply_sensitivity, band_bins, band_energies
from .engine import Frame, FrameBlock, LipSyncEngine, PaperModel, analyze_buffer
from .errors import ERROR_PREFIX, LipSyncError
from .offline import OfflineAnalysis, analysis_delay_seconds
from .options import MAX_SAMPLE_RATE, MIN_SAMPLE_RATE, ResolvedOptions, resolve_options
from .presets import DEFAULT_PRESET, PRESET_NAMES, PRESETS
from .rules import WEIGHT_NAMES, paper_rules
from .vocal_tract import REFERENCE_FORMANT_SPACING_HZ, VOCAL_TRACT_ESTIMATION, FormantSpacing, VocalTractEstimator

#: Version of this package; kept equal to the npm package's version (a test checks).
__version__ = "0.1.0"

__all__ = [
    "DEFAULT_PRESET",
    "ERROR_PREFIX",
    "FormantSpacing",
    "Frame",
    "FrameBlock",
    "LipSyncEngine",
    "LipSyncError",
    "MAX_SAMPLE_RATE",
    "MIN_SAMPLE_RATE",
    "OfflineAnalysis",
    "PRESETS",
    "PRESET_NAMES",
    "PaperModel",
    "REFERENCE_FORMANT_SPACING_HZ",
    "ResolvedOptions",
    "SpectrumAnalyser",
    "VOCAL_TRACT_ESTIMATION",
    "VocalTractEstimator",
    "WEIGHT_NAMES",
    "analysis_delay_seconds",
    "analyze_buffer",
    "apply_sensitivity",
    "band_bins",
    "band_energies",
    "blackman_window",
    "paper_rules",
    "resolve_options",
]
