"""The named parameter sets, mirroring ``src/core/presets.ts`` value for value.

This dictionary is the single place the Python twin reads presets from. To add a preset that
``src/core/presets.ts`` gained, add one entry here in the same order; ``tests/test_presets.py``
fails while the two lists differ.
"""

from types import MappingProxyType

#: Band edges of Llorach et al. (2016), eq. (4), in Hz at vocal-tract factor 1.
PAPER_BAND_EDGES_HZ = (0, 500, 700, 3000, 6000)

#: The analysis models the engine can run: ``paper`` is Llorach et al. (2016) as its authors coded it,
#: ``default`` the project's own model (:mod:`lipsync_live.default_model`).
MODEL_NAMES = ("paper", "default")


def _preset(**values):
    return MappingProxyType(values)


#: Every preset by name. Fields: ``model``; ``sensitivity`` (delta, dimensionless); ``smoothing``
#: (tau in [0, 1), once per analysis frame); ``vocalTract`` (gamma, scales the band edges: a number, or
#: ``"auto"``, estimated from the voice, default model only);
#: ``fftSize`` (samples); ``frameRate`` (analysis frames per second of audio, Hz); ``bandEdges`` (Hz).
PRESETS = MappingProxyType(
    {
        "default": _preset(
            model="default",
            sensitivity=0.5,
            smoothing=0.4,
            vocalTract="auto",
            fftSize=1024,
            frameRate=100,
            bandEdges=PAPER_BAND_EDGES_HZ,
        ),
        "paper": _preset(
            model="paper",
            sensitivity=0.5,
            smoothing=0.6,
            vocalTract=1,
            fftSize=1024,
            frameRate=60,
            bandEdges=PAPER_BAND_EDGES_HZ,
        ),
        "paper-male": _preset(
            model="paper",
            sensitivity=0.5,
            smoothing=0.6,
            vocalTract=0.8,
            fftSize=1024,
            frameRate=60,
            bandEdges=PAPER_BAND_EDGES_HZ,
        ),
    }
)

#: Every preset name, in documentation order (the order of ``PRESETS``).
PRESET_NAMES = tuple(PRESETS)

#: The preset used when none is named.
DEFAULT_PRESET = "default"
