import { parseArgs } from 'node:util';
import {
  DEFAULT_PRESET,
  PRESETS,
  PRESET_NAMES,
  resolveOptions,
  type LipSyncOptions,
  type PresetName,
} from '../core/index.js';
import { FORMAT_NAMES, type FormatName } from '../core/formats/index.js';
import { MAX_SAMPLE_RATE, MIN_SAMPLE_RATE } from '../core/index.js';
import { RIG_NAMES, type RigName } from '../core/rigs.js';
import { RAW_ENCODINGS, type RawEncoding, type RawPcmLayout } from './analyze.js';

/** A command line that cannot run; exit code 2. */
export class UsageError extends Error {
  /** @param message - What is wrong with the command line. */
  constructor(message: string) {
    super(message);
    this.name = 'UsageError';
  }
}

/** The parsed `lipsync analyze` command line. */
export interface AnalyzeCommand {
  /** `analyze`. */
  readonly command: 'analyze';
  /** Files and folders, as given. */
  readonly inputs: readonly string[];
  /** `-o`: the output file for a single input; `null` when not given. */
  readonly output: string | null;
  /** `--out-dir`: the folder for outputs; `null` when not given. */
  readonly outDir: string | null;
  /** `--format`; default `json`. */
  readonly format: FormatName;
  /** `--rig`; default `paper`. */
  readonly rig: RigName;
  /** Engine options from `--preset`, `--sensitivity`, `--smoothness`, `--vocal-tract`, `--vowels`. */
  readonly engine: LipSyncOptions;
  /** `--extended-shapes`: Rhubarb's extended shapes to use, a subset of `GHX`; default `GHX`. */
  readonly extendedShapes: string;
  /** `--frame-rate`: output frames per second in Hz; default 60. */
  readonly frameRate: number;
  /** `--causal`: the live engine's frames instead of the offline bake aligned with the audio. */
  readonly causal: boolean;
  /** `--jobs`: threads for a batch (this one and jobs − 1 workers); default the number of cores. */
  readonly jobs: number;
  /** `--machine-readable`: JSON-lines progress on stderr. */
  readonly machineReadable: boolean;
  /** `--quiet`: no progress, only errors. */
  readonly quiet: boolean;
  /** The input is standard input (`-`, the only input). */
  readonly stdin: boolean;
  /** `--raw`, `--sample-rate`, `--channels`: the layout of headerless PCM on standard input; `null` for a WAV stream. */
  readonly raw: RawPcmLayout | null;
}

/** The input name that means standard input. */
export const STDIN_INPUT = '-';
/** Most `--channels` accepted (a WAV's 16-bit channel count). */
export const MAX_CHANNELS = 65535;

/** What the command line asks for. */
export type Command = AnalyzeCommand | { readonly command: 'help' } | { readonly command: 'version' };

/** The values of `--vowels`: `on` sets the engine option `vowels` to true, `off` to false. */
export const VOWELS_VALUES = ['on', 'off'] as const;

/** Default output frames per second, in Hz. */
export const DEFAULT_FRAME_RATE = 60;
/** Highest accepted `--frame-rate`, in Hz. */
export const MAX_FRAME_RATE = 1000;

/** The `--help` text. */
export function helpText(defaultJobs: number): string {
  const defaults = PRESETS[DEFAULT_PRESET];
  const defaultVowels = resolveOptions({ preset: DEFAULT_PRESET }).vowels ? 'on' : 'off';
  return `Usage: lipsync analyze INPUT... [options]
       lipsync analyze - [--raw s16le|f32le --sample-rate HZ [--channels N]] [options]

Bakes lip-sync tracks from audio files. INPUT is a file or a folder (searched recursively for
.wav .wave .mp3 .ogg .oga .opus .flac). With one file and no -o/--out-dir the result goes to
standard output; otherwise each input gets a file (beside the input, or under --out-dir).
INPUT - reads a WAV stream, or raw PCM with --raw, from standard input, analysed as it arrives:
-f jsonl writes each frame's line as soon as it is known, other formats at the end of the stream.

Output
  -o, --output FILE       write the result of the single input to FILE
  -d, --out-dir DIR       write every result under DIR (folder structure of folder inputs kept)
  -f, --format NAME       ${FORMAT_NAMES.join(' | ')} (default json)
      --rig NAME          channel names: ${RIG_NAMES.join(' | ')} (default paper)
      --frame-rate HZ     output frames per second, > 0 and ≤ ${MAX_FRAME_RATE} (default ${DEFAULT_FRAME_RATE})
      --extended-shapes S Rhubarb formats: which of G H X to use, e.g. "" for A–F only (default GHX)
      --causal            the live engine's frames, as the browser node shows them (late by the
                          analysis window and smoothing); default: aligned with the audio

Standard input (INPUT -)
      --raw ENCODING      headerless PCM: ${RAW_ENCODINGS.join(' | ')} (little-endian); default: a WAV stream
      --sample-rate HZ    sample rate of --raw input, ${MIN_SAMPLE_RATE} … ${MAX_SAMPLE_RATE} (required with --raw)
      --channels N        interleaved channels of --raw input, averaged to mono (default 1)

Analysis (defaults come from the preset)
      --preset NAME       ${PRESET_NAMES.join(' | ')} (default ${DEFAULT_PRESET})
      --sensitivity D     sensitivity δ, dimensionless, −10 … 10 (${DEFAULT_PRESET} ${defaults.sensitivity})
      --smoothness T      smoothing τ per analysis frame, 0 … 0.999 (${DEFAULT_PRESET} ${defaults.smoothing})
      --vocal-tract G     vocal-tract factor γ, 0.5 … 2, or auto (estimated from the voice; default preset only)
                          (${DEFAULT_PRESET} ${defaults.vocalTract}; paper presets 1, or 0.8 for male voices)
      --vowels on|off     the five vowel weights a i u e o, which drive the vowel channels of the
                          vrm, oculus and arkit rigs (${DEFAULT_PRESET} ${defaultVowels}; paper presets off); off: those
                          channels follow the rig's fixed mix of the three weights (withoutVowels).
                          The three weights are the same either way

Batch
  -j, --jobs N            threads, ≥ 1: this one and N − 1 workers (default ${defaultJobs}, the number of cores)
      --machine-readable  JSON-lines progress and results on stderr
  -q, --quiet             no progress, only error lines
  -h, --help              this text
  -v, --version           the version

Exit codes: 0 every input done, 1 some inputs failed (the others were still processed),
2 usage error (nothing processed).
`;
}

function number(name: string, text: string | undefined): number | undefined {
  if (text === undefined) return undefined;
  const value = Number(text);
  if (text.trim() === '' || !Number.isFinite(value)) throw new UsageError(`--${name} must be a number (got "${text}")`);
  return value;
}

function oneOf<T extends string>(name: string, value: string | undefined, allowed: readonly T[], fallback: T): T {
  if (value === undefined) return fallback;
  if (!(allowed as readonly string[]).includes(value)) {
    throw new UsageError(`--${name} must be one of ${allowed.join(', ')} (got "${value}")`);
  }
  return value as T;
}

/**
 * Parses the arguments after `node main.js`.
 *
 * @param argv - The arguments, e.g. `['analyze', 'a.wav', '-f', 'csv']`.
 * @param defaultJobs - The `--jobs` default (number of cores).
 * @throws {@link UsageError} for anything that cannot run.
 */
export function parseCommandLine(argv: readonly string[], defaultJobs: number): Command {
  let parsed;
  try {
    parsed = parseArgs({
      args: [...argv],
      allowPositionals: true,
      strict: true,
      options: {
        output: { type: 'string', short: 'o' },
        'out-dir': { type: 'string', short: 'd' },
        format: { type: 'string', short: 'f' },
        rig: { type: 'string' },
        'frame-rate': { type: 'string' },
        'extended-shapes': { type: 'string' },
        raw: { type: 'string' },
        'sample-rate': { type: 'string' },
        channels: { type: 'string' },
        causal: { type: 'boolean' },
        preset: { type: 'string' },
        sensitivity: { type: 'string' },
        smoothness: { type: 'string' },
        'vocal-tract': { type: 'string' },
        vowels: { type: 'string' },
        jobs: { type: 'string', short: 'j' },
        'machine-readable': { type: 'boolean' },
        quiet: { type: 'boolean', short: 'q' },
        help: { type: 'boolean', short: 'h' },
        version: { type: 'boolean', short: 'v' },
      },
    });
  } catch (error) {
    throw new UsageError((error as Error).message.split('\n')[0] as string);
  }
  const { values, positionals } = parsed;
  if (values.help) return { command: 'help' };
  if (values.version) return { command: 'version' };
  const [command, ...inputs] = positionals;
  if (command === undefined) throw new UsageError('no command given; expected "analyze"');
  if (command !== 'analyze') throw new UsageError(`unknown command "${command}"; expected "analyze"`);
  if (inputs.length === 0) throw new UsageError('analyze needs at least one input file or folder');
  if (values.output !== undefined && values['out-dir'] !== undefined) {
    throw new UsageError('use either -o/--output or --out-dir, not both');
  }
  const stdin = inputs.includes(STDIN_INPUT);
  if (stdin && inputs.length > 1) throw new UsageError('- (standard input) must be the only input');
  if (stdin && values['out-dir'] !== undefined) {
    throw new UsageError("--out-dir needs named inputs; write standard input's result with -o FILE or to stdout");
  }
  const raw = rawLayout(values.raw, values['sample-rate'], values.channels, stdin);
  const frameRate = number('frame-rate', values['frame-rate']) ?? DEFAULT_FRAME_RATE;
  if (!(frameRate > 0 && frameRate <= MAX_FRAME_RATE)) {
    throw new UsageError(`--frame-rate must be > 0 and ≤ ${MAX_FRAME_RATE} frames per second (got ${frameRate})`);
  }
  const extendedShapes = values['extended-shapes'] ?? 'GHX';
  if (!/^[GHX]*$/.test(extendedShapes) || new Set(extendedShapes).size !== extendedShapes.length) {
    throw new UsageError(`--extended-shapes must be letters from GHX, each at most once (got "${extendedShapes}")`);
  }
  const jobs = number('jobs', values.jobs) ?? defaultJobs;
  if (!Number.isInteger(jobs) || jobs < 1)
    throw new UsageError(`--jobs must be a whole number ≥ 1 (got ${values.jobs})`);
  const engine: LipSyncOptions = {};
  engine.preset = oneOf<PresetName>('preset', values.preset, PRESET_NAMES, DEFAULT_PRESET);
  const sensitivity = number('sensitivity', values.sensitivity);
  const smoothing = number('smoothness', values.smoothness);
  const vocalTract =
    values['vocal-tract'] === 'auto' ? ('auto' as const) : number('vocal-tract', values['vocal-tract']);
  if (sensitivity !== undefined) engine.sensitivity = sensitivity;
  if (smoothing !== undefined) engine.smoothing = smoothing;
  if (vocalTract !== undefined) engine.vocalTract = vocalTract;
  if (values.vowels !== undefined) engine.vowels = oneOf('vowels', values.vowels, VOWELS_VALUES, 'on') === 'on';
  try {
    resolveOptions(engine);
  } catch (error) {
    const flag: Record<string, string> = {
      smoothing: 'smoothness',
      vocalTract: 'vocal-tract',
      sensitivity: 'sensitivity',
    };
    const message = (error as Error).message.replace(/^lipsync-live: /, '');
    throw new UsageError(message.replace(/^(\w+)/, (name) => (flag[name] ? `--${flag[name]}` : name)));
  }
  return {
    command: 'analyze',
    inputs,
    output: values.output ?? null,
    outDir: values['out-dir'] ?? null,
    format: oneOf<FormatName>('format', values.format, FORMAT_NAMES, 'json'),
    rig: oneOf<RigName>('rig', values.rig, RIG_NAMES, 'paper'),
    engine,
    frameRate,
    causal: values.causal === true,
    extendedShapes,
    jobs,
    machineReadable: values['machine-readable'] === true,
    quiet: values.quiet === true,
    stdin,
    raw,
  };
}

function rawLayout(
  encoding: string | undefined,
  sampleRateText: string | undefined,
  channelsText: string | undefined,
  stdin: boolean,
): RawPcmLayout | null {
  if (encoding === undefined) {
    if (sampleRateText !== undefined || channelsText !== undefined) {
      throw new UsageError('--sample-rate and --channels describe --raw input (a WAV carries its own)');
    }
    return null;
  }
  if (!stdin) throw new UsageError('--raw describes standard input: give - as the input');
  const rawEncoding = oneOf<RawEncoding>('raw', encoding, RAW_ENCODINGS, 's16le');
  const sampleRate = number('sample-rate', sampleRateText);
  if (sampleRate === undefined) throw new UsageError('--raw needs --sample-rate HZ (the rate of the samples)');
  if (!Number.isInteger(sampleRate) || sampleRate < MIN_SAMPLE_RATE || sampleRate > MAX_SAMPLE_RATE) {
    throw new UsageError(
      `--sample-rate must be a whole number of Hz from ${MIN_SAMPLE_RATE} to ${MAX_SAMPLE_RATE} (got ${sampleRateText})`,
    );
  }
  const channels = number('channels', channelsText) ?? 1;
  if (!Number.isInteger(channels) || channels < 1 || channels > MAX_CHANNELS) {
    throw new UsageError(`--channels must be a whole number from 1 to ${MAX_CHANNELS} (got ${channelsText})`);
  }
  return { encoding: rawEncoding, sampleRate, channels };
}
