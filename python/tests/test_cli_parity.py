"""The Python and Node CLIs write the same bytes for the same input and options.

The same bytes except, rarely, a number one unit apart in its last printed digit: the two engines agree to about 1e-7
relative at worst (an ill-conditioned LPC frame amplifies the last-bit differences of numpy's FFT and Python's cosines
against the TypeScript ones), so now and then a weight lands on the other side of a rounding tie. `assert_same_output`
allows that for at most one number in a thousand (one per file below that), and nothing else: every other character
must match.

Runs the built Node command (``dist/cli/main.js`` in the repository, or the file named by
``LIPSYNC_NODE_CLI``) and ``python -m lipsync_live`` on the same WAV files; skips with the reason
when Node or the built Node CLI is missing.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys

import numpy as np
import pytest

from conftest import FIXTURES_DIR, PYTHON_DIR, REPO_ROOT, node_binary
from wavs import speech_like, wav_bytes

NODE_CLI = os.environ.get("LIPSYNC_NODE_CLI") or str(REPO_ROOT / "dist" / "cli" / "main.js")


def require_node_cli() -> str:
    node = node_binary()
    if node is None:
        pytest.skip("node is not installed: cannot run the Node CLI")
    if not os.path.exists(NODE_CLI):
        pytest.skip(f"{NODE_CLI} is missing: build the Node CLI (`npm run build`) to compare the two CLIs")
    return node


_NUMBER = re.compile(rb"-?\d+(?:\.\d+)?(?:[eE][-+]?\d+)?")


def assert_same_output(python_bytes: bytes, node_bytes: bytes, label: str) -> None:
    """Byte-identical, or the same text with at most one number in a thousand one unit apart in its last digit."""
    if python_bytes == node_bytes:
        return
    assert _NUMBER.sub(b"#", python_bytes) == _NUMBER.sub(b"#", node_bytes), f"{label}: outputs differ beyond numbers"
    python_numbers = _NUMBER.findall(python_bytes)
    node_numbers = _NUMBER.findall(node_bytes)
    apart = 0
    for ours, theirs in zip(python_numbers, node_numbers):
        if ours == theirs:
            continue
        # One unit in the last place: the same number of decimals, digits one apart as integers.
        same_shape = b"." in ours and b"." in theirs and len(ours.split(b".")[1]) == len(theirs.split(b".")[1])
        assert same_shape and b"e" not in (ours + theirs).lower(), f"{label}: {ours!r} against {theirs!r}"
        assert abs(int(ours.replace(b".", b"")) - int(theirs.replace(b".", b""))) == 1, f"{label}: {ours!r} vs {theirs!r}"
        apart += 1
    assert apart <= max(1, len(node_numbers) // 1000), f"{label}: {apart} of {len(node_numbers)} numbers apart"


def run_both(args, cwd):
    node = require_node_cli()
    node_run = subprocess.run([node, NODE_CLI, *args], capture_output=True, cwd=cwd, timeout=120, check=False)
    python_run = subprocess.run(
        [sys.executable, "-m", "lipsync_live", *args], capture_output=True, cwd=cwd, timeout=120, check=False,
        env={**os.environ, "PYTHONPATH": str(PYTHON_DIR)},
    )  # fmt: skip
    return node_run, python_run


@pytest.fixture(scope="module")
def inputs(tmp_path_factory):
    folder = tmp_path_factory.mktemp("parity")
    signal = speech_like(44100, 1.3)
    stereo = np.stack([signal, 0.5 * np.roll(signal, 300)], axis=-1)
    files = {
        "speech-22050.wav": (FIXTURES_DIR / "speech-22050.wav").read_bytes(),
        "speech-48000.wav": (FIXTURES_DIR / "speech-48000.wav").read_bytes(),
        "stereo-24.wav": wav_bytes(stereo, 44100, "pcm24"),
        "float32-16k.wav": wav_bytes(speech_like(16000, 0.9, seed=3), 16000, "float32", extensible=True),
        "pcm8-11k.wav": wav_bytes(speech_like(11025, 0.7, seed=5), 11025, "pcm8", extra_chunk=True),
        "float64-3ch.wav": wav_bytes(np.stack([signal, -signal, 0.2 * signal], axis=-1)[:30000], 44100, "float64"),
    }
    for name, data in files.items():
        (folder / name).write_bytes(data)
    return folder, sorted(files)


FORMATS = ("csv", "tsv", "json", "rhubarb-json", "rhubarb-tsv", "three-clip")
# Every format on the paper rig, and every rig on the formats that write rig channels.
COMBINATIONS = [(f, "paper") for f in FORMATS] + [(f, r) for f in ("csv", "json", "three-clip") for r in ("arkit", "oculus", "vrm")]


def compare_folders(inputs, tmp_path, args):
    """Runs both CLIs over the whole input folder with --out-dir and compares every output file."""
    folder, names = inputs
    node_dir = tmp_path / "node"
    python_dir = tmp_path / "python"
    node = require_node_cli()
    node_run = subprocess.run(
        [node, NODE_CLI, "analyze", ".", "--out-dir", str(node_dir), "-q", *args],
        capture_output=True, cwd=folder, timeout=120, check=False,
    )  # fmt: skip
    python_run = subprocess.run(
        [sys.executable, "-m", "lipsync_live", "analyze", ".", "--out-dir", str(python_dir), "-q", *args],
        capture_output=True, cwd=folder, timeout=120, check=False, env={**os.environ, "PYTHONPATH": str(PYTHON_DIR)},
    )  # fmt: skip
    assert node_run.returncode == 0, node_run.stderr.decode()
    assert python_run.returncode == 0, python_run.stderr.decode()
    node_files = sorted(p.name for p in node_dir.iterdir())
    assert sorted(p.name for p in python_dir.iterdir()) == node_files and len(node_files) == len(names)
    for file in node_files:
        assert_same_output((python_dir / file).read_bytes(), (node_dir / file).read_bytes(), f"{file} {args}")


@pytest.mark.parametrize("format_name, rig", COMBINATIONS)
def test_formats_and_rigs_are_byte_identical(inputs, tmp_path, format_name, rig):
    compare_folders(inputs, tmp_path, ["-f", format_name, "--rig", rig])


@pytest.mark.parametrize(
    "options",
    [
        ["-f", "json", "--frame-rate", "24"],
        ["-f", "json", "--frame-rate", "29.97"],
        ["-f", "csv", "--frame-rate", "1000"],
        ["-f", "json", "--preset", "paper-male", "--sensitivity", "0.62", "--smoothness", "0.3", "--vocal-tract", "0.9"],
        ["-f", "json", "--preset", "default", "--sensitivity", "0.4", "--smoothness", "0", "--vocal-tract", "1.2"],
        ["-f", "json", "--vocal-tract", "auto"],
        ["-f", "csv", "--preset", "default", "--vocal-tract", "1.1"],
        ["-f", "csv", "--preset", "paper", "--rig", "arkit"],
        ["-f", "rhubarb-tsv", "--preset", "paper"],
        ["-f", "rhubarb-json", "--preset", "paper", "--extended-shapes", ""],
        ["-f", "rhubarb-tsv", "--extended-shapes", "GX"],
        ["-f", "json", "--causal"],
        ["-f", "csv", "--preset", "paper", "--causal"],
        ["-f", "json", "--preset", "paper", "--frame-rate", "100"],
        ["-f", "csv", "--frame-rate", "100", "--smoothness", "0.8"],
        # --vowels (issue 14): the vowel weights under a paper preset, the rigs' fallback under default.
        ["-f", "csv", "--preset", "paper", "--rig", "vrm", "--vowels", "on"],
        ["-f", "json", "--preset", "paper-male", "--rig", "oculus", "--vowels", "on", "--frame-rate", "24"],
        ["-f", "three-clip", "--preset", "paper", "--rig", "arkit", "--vowels", "on", "--causal"],
        ["-f", "jsonl", "--preset", "paper", "--rig", "vrm", "--vowels", "off"],
        ["-f", "csv", "--rig", "vrm", "--vowels", "off"],
        ["-f", "json", "--rig", "arkit", "--vowels", "off", "--causal"],
        ["-f", "csv", "--rig", "oculus", "--vowels", "on"],
    ],
)
def test_options_are_byte_identical(inputs, tmp_path, options):
    compare_folders(inputs, tmp_path, options)


def test_standard_output_is_byte_identical(inputs):
    folder, names = inputs
    node_run, python_run = run_both(["analyze", names[0], "-f", "csv"], folder)
    assert node_run.returncode == python_run.returncode == 0
    assert python_run.stdout == node_run.stdout


BAD_INPUTS = {
    "empty.wav": b"",
    "text.wav": b"this is not audio at all\n",
    "truncated.wav": wav_bytes(np.zeros(1000), 16000)[:600],
    "huge-chunk.wav": wav_bytes(np.zeros(10), 16000)[:40] + b"\xff\xff\xff\xff" + b"\0" * 20,
    "alaw.wav": wav_bytes(np.zeros(10), 16000)[:20] + b"\x06\x00" + wav_bytes(np.zeros(10), 16000)[22:],
    "nan.wav": wav_bytes(np.array([0.1, np.nan, 0.2] * 100), 16000, "float32"),
    "no-data.wav": wav_bytes(np.zeros(10), 16000)[:36],
}


def test_bad_inputs_fail_the_same_way(tmp_path):
    for name, data in BAD_INPUTS.items():
        (tmp_path / name).write_bytes(data)
    names = sorted(BAD_INPUTS)
    node = require_node_cli()
    node_run = subprocess.run([node, NODE_CLI, "analyze", *names, "-f", "csv", "-j", "1", "-q"], capture_output=True, cwd=tmp_path, timeout=120, check=False)
    python_run = subprocess.run(
        [sys.executable, "-m", "lipsync_live", "analyze", *names, "-f", "csv", "-q"],
        capture_output=True, cwd=tmp_path, timeout=120, check=False, env={**os.environ, "PYTHONPATH": str(PYTHON_DIR)},
    )  # fmt: skip
    assert node_run.returncode == python_run.returncode == 1
    assert python_run.stderr.decode().splitlines() == node_run.stderr.decode().splitlines()
    assert len(python_run.stderr.decode().splitlines()) == len(names)
    assert sorted(p.name for p in tmp_path.iterdir()) == names, "a failed input left an output file"


USAGE_ERRORS = [
    ["analyze"],
    ["analyze", "a.wav", "-f", "xml"],
    ["analyze", "a.wav", "--rig", "x"],
    ["analyze", "a.wav", "--frame-rate", "0"],
    ["analyze", "a.wav", "--frame-rate", "1234567"],
    ["analyze", "a.wav", "--frame-rate", "abc"],
    ["analyze", "a.wav", "--sensitivity", "11"],
    ["analyze", "a.wav", "--smoothness", "1"],
    ["analyze", "a.wav", "--vocal-tract", "3e0"],
    ["analyze", "a.wav", "--vocal-tract", "Auto"],
    ["analyze", "a.wav", "--preset", "paper", "--vocal-tract", "auto"],
    ["analyze", "a.wav", "--preset", "nope"],
    ["analyze", "a.wav", "--extended-shapes", "Q"],
    ["analyze", "a.wav", "--vowels", "yes"],
    ["analyze", "a.wav", "--vowels", "On"],
    ["analyze", "a.wav", "--preset", "paper", "--vowels", ""],
    ["analyze", "a.wav", "b.wav", "-o", "x.json"],
    ["analyze", "a.wav", "-o", "x.json", "-d", "out"],
]


def test_help_says_the_same_of_vowels():
    """The --vowels entry of both help texts, word for word (it is plain ASCII in both)."""
    node_run, python_run = run_both(["--help"], REPO_ROOT)

    def vowels_entry(text: str):
        lines = text.splitlines()
        start = next(i for i, line in enumerate(lines) if line.lstrip().startswith("--vowels"))
        end = next(i for i in range(start + 1, len(lines)) if not lines[i].startswith(" " * 26))
        return lines[start:end]

    entry = vowels_entry(node_run.stdout.decode())
    assert vowels_entry(python_run.stdout.decode()) == entry
    assert "withoutVowels" in " ".join(entry) and "paper presets off" in " ".join(entry)


@pytest.mark.parametrize("args", USAGE_ERRORS, ids=" ".join)
def test_usage_errors_say_the_same(tmp_path, args):
    node_run, python_run = run_both(args, tmp_path)
    assert node_run.returncode == python_run.returncode == 2
    # The second line names each command's own --help.
    assert python_run.stderr.decode().splitlines()[0] == node_run.stderr.decode().splitlines()[0]
    assert not any(tmp_path.iterdir()), "a usage error wrote a file"


# Standard input: the same stream given to both commands (`analyze -`), every line and error byte for byte.
def run_both_stdin(args, data: bytes, cwd):
    node = require_node_cli()
    node_run = subprocess.run([node, NODE_CLI, *args], input=data, capture_output=True, cwd=cwd, timeout=120, check=False)
    python_run = subprocess.run(
        [sys.executable, "-m", "lipsync_live", *args], input=data, capture_output=True, cwd=cwd, timeout=120, check=False,
        env={**os.environ, "PYTHONPATH": str(PYTHON_DIR)},
    )  # fmt: skip
    return node_run, python_run


def _placeholder(wav: bytes, size: int) -> bytes:
    """The WAV with the RIFF and data sizes a writer that cannot seek leaves (ffmpeg -1, sox 0x7ffff000, 0)."""
    data = bytearray(wav)
    at = data.find(b"data") + 4
    data[at : at + 4] = size.to_bytes(4, "little")
    data[4:8] = (0xFFFFFFFF).to_bytes(4, "little")
    return bytes(data)


def _stdin_cases():
    speech = (FIXTURES_DIR / "speech-22050.wav").read_bytes()
    samples = speech_like(24000, 1.1, seed=7)
    pcm16 = np.clip(np.round(samples * 32767), -32768, 32767).astype("<i2").tobytes()
    stereo = np.stack([samples, 0.3 * np.roll(samples, 50)], axis=-1).astype("<f4").tobytes()
    return {
        "wav jsonl": (["-f", "jsonl"], speech),
        "wav jsonl causal paper": (["-f", "jsonl", "--causal", "--preset", "paper"], speech),
        "wav jsonl vrm": (["-f", "jsonl", "--rig", "vrm", "--frame-rate", "30"], speech),
        "wav json": (["-f", "json"], speech),
        "wav three-clip": (["-f", "three-clip", "--rig", "arkit"], speech),
        "wav jsonl paper vowels on": (["-f", "jsonl", "--preset", "paper", "--rig", "vrm", "--vowels", "on"], speech),
        "wav csv vowels off": (["-f", "csv", "--rig", "oculus", "--vowels", "off"], speech),
        "raw jsonl paper vowels on": (["--raw", "s16le", "--sample-rate", "24000", "-f", "jsonl", "--preset", "paper", "--rig", "arkit", "--vowels", "on"], pcm16),
        "bad vowels": (["--vowels", "1"], speech),
        "wav ffmpeg placeholder": (["-f", "jsonl"], _placeholder(speech, 0xFFFFFFFF)),
        "wav sox placeholder": (["-f", "csv"], _placeholder(speech, 0x7FFFF000)),
        "wav zero placeholder": (["-f", "jsonl", "--rig", "oculus"], _placeholder(speech, 0)),
        "raw s16le 24k": (["--raw", "s16le", "--sample-rate", "24000", "-f", "jsonl"], pcm16),
        "raw f32le stereo": (["--raw", "f32le", "--sample-rate", "24000", "--channels", "2", "-f", "jsonl", "--rig", "arkit"], stereo),
        "raw s16le rhubarb": (["--raw", "s16le", "--sample-rate", "24000", "-f", "rhubarb-json"], pcm16),
        # Errors: the same message, exit code and (whole) lines already streamed.
        "truncated raw": (["--raw", "s16le", "--sample-rate", "24000", "-f", "jsonl"], pcm16[:20001]),
        "truncated wav": (["-f", "jsonl"], speech[:30000]),
        "truncated placeholder wav": (["-f", "jsonl"], _placeholder(speech, 0xFFFFFFFF)[:10001]),
        "not a wav": (["-f", "jsonl"], b"ID3\x04 not audio"),
        "empty": (["--raw", "f32le", "--sample-rate", "16000"], b""),
        "nan": (["--raw", "f32le", "--sample-rate", "16000", "-f", "jsonl"], np.array([0.1, np.nan, 0.2], dtype="<f4").tobytes()),
        "header only": (["-f", "jsonl"], speech[:44]),
        "no data chunk": (["-f", "jsonl"], speech[:36]),
        "no fmt chunk": (["-f", "jsonl"], speech[:12]),
        "wrong raw": (["--raw", "s24le", "--sample-rate", "16000"], pcm16),
        "raw without rate": (["--raw", "s16le"], pcm16),
        "rate out of range": (["--raw", "s16le", "--sample-rate", "44100.5"], pcm16),
        "bad channels": (["--raw", "s16le", "--sample-rate", "16000", "--channels", "two"], pcm16),
        "rate without raw": (["--sample-rate", "16000"], speech),
        "out-dir": (["--out-dir", "out"], speech),
    }


STDIN_CASES = _stdin_cases()


@pytest.mark.parametrize("name", list(STDIN_CASES))
def test_standard_input_is_byte_identical(tmp_path, name):
    args, data = STDIN_CASES[name]
    node_run, python_run = run_both_stdin(["analyze", "-", *args], data, tmp_path)
    assert python_run.returncode == node_run.returncode, (python_run.stderr.decode(), node_run.stderr.decode())
    assert python_run.stdout == node_run.stdout
    node_lines = node_run.stderr.decode().splitlines()
    python_lines = python_run.stderr.decode().splitlines()
    if node_run.returncode == 2:
        # The second line names each command's own --help.
        assert python_lines[0] == node_lines[0]
    else:
        assert python_lines == node_lines
    if node_run.returncode == 0:
        assert node_run.stdout and not node_lines
    else:
        assert node_lines[0].startswith("lipsync-live: ") and "Traceback" not in python_run.stderr.decode()


def test_standard_input_usage_beside_files(tmp_path):
    (tmp_path / "a.wav").write_bytes((FIXTURES_DIR / "speech-22050.wav").read_bytes())
    for args in (["analyze", "a.wav", "--raw", "s16le", "--sample-rate", "16000"], ["analyze", "-", "a.wav"]):
        node_run, python_run = run_both(args, tmp_path)
        assert node_run.returncode == python_run.returncode == 2
        assert python_run.stderr.decode().splitlines()[0] == node_run.stderr.decode().splitlines()[0]


def test_jsonl_files_are_byte_identical(inputs, tmp_path):
    compare_folders(inputs, tmp_path, ["-f", "jsonl", "--rig", "vrm"])
    compare_folders(inputs, tmp_path / "paper", ["-f", "jsonl", "--preset", "paper", "--frame-rate", "24"])


def test_the_output_comparison_allows_only_last_digit_ties():
    assert_same_output(b"t,a\n0.1000,0.4425\n", b"t,a\n0.1000,0.4425\n", "same")
    assert_same_output(b"t,a\n0.1000,0.4426\n", b"t,a\n0.1000,0.4425\n", "one tie")
    for python_bytes, node_bytes in [
        (b"t,a\n0.1000,0.4427\n", b"t,a\n0.1000,0.4425\n"),  # two units apart
        (b"t,a\n0.1000,0.4426\n0.2000,0.1001\n", b"t,a\n0.1000,0.4425\n0.2000,0.1000\n"),  # two of four numbers
        (b'{"a":0.4425}', b'{"b":0.4425}'),  # text
        (b"0.44250", b"0.4425"),  # digits
    ]:
        with pytest.raises(AssertionError):
            assert_same_output(python_bytes, node_bytes, "bad")
