"""Builds the installable add-on zip: ``python python/blender/build_addon.py [OUT_DIR]``.

The zip holds ``lipsync_live_blender/`` with a copy of the ``lipsync_live`` package inside it, so
Blender needs nothing but its own Python and numpy. Prints the zip's path.
"""

from __future__ import annotations

import sys
import zipfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
PACKAGE = HERE.parent / "lipsync_live"
ADDON = HERE / "lipsync_live_blender"


def build(out_dir: Path) -> Path:
    """Writes ``lipsync_live_blender-<version>.zip`` into ``out_dir`` and returns its path."""
    version = next(line.split('"')[1] for line in (PACKAGE / "__init__.py").read_text(encoding="utf-8").splitlines() if line.startswith("__version__"))
    out_dir.mkdir(parents=True, exist_ok=True)
    target = out_dir / f"lipsync_live_blender-{version}.zip"
    with zipfile.ZipFile(target, "w", zipfile.ZIP_DEFLATED) as archive:
        for path in sorted(ADDON.rglob("*.py")):
            archive.write(path, f"lipsync_live_blender/{path.relative_to(ADDON).as_posix()}")
        # The engine's modules and the shared tables they read (presets, rigs, tuning: lipsync_live/tables/*.json).
        for path in sorted([*PACKAGE.rglob("*.py"), *PACKAGE.rglob("tables/*.json")]):
            archive.write(path, f"lipsync_live_blender/lipsync_live/{path.relative_to(PACKAGE).as_posix()}")
    return target


if __name__ == "__main__":
    print(build(Path(sys.argv[1]) if len(sys.argv) > 1 else HERE.parent / "dist"))
