#!/bin/sh
# Regenerates the small compressed fixtures of the CLI tests from the committed speech WAV.
# Needs sox with libsox-fmt-all (mp3, ogg) and opus-tools (opusenc). The outputs are committed,
# so neither tests nor CI need these tools.
set -eu
here=$(dirname "$0")/..
out="$here/test/fixtures/cli"
mkdir -p "$out"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
sox "$here/test/fixtures/speech-22050.wav" "$tmp/clip.wav" trim 0 1.5
sox "$tmp/clip.wav" -C 48 "$out/speech.mp3"
sox "$tmp/clip.wav" -C 3 "$out/speech.ogg"
sox "$tmp/clip.wav" "$out/speech.flac"
sox "$tmp/clip.wav" -c 2 "$tmp/stereo.wav"
opusenc --quiet --bitrate 24 "$tmp/stereo.wav" "$out/speech.opus"
