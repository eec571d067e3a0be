#!/usr/bin/env bash
# Regenerates the committed speech fixtures in test/fixtures/ (needs espeak-ng and sox).
set -euo pipefail
cd "$(dirname "$0")/../test/fixtures"
espeak-ng -v en-us -s 150 -w speech-22050.wav "Bob bought a blue balloon for his mom. Whose shoes are those?"
sox speech-22050.wav -r 44100 speech-44100.wav
sox speech-22050.wav -r 48000 speech-48000.wav
