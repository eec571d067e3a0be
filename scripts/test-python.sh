#!/usr/bin/env bash
# Runs the Python twin's pytest suite with the virtual environment made by scripts/setup.sh.
set -euo pipefail
cd "$(dirname "$0")/.."
PYTHON=python/.venv/bin/python
if [ ! -x "$PYTHON" ]; then
  echo "lipsync-live: python/.venv is missing; run 'bash scripts/setup.sh' first" >&2
  exit 2
fi
cd python
exec "../$PYTHON" -m pytest -q "$@"
