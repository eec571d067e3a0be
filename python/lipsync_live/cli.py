"""``python -m lipsync_live``: ``analyze`` bakes tracks from WAV files with the options and output
formats of the Node ``lipsync analyze`` command (same bytes for the same input); ``live`` sends the
weights over OSC or VMC every frame. Data goes to stdout or files, messages to stderr.

Exit codes: 0 every input done, 1 some inputs failed (the others were still processed), 2 usage error.
"""

from __future__ import annotations

import argparse
import math
import os
import re
import sys
import tempfile
from pathlib import Path
from typing import List, Optional, Tuple

import numpy as np

from . import __version__
from .engine import LipSyncEngine
from .offline import OfflineAnalysis
from .errors import ERROR_PREFIX, LipSyncError
from .formats import EXPORTERS, FORMAT_NAMES
from .jsformat import js_number
from .options import MAX_SAMPLE_RATE, MIN_SAMPLE_RATE, resolve_options
from .presets import DEFAULT_PRESET, PRESET_NAMES, PRESETS
from .rigs import RIG_NAMES, RIGS
from .track import LipTrack, TrackBuilder, TrackMetadata
from .wav import READ_BLOCK_BYTES, WavFormatError, WavReader, raw_reader

EXIT_OK = 0
EXIT_SOME_FAILED = 1
EXIT_USAGE = 2
#: Default output frames per second, in Hz (as the Node CLI).
DEFAULT_FRAME_RATE = 60
#: Highest accepted ``--frame-rate``, in Hz.
MAX_FRAME_RATE = 1000
#: File name suffixes picked up when a folder is scanned (lower case), as the Node CLI's.
AUDIO_EXTENSIONS = (".wav", ".wave", ".mp3", ".ogg", ".oga", ".opus", ".flac")
#: The ``generator`` written into outputs: the same as the Node CLI's, so the bytes match.
GENERATOR = f"lipsync-live {__version__}"
PROGRAM = "python -m lipsync_live"
#: The input name that means standard input.
STDIN_INPUT = "-"
#: How standard input is named in messages (as the Node CLI names it).
STDIN_NAME = "standard input"
#: The ``source`` written into the metadata of a track read from standard input.
STDIN_SOURCE = "stdin"
#: The ``--raw`` sample encodings.
RAW_ENCODINGS = ("s16le", "f32le")
#: Most ``--channels`` accepted (a WAV's 16-bit channel count).
MAX_CHANNELS = 65535
#: The values of ``--vowels``: ``on`` sets the engine option ``vowels`` to True, ``off`` to False.
VOWELS_VALUES = ("on", "off")

_JS_NUMBER = re.compile(r"[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?|0[xX][0-9a-fA-F]+|0[oO][0-7]+|0[bB][01]+")


class UsageError(Exception):
    """A command line that cannot run (exit code 2)."""


class InputError(Exception):
    """An input that cannot be analysed; the message names the problem."""


def js_number_argument(name: str, text: Optional[str]) -> Optional[float]:
    """Parses an option value as JavaScript's ``Number(text)`` would, finite only."""
    if text is None:
        return None
    stripped = text.strip()
    value = math.nan
    if _JS_NUMBER.fullmatch(stripped):
        value = float(int(stripped, 0)) if stripped[:2].lower() in ("0x", "0o", "0b") else float(stripped)
    if stripped == "" or not math.isfinite(value):
        raise UsageError(f'--{name} must be a number (got "{text}")')
    return value


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # argparse's own wording, with our prefix and exit code
        raise UsageError(message)


def _parser() -> argparse.ArgumentParser:
    parser = _Parser(prog=PROGRAM, add_help=False, description=__doc__.split("\n\n")[0])
    parser.add_argument("-h", "--help", action="store_true")
    parser.add_argument("-v", "--version", action="store_true")
    commands = parser.add_subparsers(dest="command", parser_class=_Parser)
    analyze = commands.add_parser("analyze", add_help=False)
    analyze.add_argument("inputs", nargs="*")
    analyze.add_argument("-o", "--output")
    analyze.add_argument("-d", "--out-dir")
    analyze.add_argument("-f", "--format")
    analyze.add_argument("--rig")
    analyze.add_argument("--frame-rate")
    analyze.add_argument("--extended-shapes")
    analyze.add_argument("--causal", action="store_true")
    analyze.add_argument("--raw")
    analyze.add_argument("--sample-rate")
    analyze.add_argument("--channels")
    analyze.add_argument("-q", "--quiet", action="store_true")
    analyze.add_argument("-h", "--help", action="store_true")
    live = commands.add_parser("live", add_help=False)
    live.add_argument("--osc")
    live.add_argument("--vmc", action="store_true")
    live.add_argument("--input")
    live.add_argument("--stdin", action="store_true")
    live.add_argument("--sample-rate")
    live.add_argument("--raw")
    live.add_argument("--channels")
    live.add_argument("--device")
    live.add_argument("--as-fast-as-possible", action="store_true")
    live.add_argument("--rig")
    live.add_argument("--address", default="/lipsync")
    live.add_argument("-h", "--help", action="store_true")
    for sub in (analyze, live):
        sub.add_argument("--preset")
        sub.add_argument("--sensitivity")
        sub.add_argument("--smoothness")
        sub.add_argument("--vocal-tract")
        sub.add_argument("--vowels")
    return parser


_DEFAULT_VOWELS = "on" if resolve_options(preset=DEFAULT_PRESET).vowels else "off"

HELP = f"""Usage: {PROGRAM} analyze INPUT... [options]
       {PROGRAM} live --osc HOST:PORT [--vmc] [--input FILE.wav | --input - [--raw s16le|f32le --sample-rate HZ]] [options]

analyze: bakes lip-sync tracks from WAV files (PCM 8/16/24/32-bit, float 32/64-bit, any channel
count). INPUT is a file or a folder (searched recursively). With one file and no -o/--out-dir the
result goes to standard output; otherwise each input gets a file (beside it, or under --out-dir).
INPUT - reads a WAV stream, or raw PCM with --raw, from standard input, analysed as it arrives:
-f jsonl writes each frame's line as soon as it is known, other formats at the end of the stream.
  -o, --output FILE       write the result of the single input to FILE
  -d, --out-dir DIR       write every result under DIR (folder structure of folder inputs kept)
  -f, --format NAME       {' | '.join(FORMAT_NAMES)} (default json)
      --rig NAME          channel names: {' | '.join(RIG_NAMES)} (default paper)
      --frame-rate HZ     output frames per second, > 0 and <= {MAX_FRAME_RATE} (default {DEFAULT_FRAME_RATE})
      --extended-shapes S Rhubarb formats: which of G H X to use, e.g. "" for A-F only (default GHX)
      --causal            the live engine's frames, as the browser node shows them (late by the
                          analysis window and smoothing); default: aligned with the audio
  -q, --quiet             only error lines on stderr
      --raw ENCODING      INPUT - is headerless PCM: {' | '.join(RAW_ENCODINGS)} (little-endian); default: a WAV stream
      --sample-rate HZ    sample rate of --raw input, {MIN_SAMPLE_RATE} ... {MAX_SAMPLE_RATE} (required with --raw)
      --channels N        interleaved channels of --raw input, averaged to mono (default 1)

live: sends the weights every analysis frame as OSC over UDP.
      --osc HOST:PORT     the receiver (required)
      --vmc               VMC protocol: /VMC/Ext/Blend/Val A I U E O, then /VMC/Ext/Blend/Apply
      --address PREFIX    address prefix of the plain OSC layout (default /lipsync)
      --rig NAME          channels added to the plain OSC layout (default paper)
      --input FILE.wav    read a WAV file instead of the microphone
      --input -           read standard input as it arrives: a WAV stream, or raw PCM with --raw
      --raw ENCODING      --input - is headerless PCM: {' | '.join(RAW_ENCODINGS)} (little-endian)
      --channels N        interleaved channels of --raw input, averaged to mono (default 1)
      --stdin             the same as --input - --raw f32le (mono float32 samples)
      --sample-rate HZ    rate of --raw / --stdin samples, or of the microphone (default 48000)
      --device NAME       microphone device (sounddevice name or index, e.g. pulse)
      --as-fast-as-possible  do not pace a file or stdin in real time

Analysis (both commands; defaults come from the preset)
      --preset NAME       {' | '.join(PRESET_NAMES)} (default {DEFAULT_PRESET})
      --sensitivity D     sensitivity delta, dimensionless, -10 ... 10 ({DEFAULT_PRESET} {PRESETS[DEFAULT_PRESET]["sensitivity"]})
      --smoothness T      smoothing tau per analysis frame, 0 ... 0.999 ({DEFAULT_PRESET} {PRESETS[DEFAULT_PRESET]["smoothing"]})
      --vocal-tract G     vocal-tract factor gamma, 0.5 ... 2, or auto (estimated from the voice; default preset only)
                          ({DEFAULT_PRESET} {PRESETS[DEFAULT_PRESET]["vocalTract"]}; paper presets 1, or 0.8 for male voices)
      --vowels on|off     the five vowel weights a i u e o, which drive the vowel channels of the
                          vrm, oculus and arkit rigs ({DEFAULT_PRESET} {_DEFAULT_VOWELS}; paper presets off); off: those
                          channels follow the rig's fixed mix of the three weights (withoutVowels).
                          The three weights are the same either way

  -h, --help              this text
  -v, --version           the version

Exit codes: 0 every input done, 1 some inputs failed (the others were still processed),
2 usage error (nothing processed).
"""


def engine_options(args) -> dict:
    """Engine options from ``--preset``, ``--sensitivity``, ``--smoothness``, ``--vocal-tract``, ``--vowels``."""
    preset = args.preset if args.preset is not None else DEFAULT_PRESET
    if preset not in PRESET_NAMES:
        raise UsageError(f'--preset must be one of {", ".join(PRESET_NAMES)} (got "{preset}")')
    options = {"preset": preset}
    for flag, key in (("sensitivity", "sensitivity"), ("smoothness", "smoothing"), ("vocal-tract", "vocal_tract")):
        text = getattr(args, flag.replace("-", "_"))
        value = "auto" if flag == "vocal-tract" and text == "auto" else js_number_argument(flag, text)
        if value is not None:
            options[key] = value
    if args.vowels is not None:
        options["vowels"] = _one_of("vowels", args.vowels, VOWELS_VALUES, "on") == "on"
    try:
        resolve_options(**options)
    except LipSyncError as error:
        message = str(error)[len(ERROR_PREFIX) :]
        for key, flag in (("smoothing", "smoothness"), ("vocal_tract", "vocal-tract"), ("sensitivity", "sensitivity")):
            if message.startswith(key):
                message = f"--{flag}" + message[len(key) :]
        raise UsageError(message) from None
    return options


def _one_of(name: str, value: Optional[str], allowed, fallback: str) -> str:
    if value is None:
        return fallback
    if value not in allowed:
        raise UsageError(f'--{name} must be one of {", ".join(allowed)} (got "{value}")')
    return value


def _sniff(head: bytes) -> Optional[str]:
    magic = head[:4]
    if magic in (b"RIFF", b"RIFX", b"RF64"):
        return "wav"
    if magic == b"fLaC":
        return "FLAC"
    if magic == b"OggS":
        return "Ogg"
    if head[:3] == b"ID3" or (len(head) > 1 and head[0] == 0xFF and (head[1] & 0xE0) == 0xE0):
        return "MP3"
    return None


def _describe_os_error(error: OSError) -> str:
    import errno

    known = {
        errno.ENOENT: "file not found (was it moved or deleted?)",
        errno.EACCES: "permission denied",
        errno.EPERM: "permission denied",
        errno.EISDIR: "is a folder, not a file",
        errno.ENOTDIR: "a part of the path is not a folder",
    }
    return known.get(error.errno, f"cannot read ({error.strerror or error})")


def analyze_file(path: str, options: dict, frame_rate: float, causal: bool = False) -> LipTrack:
    """Decodes a WAV file as a stream (bounded memory), runs the engine (aligned with the audio unless
    ``causal``, see :class:`~lipsync_live.offline.OfflineAnalysis`), resamples to ``frame_rate``.

    Raises:
        InputError: for anything wrong with the file.
    """
    try:
        handle = open(path, "rb")
    except OSError as error:
        raise InputError(_describe_os_error(error)) from None
    with handle:
        try:
            head = handle.read(16)
            handle.seek(0)
        except OSError as error:
            raise InputError(_describe_os_error(error)) from None
        kind = _sniff(head)
        if kind is None:
            if not head:
                raise InputError("empty file (0 bytes)")
            printable = all(0x20 <= b < 0x7F or b in (0x09, 0x0A, 0x0D) for b in head)
            what = "it looks like text" if printable else "unknown magic bytes"
            raise InputError(f"not a supported audio file ({what}); expected WAV, MP3, Ogg Vorbis, Opus or FLAC")
        if kind != "wav":
            raise InputError(
                f"{kind} is not decoded by the Python CLI (WAV only): convert it to WAV first, or use the Node `lipsync` command"
            )
        try:
            reader = WavReader(handle, READ_BLOCK_BYTES)
            return analyze_blocks(reader.blocks(), reader.format.sample_rate, options, frame_rate, causal, os.path.basename(path))
        except WavFormatError as error:
            raise InputError(str(error)) from None
        except OSError as error:
            raise InputError(_describe_os_error(error)) from None


def analyze_blocks(
    blocks, sample_rate: int, options: dict, frame_rate: float, causal: bool, source: str, on_output_frames=None, what: str = "file"
) -> LipTrack:
    """Runs the analysis over mono float32 blocks as they come (aligned with the audio unless ``causal``, see
    :class:`~lipsync_live.offline.OfflineAnalysis`) and resamples to ``frame_rate``; shared by files and standard
    input, so both give the same frames for the same samples.

    Args:
        on_output_frames: Receives each run of output frames as soon as it is decided (see
            :class:`~lipsync_live.track.TrackBuilder`); default none.
        what: What the input is called in the no-samples message (``file`` or ``stream``).

    Raises:
        InputError: for a sample rate out of range, a sample that is not finite, or no samples.
        WavFormatError: from the blocks.
    """
    # Half a sample: an analysis frame that ends within rounding of t_k counts for frame k.
    builder = TrackBuilder(frame_rate, 0.5 / sample_rate, on_output_frames)
    if not MIN_SAMPLE_RATE <= sample_rate <= MAX_SAMPLE_RATE:
        raise InputError(f"sample rate {sample_rate} Hz is outside {MIN_SAMPLE_RATE}…{MAX_SAMPLE_RATE} Hz")
    analysis = OfflineAnalysis(sample_rate, causal=causal, **options)
    seen = 0
    for block in blocks:
        bad = np.flatnonzero(~np.isfinite(block))
        if bad.size:
            index = seen + int(bad[0])
            value = float(block[bad[0]])
            shown = "NaN" if math.isnan(value) else ("Infinity" if value > 0 else "-Infinity")
            at = index / sample_rate
            from .jsformat import to_fixed

            raise InputError(f"sample {index} (at {to_fixed(at, 3)} s) is {shown}; audio samples must be finite")
        seen += block.shape[0]
        frames = analysis.push(block)
        builder.add_block(frames.time, frames.weights, frames.vowels)
    if seen == 0:
        raise InputError(f"no audio samples in the {what}")
    frames = analysis.finish()
    builder.add_block(frames.time, frames.weights, frames.vowels)
    resolved = analysis.engine.options
    metadata = TrackMetadata(
        source=source,
        duration=seen / sample_rate,
        sample_rate=sample_rate,
        frame_rate=frame_rate,
        preset=resolved.preset,
        # What the model really uses: the paper's window and bands, or the default model's 16 ms window in samples.
        params=_analysis_params(resolved, analysis.engine.window_samples, sample_rate),
        generator=GENERATOR,
        causal=analysis.causal,
        shift=analysis.delay_seconds,
    )
    return builder.finish(metadata)


def _analysis_params(resolved, window_samples: int, sample_rate: float) -> dict:
    """The metadata's analysis parameters, in the Node command's order."""
    params = {"sensitivity": resolved.sensitivity, "smoothing": resolved.smoothing, "vocalTract": resolved.vocal_tract}
    if resolved.model == "paper":
        params["fftSize"] = resolved.fft_size
    else:
        params["windowSamples"] = window_samples
    params["analysisFrameRate"] = (
        resolved.frame_rate if resolved.frame_rate is not None else sample_rate / resolved.hop_size
    )
    if resolved.model == "paper":
        params["bandEdges"] = list(resolved.band_edges)
    return params


def _without_extension(path: str) -> str:
    root, _ = os.path.splitext(path)
    return root


def plan_jobs(inputs: List[str], output: Optional[str], out_dir: Optional[str], extension: str):
    """Inputs (files and folders) to ``(jobs, failures, usage)``; a job is ``(input, output or None)``."""
    failures: List[str] = []
    found: List[Tuple[str, str, bool]] = []
    for item in inputs:
        if not os.path.exists(item):
            failures.append(f"{ERROR_PREFIX}{item}: file not found (was it moved or deleted?)")
            continue
        if os.path.isdir(item):
            files = sorted(
                str(path) for path in Path(item).rglob("*") if path.is_file() and path.suffix.lower() in AUDIO_EXTENSIONS
            )
            if not files:
                failures.append(f"{ERROR_PREFIX}{item}: no audio files ({' '.join(AUDIO_EXTENSIONS)}) in this folder")
            for file in files:
                found.append((file, _without_extension(os.path.relpath(file, item)), True))
        else:
            found.append((item, _without_extension(os.path.basename(item)), False))
    single = len(inputs) == 1 and len(found) == 1 and not found[0][2]
    # One input named (a file, even a missing one, or a folder holding one file) may go to -o; a missing file is
    # then reported as not found like any other, not as a usage error.
    if output is not None and (len(inputs) > 1 or len(found) > 1):
        return [], failures, "-o/--output takes a single input file; use --out-dir for several"
    jobs = []
    owners = {}
    for file, relative_base, _ in found:
        if output is not None:
            target = output
        elif out_dir is not None:
            target = os.path.join(out_dir, relative_base + extension)
        elif single and not failures:
            target = None
        else:
            target = _without_extension(file) + extension
        if target is not None:
            if target in owners:
                failures.append(f"{ERROR_PREFIX}{file}: its output {target} would overwrite the output of {owners[target]}")
                continue
            owners[target] = file
        jobs.append((file, target))
    return jobs, failures, None


def write_atomically(path: str, chunks) -> None:
    """Writes to a temporary file beside ``path`` and renames it into place once every byte is written."""
    folder = os.path.dirname(path) or "."
    os.makedirs(folder, exist_ok=True)
    descriptor, temporary = tempfile.mkstemp(prefix=f".{os.path.basename(path)}.", suffix=".tmp", dir=folder)
    try:
        with os.fdopen(descriptor, "w", encoding="utf-8", newline="") as handle:
            for chunk in chunks:
                handle.write(chunk)
        os.replace(temporary, path)
    except BaseException:
        try:
            os.unlink(temporary)
        except OSError:
            pass
        raise


def _describe_write_error(error: OSError) -> str:
    import errno

    known = {
        errno.ENOTDIR: "a part of the path is not a folder",
        errno.EACCES: "permission denied",
        errno.EPERM: "permission denied",
        errno.EISDIR: "the output path is a folder",
        errno.ENOSPC: "no space left on the device",
        errno.EROFS: "read-only file system",
        errno.ENOENT: "the folder does not exist",
    }
    return known.get(error.errno, f"error {error.strerror or error}")


def raw_layout(encoding: Optional[str], sample_rate_text: Optional[str], channels_text: Optional[str], stdin: bool):
    """``(encoding, sample_rate, channels)`` from ``--raw``, ``--sample-rate``, ``--channels``, or None for a WAV stream."""
    if encoding is None:
        if sample_rate_text is not None or channels_text is not None:
            raise UsageError("--sample-rate and --channels describe --raw input (a WAV carries its own)")
        return None
    if not stdin:
        raise UsageError("--raw describes standard input: give - as the input")
    encoding = _one_of("raw", encoding, RAW_ENCODINGS, "s16le")
    sample_rate = js_number_argument("sample-rate", sample_rate_text)
    if sample_rate is None:
        raise UsageError("--raw needs --sample-rate HZ (the rate of the samples)")
    if sample_rate != int(sample_rate) or not MIN_SAMPLE_RATE <= sample_rate <= MAX_SAMPLE_RATE:
        raise UsageError(f"--sample-rate must be a whole number of Hz from {MIN_SAMPLE_RATE} to {MAX_SAMPLE_RATE} (got {sample_rate_text})")
    channels = js_number_argument("channels", channels_text)
    channels = 1 if channels is None else channels
    if channels != int(channels) or not 1 <= channels <= MAX_CHANNELS:
        raise UsageError(f"--channels must be a whole number from 1 to {MAX_CHANNELS} (got {channels_text})")
    return encoding, int(sample_rate), int(channels)


def run_stdin(stream_factory, output, raw, options, frame_rate, causal, format_name, rig_name, extended_shapes, stdout, stderr) -> int:
    """``analyze -``: standard input analysed as it arrives. With ``-f jsonl`` and no ``-o`` each run of output
    frames is written and flushed as soon as it is decided (whole lines only, also when the stream fails later);
    every other format, and ``-o``, once the stream has ended."""
    from .formats import JsonlLines

    rig = RIGS[rig_name]
    streamed = format_name == "jsonl" and output is None
    on_output_frames = None
    if streamed:
        lines = JsonlLines(rig)

        def on_output_frames(first, weights, vowels):
            stdout.write("".join(lines.frame_lines(first, frame_rate, weights, vowels)))
            stdout.flush()

    def fail(problem: str) -> int:
        stderr.write(f"{ERROR_PREFIX}{STDIN_NAME}: {problem}\n")
        return EXIT_SOME_FAILED

    reader = None
    try:
        if raw is None:
            reader = WavReader(stream_factory(), READ_BLOCK_BYTES, unknown_length=True)
        else:
            reader = raw_reader(stream_factory(), raw[0], raw[2], raw[1], READ_BLOCK_BYTES)
        track = analyze_blocks(
            reader.blocks(), reader.format.sample_rate, options, frame_rate, causal, STDIN_SOURCE, on_output_frames, "stream"
        )
    except WavFormatError as error:
        message = str(error)
        if message == "empty file (0 bytes)":
            return fail("empty stream (0 bytes)")
        if message.startswith("not a WAV file"):
            message += "; standard input takes a WAV stream, or raw PCM with --raw s16le|f32le --sample-rate HZ"
        return fail(message)
    except InputError as error:
        if reader is not None and reader.bytes_read == 0:
            return fail("empty stream (0 bytes)")
        return fail(str(error))
    except OSError as error:
        return fail(_describe_os_error(error))
    if streamed:
        return EXIT_OK
    chunks = EXPORTERS[format_name].export(track, rig_name, rig, extended_shapes)
    if output is None:
        for chunk in chunks:
            stdout.write(chunk)
        stdout.flush()
        return EXIT_OK
    try:
        write_atomically(output, chunks)
    except OSError as error:
        return fail(f"cannot write {output}: {_describe_write_error(error)}")
    return EXIT_OK


def stdin_stream():
    """Standard input as unbuffered bytes: each ``read`` returns what has arrived, so frames follow the stream."""
    return open(sys.stdin.fileno(), "rb", buffering=0, closefd=False)


def run_analyze(args, stdout, stderr, stdin_stream=stdin_stream) -> int:
    if args.help:
        stdout.write(HELP)
        return EXIT_OK
    if not args.inputs:
        raise UsageError("analyze needs at least one input file or folder")
    if args.output is not None and args.out_dir is not None:
        raise UsageError("use either -o/--output or --out-dir, not both")
    stdin = STDIN_INPUT in args.inputs
    if stdin and len(args.inputs) > 1:
        raise UsageError("- (standard input) must be the only input")
    if stdin and args.out_dir is not None:
        raise UsageError("--out-dir needs named inputs; write standard input's result with -o FILE or to stdout")
    raw = raw_layout(args.raw, args.sample_rate, args.channels, stdin)
    frame_rate = js_number_argument("frame-rate", args.frame_rate)
    frame_rate = DEFAULT_FRAME_RATE if frame_rate is None else frame_rate
    if not (0 < frame_rate <= MAX_FRAME_RATE):
        raise UsageError(f"--frame-rate must be > 0 and ≤ {MAX_FRAME_RATE} frames per second (got {js_number(frame_rate)})")
    options = engine_options(args)
    format_name = _one_of("format", args.format, FORMAT_NAMES, "json")
    rig_name = _one_of("rig", args.rig, RIG_NAMES, "paper")
    extended_shapes = "GHX" if args.extended_shapes is None else args.extended_shapes
    if not re.fullmatch(r"[GHX]*", extended_shapes) or len(set(extended_shapes)) != len(extended_shapes):
        raise UsageError(f'--extended-shapes must be letters from GHX, each at most once (got "{extended_shapes}")')
    exporter = EXPORTERS[format_name]
    if stdin:
        return run_stdin(stdin_stream, args.output, raw, options, frame_rate, args.causal, format_name, rig_name, extended_shapes, stdout, stderr)
    jobs, failures, usage = plan_jobs(args.inputs, args.output, args.out_dir, exporter.extension)
    if usage is not None:
        raise UsageError(usage)
    for failure in failures:
        stderr.write(failure + "\n")
    failed = len(failures)
    for source, target in jobs:
        try:
            track = analyze_file(source, options, frame_rate, causal=args.causal)
        except InputError as error:
            stderr.write(f"{ERROR_PREFIX}{source}: {error}\n")
            failed += 1
            continue
        chunks = exporter.export(track, rig_name, RIGS[rig_name], extended_shapes)
        if target is None:
            for chunk in chunks:
                stdout.write(chunk)
            stdout.flush()
            continue
        try:
            write_atomically(target, chunks)
        except OSError as error:
            stderr.write(f"{ERROR_PREFIX}{source}: cannot write {target}: {_describe_write_error(error)}\n")
            failed += 1
    return EXIT_SOME_FAILED if failed else EXIT_OK


def run_live_command(args, stdout, stderr) -> int:
    from .live import microphone_blocks, run_live, stream_blocks, wav_blocks
    from .osc import OscSender, parse_host_port

    if args.help:
        stdout.write(HELP)
        return EXIT_OK
    if args.osc is None:
        raise UsageError("live needs --osc HOST:PORT")
    if args.input is not None and args.stdin:
        raise UsageError("use either --input FILE or --stdin, not both")
    from_stdin = args.stdin or args.input == STDIN_INPUT
    if args.stdin:
        if args.raw is not None:
            raise UsageError("--stdin reads float32 samples; for other encodings use --input - --raw ENCODING")
        args.raw = "f32le"
        if args.sample_rate is None:
            raise UsageError("--stdin needs --sample-rate HZ")
    raw = raw_layout(args.raw, None if args.raw is None else args.sample_rate, args.channels, from_stdin)
    if args.raw is None and args.sample_rate is not None and args.input is not None:
        raise UsageError("--sample-rate describes --raw input or the microphone (a WAV carries its own)")
    options = engine_options(args)
    rig_name = _one_of("rig", args.rig, RIG_NAMES, "paper")
    if not args.address.startswith("/") or args.address.endswith("/"):
        raise UsageError(f'--address must start with "/" and not end with one (got "{args.address}")')
    sample_rate = js_number_argument("sample-rate", args.sample_rate)
    try:
        host, port = parse_host_port(args.osc)
    except LipSyncError as error:
        raise UsageError(str(error)[len(ERROR_PREFIX) :]) from None
    pace = not args.as_fast_as_possible
    if from_stdin:
        rate, blocks = stream_blocks(stdin_stream(), raw)
        source = STDIN_NAME
    elif args.input is not None:
        rate, blocks = wav_blocks(args.input)
        source = args.input
    else:
        rate = 48000 if sample_rate is None else sample_rate
        blocks, source, pace = microphone_blocks(int(rate), args.device), "the microphone", False
    engine = LipSyncEngine(rate, **options)
    sender = OscSender(host, port)
    mode = "vmc" if args.vmc else "osc"
    stderr.write(f"lipsync-live: sending {mode.upper()} from {source} to {host}:{port} (Ctrl+C stops)\n")
    stderr.flush()
    try:
        sent = run_live(engine, blocks, sender.send, mode=mode, rig=rig_name, prefix=args.address, pace=pace)
    except KeyboardInterrupt:
        sent = sender.packets_sent
    finally:
        sender.close()
    stderr.write(f"lipsync-live: sent {sent} frames\n")
    if getattr(blocks, "overflows", 0):
        stderr.write(f"lipsync-live: the microphone overflowed {blocks.overflows} times (audio was lost)\n")
    return EXIT_OK


def main(argv: Optional[List[str]] = None, stdout=None, stderr=None) -> int:
    """Runs the command line and returns the exit code."""
    stdout = stdout or sys.stdout
    stderr = stderr or sys.stderr
    argv = sys.argv[1:] if argv is None else argv
    try:
        args = _parser().parse_args(argv)
        if args.version:
            stdout.write(f"lipsync-live {__version__}\n")
            return EXIT_OK
        if args.help or args.command is None:
            if args.command is None and not args.help:
                raise UsageError('no command given; expected "analyze" or "live"')
            stdout.write(HELP)
            return EXIT_OK
        if args.command == "analyze":
            return run_analyze(args, stdout, stderr)
        return run_live_command(args, stdout, stderr)
    except UsageError as error:
        stderr.write(f"{ERROR_PREFIX}{error}\nTry '{PROGRAM} --help'.\n")
        return EXIT_USAGE
    except LipSyncError as error:
        stderr.write(f"{error}\n")
        return EXIT_SOME_FAILED
    except BrokenPipeError:
        return EXIT_OK
