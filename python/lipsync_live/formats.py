"""Output formats of baked tracks, byte for byte those of the Node ``lipsync analyze`` command.

Every exporter turns a :class:`~lipsync_live.track.LipTrack` into text chunks (their concatenation
is the file) and touches no file. Formats: ``csv``, ``tsv``, ``json``, ``rhubarb-json``,
``rhubarb-tsv``, ``three-clip`` (see ``python/README.md``).
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Callable, Iterable, List, Mapping, Optional

import numpy as np

from .jsformat import js_number, js_stringify, to_fixed
from .rigs import evaluate_channel
from .track import LipTrack

#: Version of the ``json`` format.
JSON_FORMAT_VERSION = 1
#: Rows per yielded chunk.
ROWS_PER_CHUNK = 4096
#: three.js ``NormalAnimationBlendMode``.
NORMAL_BLEND_MODE = 2500


def fixed4_all(values: np.ndarray) -> List[str]:
    """``fixed4`` of every value: ``toFixed(4)``, ``-0.0000`` written ``0.0000``.

    ``'%.4f'`` already rounds the exact binary value; it differs from ``toFixed`` only on an exact
    half (it rounds those to even), and an exact half shows as a fraction of exactly 0.5 in
    ``value * 10000`` (exact below 2**52 / 10**4), so only those few, and any larger value, go
    through the exact :func:`to_fixed`.
    """
    values = np.asarray(values, dtype=np.float64).reshape(-1)
    scaled = values * 10000
    halves = np.flatnonzero((np.abs(scaled - np.floor(scaled)) == 0.5) | ~(np.abs(values) < 2**52 / 10**4))
    texts = ["%.4f" % value for value in values.tolist()]
    for index in halves.tolist():
        texts[index] = to_fixed(values[index], 4)
    return ["0.0000" if text == "-0.0000" else text for text in texts]


def rig_values(track: LipTrack, rig: Mapping[str, Mapping[str, float]]) -> np.ndarray:
    """(frames, channels) channel values of every output frame."""
    weights = track.weights.astype(np.float64)
    vowels = None if track.vowels is None else track.vowels.astype(np.float64)
    if not rig:
        return np.zeros((track.frame_count, 0))
    return np.stack([evaluate_channel(mapping, weights, vowels) for mapping in rig.values()], axis=-1)


def _delimited(track: LipTrack, rig_name: str, rig, separator: str) -> Iterable[str]:
    names = list(rig)
    values = rig_values(track, rig)
    yield separator.join(["time", *names]) + "\n"
    times = fixed4_all(track.times())
    for first in range(0, track.frame_count, ROWS_PER_CHUNK):
        last = min(first + ROWS_PER_CHUNK, track.frame_count)
        cells = fixed4_all(values[first:last])
        width = len(names)
        lines = []
        for row in range(last - first):
            lines.append(separator.join([times[first + row], *cells[row * width : (row + 1) * width]]) + "\n")
        yield "".join(lines)


def export_csv(track: LipTrack, rig_name: str, rig, extended_shapes: str = "GHX") -> Iterable[str]:
    """``csv``: header ``time,<channel>,...``, then one line per output frame, 4 decimals."""
    return _delimited(track, rig_name, rig, ",")


def export_tsv(track: LipTrack, rig_name: str, rig, extended_shapes: str = "GHX") -> Iterable[str]:
    """``tsv``: the columns of ``csv``, separated by tabs."""
    return _delimited(track, rig_name, rig, "\t")


def export_json(track: LipTrack, rig_name: str, rig, extended_shapes: str = "GHX") -> Iterable[str]:
    """``json``: formatVersion, metadata (with ``rig``), channels and frames ``[[time, w1, ...], ...]``."""
    names = list(rig)
    metadata = {**track.metadata.as_json_object(), "rig": rig_name}
    yield (
        f'{{\n  "formatVersion": {JSON_FORMAT_VERSION},\n  "metadata": {js_stringify(metadata)},\n'
        f'  "channels": {js_stringify(names)},\n  "frames": ['
    )
    values = rig_values(track, rig)
    times = fixed4_all(track.times())
    width = len(names)
    for first in range(0, track.frame_count, ROWS_PER_CHUNK):
        last = min(first + ROWS_PER_CHUNK, track.frame_count)
        cells = fixed4_all(values[first:last])
        lines = []
        for row in range(last - first):
            k = first + row
            lines.append(("\n    [" if k == 0 else ",\n    [") + ",".join([times[k], *cells[row * width : (row + 1) * width]]) + "]")
        yield "".join(lines)
    yield "\n  ]\n}\n" if track.frame_count > 0 else "]\n}\n"


class JsonlLines:
    """JSON lines, one object per output frame, as the Node ``JsonlLines`` writes them:
    ``{"time":0.0167,"kiss":0,"lipsClosed":0,"mouthOpen":0.1234}`` with the rig's channel names as keys, every
    number rounded to 4 decimals as ``fixed4`` rounds it and written as JSON writes that number.

    Args:
        rig: The rig whose channels are written, in table order.
    """

    def __init__(self, rig) -> None:
        self._keys = [f",{js_stringify(name)}:" for name in rig]
        self._rig = rig

    def lines(self, times, values: np.ndarray) -> List[str]:
        """The lines (each with its newline) of frames at ``times`` (s) with (frames, channels) channel ``values``."""
        texts_time = fixed4_all(times)
        width = len(self._keys)
        cells = fixed4_all(values)
        out = []
        for row, time_text in enumerate(texts_time):
            parts = ['{"time":', js_number(float(time_text))]
            for c, key in enumerate(self._keys):
                parts.append(key)
                parts.append(js_number(float(cells[row * width + c])))
            parts.append("}\n")
            out.append("".join(parts))
        return out

    def frame_lines(self, first_index: int, frame_rate: float, weights: np.ndarray, vowels=None) -> List[str]:
        """The lines of output frames ``first_index`` ... (time index / frame_rate) with (n, 3) float32 ``weights``
        and, when the track carries them, (n, 5) float32 ``vowels``."""
        weights = np.asarray(weights, dtype=np.float64).reshape(-1, 3)
        if vowels is not None:
            vowels = np.asarray(vowels, dtype=np.float64).reshape(-1, 5)
        times = np.arange(first_index, first_index + weights.shape[0], dtype=np.float64) / frame_rate
        if not self._rig:
            values = np.zeros((weights.shape[0], 0))
        else:
            values = np.stack([evaluate_channel(mapping, weights, vowels) for mapping in self._rig.values()], axis=-1)
        return self.lines(times, values)


def export_jsonl(track: LipTrack, rig_name: str, rig, extended_shapes: str = "GHX") -> Iterable[str]:
    """``jsonl``: one JSON object per output frame (see :class:`JsonlLines`), no header, no metadata."""
    writer = JsonlLines(rig)
    for first in range(0, track.frame_count, ROWS_PER_CHUNK):
        last = min(first + ROWS_PER_CHUNK, track.frame_count)
        vowels = None if track.vowels is None else track.vowels[first:last]
        yield "".join(writer.frame_lines(first, track.metadata.frame_rate, track.weights[first:last], vowels))


def export_three_clip(track: LipTrack, rig_name: str, rig, extended_shapes: str = "GHX") -> Iterable[str]:
    """``three-clip``: a three.js ``AnimationClip`` JSON, one number track per channel on ``.morphTargetInfluences[name]``."""
    names = list(rig)
    clip_name = re.sub(r"\.[^.]*\Z", "", track.metadata.source)
    times_text = ",".join(fixed4_all(track.times()))
    yield (
        f'{{"name":{js_stringify(clip_name)},"duration":{fixed4_all([track.metadata.duration])[0]},'
        f'"blendMode":{NORMAL_BLEND_MODE},"tracks":['
    )
    values = rig_values(track, rig)
    for c, name in enumerate(names):
        track_name = js_stringify(f".morphTargetInfluences[{name}]")
        yield (
            f'{"," if c > 0 else ""}\n{{"name":{track_name},"type":"number","times":[{times_text}],'
            f'"values":[{",".join(fixed4_all(values[:, c]))}]}}'
        )
    yield "\n]}\n"


#: Rhubarb Lip Sync's mouth shapes: A-F basic, G, H, X extended.
MOUTH_SHAPES = ("A", "B", "C", "D", "E", "F", "G", "H", "X")

#: Thresholds of :func:`shape_of` per analysis model, on weights in [0, 1] (the Node CLI's values):
#: the models spread their weights differently (the paper's kiss sits at 0.5-0.8 through voiced
#: speech and its mouthOpen reaches only 0.1-0.3; the default model's mouthOpen spans 0-0.9).
SHAPE_THRESHOLDS = {
    "default": {"rest": 0.1, "teeth": 0.5, "closedJaw": 0.1, "wide": 0.6, "open": 0.3, "tongue": 0.3, "pucker": 0.5, "round": 0.25, "roundOverOpen": 1},
    "paper": {"rest": 0.1, "teeth": 0.4, "closedJaw": 0.05, "wide": 0.25, "open": 0.15, "tongue": 0.3, "pucker": 0.7, "round": 0.4, "roundOverOpen": 4},
}


def thresholds_for_preset(preset: str) -> dict:
    """The thresholds for a track made with the named preset (the default model's for an unknown name)."""
    from .presets import PRESETS

    return SHAPE_THRESHOLDS[PRESETS[preset]["model"] if preset in PRESETS else "default"]


_FALLBACK = {"G": "B", "H": "C", "X": "A"}


def shape_of(kiss: float, lips_closed: float, mouth_open: float, t: Optional[dict] = None) -> Optional[str]:
    """The Rhubarb shape of one frame (first match wins), or None for rest.

    1. every weight below ``rest``: rest (A or X, decided by duration later);
    2. lipsClosed >= ``teeth`` and mouthOpen < ``closedJaw``: G;
    3. lipsClosed above both other weights: B;
    4. kiss >= ``round`` and kiss >= ``roundOverOpen`` * mouthOpen: F when kiss >= ``pucker``, else E
       (strong rounding wins over opening);
    5. mouthOpen >= ``wide``: D;
    6. mouthOpen >= ``open``: H when lipsClosed >= ``tongue``, else C;
    7. kiss >= ``pucker``: F; kiss >= ``round``: E;
    8. otherwise B.

    ``t`` is one entry of :data:`SHAPE_THRESHOLDS`; default the ``default`` model's.
    """
    t = SHAPE_THRESHOLDS["default"] if t is None else t
    if kiss < t["rest"] and lips_closed < t["rest"] and mouth_open < t["rest"]:
        return None
    if lips_closed >= t["teeth"] and mouth_open < t["closedJaw"]:
        return "G"
    if lips_closed > kiss and lips_closed > mouth_open:
        return "B"
    if kiss >= t["round"] and kiss >= t["roundOverOpen"] * mouth_open:
        return "F" if kiss >= t["pucker"] else "E"
    if mouth_open >= t["wide"]:
        return "D"
    if mouth_open >= t["open"]:
        return "H" if lips_closed >= t["tongue"] else "C"
    if kiss >= t["pucker"]:
        return "F"
    if kiss >= t["round"]:
        return "E"
    return "B"


@dataclass
class MouthCue:
    """A shape held from ``start`` to ``end`` seconds."""

    start: float
    end: float
    value: str


def mouth_cues(track: LipTrack, min_cue_duration: float = 0.05, max_closure_duration: float = 0.3, extended_shapes: str = "GHX") -> List[MouthCue]:
    """Rhubarb-style mouth cues covering 0 ... duration without gaps.

    Rest frames become A (closed lips) when the rest lasts at most ``max_closure_duration`` seconds
    between two sounds, else X (idle); runs shorter than ``min_cue_duration`` seconds merge into
    the cue before; shapes outside ``extended_shapes`` fall back as Rhubarb's do (G->B, H->C, X->A).
    """
    frame_rate = track.metadata.frame_rate
    duration = track.metadata.duration
    thresholds = thresholds_for_preset(track.metadata.preset)
    weights = track.weights.astype(np.float64).tolist()
    runs: List[MouthCue] = []
    for k in range(track.frame_count):
        start = k / frame_rate
        end = min((k + 1) / frame_rate, duration)
        if end <= start:
            break
        value = shape_of(*weights[k], thresholds) or "rest"
        if runs and runs[-1].value == value:
            runs[-1].end = end
        else:
            runs.append(MouthCue(start, end, value))
    for i, run in enumerate(runs):
        if run.value != "rest":
            continue
        inside = 0 < i < len(runs) - 1
        run.value = "A" if inside and run.end - run.start <= max_closure_duration else "X"
    cues: List[MouthCue] = []
    for run in runs:
        value = run.value
        while value not in extended_shapes and value in _FALLBACK:
            value = _FALLBACK[value]
        if cues and (cues[-1].value == value or run.end - run.start < min_cue_duration):
            cues[-1].end = run.end
        else:
            cues.append(MouthCue(run.start, run.end, value))
    if len(cues) > 1 and cues[0].end - cues[0].start < min_cue_duration:
        cues[1].start = cues[0].start
        cues.pop(0)
    merged: List[MouthCue] = []
    for cue in cues:
        if merged and merged[-1].value == cue.value:
            merged[-1].end = cue.end
        else:
            merged.append(cue)
    return merged


def _rounded_cues(cues: List[MouthCue]) -> List[dict]:
    out: List[dict] = []
    for cue in cues:
        start = to_fixed(cue.start, 2)
        end = to_fixed(cue.end, 2)
        if end == start:
            continue
        if out and out[-1]["value"] == cue.value:
            out[-1]["end"] = end
        else:
            out.append({"start": out[-1]["end"] if out else start, "end": end, "value": cue.value})
    return out


def export_rhubarb_json(track: LipTrack, rig_name: str, rig, extended_shapes: str = "GHX") -> Iterable[str]:
    """``rhubarb-json``: Rhubarb's ``--exportFormat json`` (metadata soundFile/duration, mouthCues), 2 decimals."""
    cues = _rounded_cues(mouth_cues(track, extended_shapes=extended_shapes))
    lines = [f'    {{ "start": {c["start"]}, "end": {c["end"]}, "value": "{c["value"]}" }}' for c in cues]
    yield (
        f'{{\n  "metadata": {{\n    "soundFile": {js_stringify(track.metadata.source)},\n'
        f'    "duration": {to_fixed(track.metadata.duration, 2)}\n  }},\n  "mouthCues": [\n' + ",\n".join(lines) + "\n  ]\n}\n"
    )


def export_rhubarb_tsv(track: LipTrack, rig_name: str, rig, extended_shapes: str = "GHX") -> Iterable[str]:
    """``rhubarb-tsv``: Rhubarb's ``--exportFormat tsv``: ``start<TAB>shape`` per cue, then ``end<TAB>X``
    (``A`` when X is not among the extended shapes: Rhubarb closes with the idle shape)."""
    cues = _rounded_cues(mouth_cues(track, extended_shapes=extended_shapes))
    text = "".join(f'{c["start"]}\t{c["value"]}\n' for c in cues)
    end = cues[-1]["end"] if cues else to_fixed(track.metadata.duration, 2)
    idle = "X" if "X" in extended_shapes else "A"
    yield text + f"{end}\t{idle}\n"


@dataclass(frozen=True)
class Exporter:
    """One output format: its ``--format`` name, the file suffix, a help line and the writer."""

    name: str
    extension: str
    description: str
    export: Callable[..., Iterable[str]]


#: Every exporter by ``--format`` name, in the Node CLI's order.
EXPORTERS = {
    exporter.name: exporter
    for exporter in (
        Exporter("csv", ".csv", "comma-separated: time,<channel>... one row per output frame, 4 decimals", export_csv),
        Exporter("tsv", ".tsv", "tab-separated, the same columns as csv", export_tsv),
        Exporter("json", ".json", "JSON: formatVersion, metadata, channels and frames [[time, w1, ...], ...]", export_json),
        Exporter("jsonl", ".jsonl", 'JSON lines: {"time":...,"<channel>":...} per output frame, 4 decimals', export_jsonl),
        Exporter("rhubarb-json", ".rhubarb.json", "Rhubarb Lip Sync's JSON: mouthCues with shapes A-H and X", export_rhubarb_json),
        Exporter("rhubarb-tsv", ".rhubarb.tsv", "Rhubarb Lip Sync's TSV: start time and shape per cue, X at the end", export_rhubarb_tsv),
        Exporter("three-clip", ".clip.json", "three.js AnimationClip JSON (AnimationClip.parse) driving morphTargetInfluences", export_three_clip),
    )
}
#: Every format name.
FORMAT_NAMES = tuple(EXPORTERS)
