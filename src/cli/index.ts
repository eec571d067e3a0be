/**
 * The Node side of the offline bake, for programs that want what the `lipsync` command does without
 * spawning it: decode a file (WAV streamed, MP3/Ogg Vorbis/Opus/FLAC through WebAssembly decoders),
 * analyse it into a track, and write it atomically in any format; or analyse audio that arrives as a byte stream
 * (`analyzeStream`: a WAV stream or raw PCM, each output frame handed over as soon as it is decided).
 *
 * @example
 * ```ts
 * import { analyzeFile } from 'lipsync-live/cli';
 * import { EXPORTERS } from 'lipsync-live/formats';
 * import { RIGS } from 'lipsync-live';
 * const { track } = await analyzeFile('line.wav', { engine: { preset: 'paper' }, frameRate: 30, generator: 'my-tool 1.0' });
 * const text = [...EXPORTERS.csv.export(track, { rigName: 'paper', rig: RIGS.paper })].join('');
 * ```
 *
 * @packageDocumentation
 */
export {
  analyzeFile,
  analyzeStream,
  RAW_ENCODINGS,
  STDIN_SOURCE,
  type AnalyzeSettings,
  type AnalyzedFile,
  type RawEncoding,
  type RawPcmLayout,
} from './analyze.js';
export {
  decodeFile,
  sniffFormat,
  describeFsError,
  InputError,
  AUDIO_EXTENSIONS,
  READ_BLOCK_BYTES,
  type AudioFormat,
  type AudioSink,
  type ByteProgress,
  type DecodeResult,
} from './decode.js';
export {
  WavParser,
  decodeWavBuffer,
  WavFormatError,
  parseFmtChunk,
  MAX_FMT_CHUNK_BYTES,
  type WavFormat,
  type WavEncoding,
  type SampleSink,
} from './wav-parser.js';
export {
  runJob,
  writeTrack,
  writeAtomically,
  describeWriteError,
  type Job,
  type JobResult,
  type JobSettings,
} from './job.js';
export { runStdin, STDIN_NAME } from './stdin.js';
export {
  parseCommandLine,
  helpText,
  UsageError,
  DEFAULT_FRAME_RATE,
  MAX_FRAME_RATE,
  MAX_CHANNELS,
  STDIN_INPUT,
  type Command,
  type AnalyzeCommand,
} from './args.js';
