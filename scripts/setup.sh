#!/usr/bin/env bash
# One-time set-up of a fresh Debian 12 machine (run as root, or with sudo available):
# system packages for the browser tests (Chromium, Firefox ESR, PulseAudio), the speech fixtures, the corpus builder
# and Blender's Python module,
# then npm ci, then a Python virtual environment in python/.venv with the twin, pytest and bpy.
set -euo pipefail
cd "$(dirname "$0")/.."

APT_PACKAGES=(
  chromium espeak-ng sox festival festvox-us-slt-hts
  # Firefox ESR for the browser tests in a second engine, and PulseAudio for its null output sink: Firefox's
  # realtime audio crashes without one (test/helpers/firefox.ts starts the server and loads the sink)
  firefox-esr pulseaudio pulseaudio-utils
  # an X server without a screen: Firefox has WebGL (three.js, the demo, the examples) only on a display
  xvfb
  python3-venv
  # PortAudio for sounddevice, the Python twin's microphone (python/tests/test_microphone.py captures a PulseAudio
  # null sink through ALSA's pulse device, which libasound2-plugins, a dependency of pulseaudio, provides)
  libportaudio2
  # shared libraries that the bpy wheel (Blender as a Python module) links against
  libgl1 libsm6 libice6 libx11-6 libxext6 libxfixes3 libxi6 libxkbcommon0 libxrender1
)

missing=()
for package in "${APT_PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q "install ok installed" || missing+=("$package")
done
if [ "${#missing[@]}" -gt 0 ]; then
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  echo "setup: installing ${missing[*]}" >&2
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2
fi

npm ci --no-audit --no-fund >&2

# The Python twin's tests, with sounddevice for its microphone; bpy (about 300 MB) lets the Blender add-on be tested
# in real Blender. It exists only for the Python version Blender ships with (3.11 for bpy 5.0), so it is skipped, with
# a note, elsewhere.
if [ ! -x python/.venv/bin/python ]; then
  python3 -m venv python/.venv
fi
python/.venv/bin/python -m pip install --quiet --disable-pip-version-check -e 'python[test,mic]' >&2
if ! python/.venv/bin/python -c 'import bpy' >/dev/null 2>&1; then
  python/.venv/bin/python -m pip install --quiet --disable-pip-version-check bpy >&2 \
    || echo "setup: bpy is not available for $(python/.venv/bin/python --version); the Blender tests will be skipped" >&2
fi
