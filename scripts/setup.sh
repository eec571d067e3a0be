#!/usr/bin/env bash
# One-time set-up of a fresh Debian 12 machine (run as root, or with sudo available):
# system packages for the browser tests, the speech fixtures and the corpus builder, then npm ci.
set -euo pipefail
cd "$(dirname "$0")/.."

APT_PACKAGES=(chromium espeak-ng sox festival festvox-us-slt-hts)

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
