"""The named parameter sets, read from ``tables/presets.json``.

That file is a copy of ``src/core/tables/presets.json``, which the TypeScript package reads too: to add or
change a preset, edit that JSON and run ``npm run build`` (or ``node scripts/tables.mjs``), which refreshes
the copy here. ``tests/test_presets.py`` still compares the two packages' presets, and ``tests/test_tables.py``
fails while the copy is stale.
"""

from .tables_data import load_table

#: Band edges of Llorach et al. (2016), eq. (4), in Hz at vocal-tract factor 1.
PAPER_BAND_EDGES_HZ = load_table("bands")["paperBandEdgesHz"]

#: The analysis models the engine can run: ``paper`` is Llorach et al. (2016) as its authors coded it,
#: ``default`` the project's own model (:mod:`lipsync_live.default_model`).
MODEL_NAMES = ("paper", "default")

#: Every preset by name. Fields: ``model``; ``sensitivity`` (delta, dimensionless); ``smoothing``
#: (tau in [0, 1), once per analysis frame); ``vocalTract`` (gamma, scales the band edges: a number, or
#: ``"auto"``, estimated from the voice, default model only);
#: ``fftSize`` (samples); ``frameRate`` (analysis frames per second of audio, Hz); ``bandEdges`` (Hz).
PRESETS = load_table("presets")

#: Every preset name, in documentation order (the order of ``PRESETS``).
PRESET_NAMES = tuple(PRESETS)

#: The preset used when none is named.
DEFAULT_PRESET = "default"
