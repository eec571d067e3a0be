"""The analyze formats against the spec of the Node command (issue 5), without Node; and JS number text."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np
import pytest

from conftest import FIXTURES_DIR, PYTHON_DIR, REPO_ROOT, node_binary
from lipsync_live.jsformat import fixed4, js_number, js_stringify, to_fixed
from lipsync_live.formats import SHAPE_THRESHOLDS, fixed4_all, shape_of
from lipsync_live.rigs import RIGS

SPEECH = FIXTURES_DIR / "speech-22050.wav"


def analyze(*args, cwd=None):
    return subprocess.run(
        [sys.executable, "-m", "lipsync_live", "analyze", *args], capture_output=True, timeout=120, check=False,
        cwd=cwd, env={**os.environ, "PYTHONPATH": str(PYTHON_DIR)},
    )  # fmt: skip


def test_csv_header_times_and_four_decimals():
    completed = analyze(str(SPEECH), "-f", "csv", "--frame-rate", "30")
    assert completed.returncode == 0 and completed.stderr == b""
    lines = completed.stdout.decode().splitlines()
    assert lines[0] == "time,kiss,lipsClosed,mouthOpen"
    rows = [line.split(",") for line in lines[1:]]
    duration = 96948 / 22050
    assert len(rows) == int(duration * 30) + 1
    for k, row in enumerate(rows):
        assert row[0] == fixed4(k / 30)
        assert all(len(cell.split(".")[1]) == 4 for cell in row)
        assert all(0 <= float(cell) <= 1 for cell in row[1:])


def test_tsv_and_rig_names():
    completed = analyze(str(SPEECH), "-f", "tsv", "--rig", "vrm")
    assert completed.stdout.decode().splitlines()[0] == "time\taa\tih\tou\tee\toh"


def test_json_document():
    completed = analyze(str(SPEECH), "-f", "json", "--rig", "arkit", "--preset", "paper-male")
    document = json.loads(completed.stdout)
    assert document["formatVersion"] == 1
    metadata = document["metadata"]
    assert metadata["source"] == "speech-22050.wav"
    assert metadata["duration"] == 96948 / 22050
    assert (metadata["sampleRate"], metadata["frameRate"], metadata["preset"], metadata["rig"]) == (22050, 60, "paper-male", "arkit")
    assert metadata["params"]["vocalTract"] == 0.8 and metadata["generator"].startswith("lipsync-live ")
    assert document["channels"] == list(RIGS["arkit"])
    assert all(len(frame) == 1 + len(RIGS["arkit"]) for frame in document["frames"])
    assert completed.stdout.decode().count("\n    [") == len(document["frames"])


def test_rhubarb_formats():
    assert analyze(str(SPEECH), "-f", "rhubarb-tsv", "--extended-shapes", "GH").stdout.decode().splitlines()[-1] == "4.40\tA"
    tsv = analyze(str(SPEECH), "-f", "rhubarb-tsv").stdout.decode().splitlines()
    assert tsv[0].startswith("0.00\t") and tsv[-1] == "4.40\tX"
    starts = [float(line.split("\t")[0]) for line in tsv]
    assert starts == sorted(starts) and len(set(starts)) == len(starts)
    assert {line.split("\t")[1] for line in tsv} <= set("ABCDEFGHX")
    cues = json.loads(analyze(str(SPEECH), "-f", "rhubarb-json").stdout)["mouthCues"]
    assert cues[0]["start"] == 0 and cues[-1]["end"] == 4.4
    assert all(a["end"] == b["start"] for a, b in zip(cues, cues[1:]))
    paper = SHAPE_THRESHOLDS["paper"]
    assert shape_of(0, 0, 0, paper) is None and shape_of(0, 0.5, 0, paper) == "G" and shape_of(0.1, 0.2, 0.3, paper) == "D"
    assert shape_of(0.1, 0.2, 0.3) == "C" and shape_of(0.1, 0.2, 0.7) == "D"  # the default model's thresholds
    assert shape_of(0.8, 0, 0.15, paper) == "F" and shape_of(0.5, 0, 0.2, paper) == "C"  # strong rounding wins over opening


def test_three_clip():
    clip = json.loads(analyze(str(SPEECH), "-f", "three-clip", "--rig", "oculus").stdout)
    assert clip["name"] == "speech-22050" and clip["blendMode"] == 2500
    assert [track["name"] for track in clip["tracks"]] == [f".morphTargetInfluences[{c}]" for c in RIGS["oculus"]]
    assert all(track["type"] == "number" and len(track["times"]) == len(track["values"]) for track in clip["tracks"])


def test_outputs_beside_inputs_and_under_out_dir(tmp_path):
    (tmp_path / "in" / "sub").mkdir(parents=True)
    for name in ("a.wav", "sub/b.wav"):
        (tmp_path / "in" / name).write_bytes(SPEECH.read_bytes())
    completed = analyze("in", "-f", "csv", cwd=tmp_path)
    assert completed.returncode == 0
    assert (tmp_path / "in" / "a.csv").exists() and (tmp_path / "in" / "sub" / "b.csv").exists()
    completed = analyze("in", "-f", "json", "--out-dir", "out", cwd=tmp_path)
    assert completed.returncode == 0 and (tmp_path / "out" / "sub" / "b.json").exists()


@pytest.mark.parametrize(
    "args, fragment",
    [
        ([], "analyze needs at least one input"),
        (["x.wav", "--format", "mp4"], "--format must be one of"),
        (["x.wav", "--smoothness", "2"], "--smoothness must be a number in [0, 0.999]"),
        (["x.wav", "--frame-rate", "abc"], '--frame-rate must be a number (got "abc")'),
        (["x.wav", "--frame-rate", "0"], "--frame-rate must be > 0"),
        (["x.wav", "--preset", "nope"], "--preset must be one of default, paper, paper-male"),
        (["x.wav", "-o", "a", "--out-dir", "b"], "not both"),
        (["x.wav", "--bogus"], "unrecognized arguments"),
        (["x.wav", "--extended-shapes", "GGX"], "--extended-shapes must be letters from GHX"),
    ],
)
def test_usage_errors_exit_2(args, fragment):
    completed = analyze(*args)
    stderr = completed.stderr.decode()
    assert completed.returncode == 2 and stderr.startswith("lipsync-live: ") and fragment in stderr
    assert "Traceback" not in stderr and completed.stdout == b""


def test_missing_input_and_unwritable_output(tmp_path):
    completed = analyze(str(tmp_path / "missing.wav"))
    assert completed.returncode == 1 and "file not found" in completed.stderr.decode()
    # With -o as well: still "not found" and exit 1, nothing written (it was a usage error, exit 2).
    completed = analyze(str(tmp_path / "missing.wav"), "-o", str(tmp_path / "out.csv"))
    assert completed.returncode == 1 and "missing.wav: file not found" in completed.stderr.decode()
    assert not (tmp_path / "out.csv").exists()
    completed = analyze(str(SPEECH), str(tmp_path / "missing.wav"), "-o", str(tmp_path / "out.csv"))
    assert completed.returncode == 2 and "takes a single input file" in completed.stderr.decode()
    (tmp_path / "blocker").write_text("a file where a folder should be")
    completed = analyze(str(SPEECH), "-o", str(tmp_path / "blocker" / "out.csv"))
    assert completed.returncode == 1 and "cannot write" in completed.stderr.decode()
    assert "Traceback" not in completed.stderr.decode()


def test_to_fixed_rounds_halves_away_from_zero_on_the_binary_value():
    assert to_fixed(0.03125, 4) == "0.0313"  # an exact half: '%.4f' would give 0.0312
    assert to_fixed(2.675, 2) == "2.67"  # 2.675 is 2.67499999... in binary
    assert to_fixed(-0.00001, 4) == "-0.0000" and fixed4(-0.00001) == "0.0000"
    assert fixed4_all([0.03125, 0.5, 1 / 3]) == ["0.0313", "0.5000", "0.3333"]


def test_js_number_layout():
    assert [js_number(v) for v in (1.0, 60, 0.1, 1e-7, 1.5e-7, 1e21, 1e20, 0.000001, -2.5, 5e-324)] == [
        "1", "60", "0.1", "1e-7", "1.5e-7", "1e+21", "100000000000000000000", "0.000001", "-2.5", "5e-324",
    ]  # fmt: skip
    assert js_stringify({"a": [1.0, "é\n"], "b": None, "c": True}) == '{"a":[1,"é\\n"],"b":null,"c":true}'


def test_number_text_matches_node_on_random_values():
    node = node_binary()
    if node is None:
        pytest.skip("node is not installed")
    rng = np.random.default_rng(42)
    values = np.concatenate([
        rng.uniform(0, 1, 3000),
        rng.integers(0, 200000, 2000) / 2 ** rng.integers(1, 12, 2000),  # many exact halves
        10.0 ** rng.uniform(-12, 25, 2000) * rng.choice([-1, 1], 2000),
        np.arange(0, 100) / 60,
    ])  # fmt: skip
    script = (
        "const v = JSON.parse(require('fs').readFileSync(0, 'utf8'));"
        "process.stdout.write(JSON.stringify(v.map((x) => [String(x), x.toFixed(4), x.toFixed(2)])));"
    )
    completed = subprocess.run([node, "-e", script], input=json.dumps(values.tolist()), capture_output=True, text=True, timeout=60, cwd=REPO_ROOT, check=True)
    expected = json.loads(completed.stdout)
    for value, (text, four, two) in zip(values.tolist(), expected):
        assert js_number(value) == text, value
        if abs(value) < 1e21:
            assert to_fixed(value, 4) == four, value
            assert to_fixed(value, 2) == two, value
    small = values[np.abs(values) < 1e15]
    assert fixed4_all(small) == ["0.0000" if t == "-0.0000" else t for t in (e[1] for v, e in zip(values.tolist(), expected) if abs(v) < 1e15)]


def test_the_installed_lipsync_py_command_is_the_module():
    command = os.path.join(os.path.dirname(sys.executable), "lipsync-py")
    if not os.path.exists(command):
        pytest.skip("lipsync-py is not installed next to this Python (pip install -e python)")
    installed = subprocess.run([command, "analyze", str(SPEECH), "-f", "csv"], capture_output=True, timeout=120)
    assert installed.returncode == 0 and installed.stderr == b""
    assert installed.stdout == analyze(str(SPEECH), "-f", "csv").stdout
