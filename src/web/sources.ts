// The source helpers (microphone, media element, MediaStream, AudioBuffer, URL, any node, an application's
// AnalyserNode), one after the other. Over 400 lines because each carries its own browser behaviour (capture vs
// element taps, CORS, track endings, device errors) beside its wiring; they share only the playback helpers at the top,
// and splitting them into seven files would scatter that shared part.
import { LipSyncError } from '../core/errors.js';
import { LipSyncWebError, microphoneError } from './errors.js';
import type { AttachedSource, LipSyncNode } from './lipsync-node.js';

/**
 * Default visual lead for playback sources, in milliseconds: what is heard is delayed by this
 * much so that the mouth moves slightly ahead of the sound.
 *
 * Why 50 ms: audiences notice video lagging audio from about 45 ms but accept video leading
 * audio up to about 200 ms, and in people the face moves before the voice. The mouth on
 * screen trails the audio by the analysis (the onset latency of `npm run bench:web`), the wait
 * for the next animation frame (up to 17 ms at 60 Hz) and the display pipeline (one or two
 * frames), partly offset by the audio output latency (10 to 40 ms in current browsers).
 * Delaying the sound by 50 ms turns a lag near the 45 ms threshold into a small lead, far
 * inside the tolerated 200 ms, and adds little to a conversation's delay.
 */
export const DEFAULT_VISUAL_LEAD_MS = 50;

/** Longest visual lead accepted, in milliseconds. */
export const MAX_VISUAL_LEAD_MS = 1000;

/** A source connected into a {@link LipSyncNode} by one of the helpers. */
export interface LipSyncSource {
  /** What the source is. */
  readonly kind: 'microphone' | 'media-element' | 'media-stream' | 'buffer' | 'node' | 'pcm-stream';
  /** The node that feeds the lip-sync input. */
  readonly output: AudioNode;
  /** Disconnects the source from the node and from the speakers; stops what the helper opened. Safe to call twice. */
  dispose(): void;
}

/** A source that is also heard, through a delay that gives the mouth its lead. */
export interface PlaybackSource extends LipSyncSource {
  /** The DelayNode on the heard path (the analysis path is not delayed), or null when not played out. */
  readonly leadNode: DelayNode | null;
  /** Visual lead in milliseconds, 0 … 1000; setting it changes the delay of what is heard. */
  leadMs: number;
  /** The GainNode after the delay on the heard path, or null when not played out. */
  readonly volumeNode: GainNode | null;
  /**
   * Linear gain of what is heard, 0 … 10 (1 = unchanged). Only the heard path: set it to 0
   * to silence playback while the mouth keeps moving, in every browser.
   */
  volume: number;
}

/** Options of playback sources. */
export interface PlaybackOptions {
  /** Delay of the heard sound in ms so the mouth leads, 0 … 1000; default {@link DEFAULT_VISUAL_LEAD_MS}. */
  leadMs?: number;
  /** Send the sound to `destination` (through the lead delay); default true (false for `connectMediaStream`). */
  output?: boolean;
  /** Where the heard sound goes; default `context.destination`. */
  destination?: AudioNode;
  /** Linear gain of the heard sound, 0 … 10; default 1. The analysis is not affected. */
  volume?: number;
}

/** Largest heard-path gain accepted (linear). */
const MAX_VOLUME = 10;

function assertVolume(volume: number): number {
  if (typeof volume !== 'number' || !(volume >= 0 && volume <= MAX_VOLUME)) {
    throw new LipSyncError(`volume must be a linear gain in [0, ${MAX_VOLUME}] (got ${String(volume)})`);
  }
  return volume;
}

function assertLead(leadMs: number): number {
  if (typeof leadMs !== 'number' || !(leadMs >= 0 && leadMs <= MAX_VISUAL_LEAD_MS)) {
    throw new LipSyncError(
      `leadMs must be a number of milliseconds in [0, ${MAX_VISUAL_LEAD_MS}] (got ${String(leadMs)})`,
    );
  }
  return leadMs;
}

/** @internal The node's context as a realtime AudioContext, or a `not-supported` error naming `what`. */
export function assertRealtime(node: LipSyncNode, what: string): AudioContext {
  const context = node.context as AudioContext;
  if (typeof context.createMediaStreamSource !== 'function') {
    throw new LipSyncWebError(`${what} needs a realtime AudioContext, not an OfflineAudioContext`, 'not-supported');
  }
  return context;
}

/**
 * @internal Wires `tap` into the node and, when asked, through a DelayNode to the speakers; registers
 * the source with the node. Returns the playback parts and a teardown.
 */
export function wirePlayback(
  node: LipSyncNode,
  tap: AudioNode,
  heard: AudioNode | null,
  options: PlaybackOptions,
  defaultOutput: boolean,
): { leadNode: DelayNode | null; volumeNode: GainNode | null; disconnect: () => void } {
  const leadMs = assertLead(options.leadMs ?? DEFAULT_VISUAL_LEAD_MS);
  const volume = assertVolume(options.volume ?? 1);
  tap.connect(node.input);
  let leadNode: DelayNode | null = null;
  let volumeNode: GainNode | null = null;
  if ((options.output ?? defaultOutput) && heard) {
    leadNode = node.context.createDelay(MAX_VISUAL_LEAD_MS / 1000);
    leadNode.delayTime.value = leadMs / 1000;
    volumeNode = node.context.createGain();
    volumeNode.gain.value = volume;
    heard
      .connect(leadNode)
      .connect(volumeNode)
      .connect(options.destination ?? node.context.destination);
  }
  const lead = leadNode;
  const gain = volumeNode;
  return {
    leadNode,
    volumeNode,
    disconnect: () => {
      try {
        tap.disconnect(node.input);
      } catch {
        // Already disconnected: nothing to undo.
      }
      if (lead && gain && heard) {
        heard.disconnect(lead);
        lead.disconnect();
        gain.disconnect();
      }
    },
  };
}

/** @internal Adds live `leadMs` and `volume` properties that retune the heard path. */
export function withPlaybackControls<T extends object>(
  target: T,
  leadNode: DelayNode | null,
  volumeNode: GainNode | null,
  options: PlaybackOptions,
): T & { leadMs: number; volume: number; volumeNode: GainNode | null } {
  let lead = options.leadMs ?? DEFAULT_VISUAL_LEAD_MS;
  let volume = options.volume ?? 1;
  Object.defineProperty(target, 'volumeNode', { enumerable: true, value: volumeNode });
  Object.defineProperty(target, 'leadMs', {
    enumerable: true,
    get: () => lead,
    set: (value: number) => {
      lead = assertLead(value);
      leadNode?.delayTime.setValueAtTime(lead / 1000, leadNode.context.currentTime);
    },
  });
  Object.defineProperty(target, 'volume', {
    enumerable: true,
    get: () => volume,
    set: (value: number) => {
      volume = assertVolume(value);
      volumeNode?.gain.setValueAtTime(volume, volumeNode.context.currentTime);
    },
  });
  return target as T & { leadMs: number; volume: number; volumeNode: GainNode | null };
}

function trackEnded(track: MediaStreamTrack, kind: string): LipSyncWebError | null {
  return track.readyState === 'ended' ? endedError(kind) : null;
}

function endedError(kind: string): LipSyncWebError {
  return new LipSyncWebError(
    `the ${kind} track ended (device unplugged, permission revoked, remote peer left or track stopped); connect a source again`,
    'track-ended',
  );
}

/** Options of {@link connectMicrophone}. */
export interface MicrophoneOptions {
  /** The `deviceId` of the input to open (from {@link listMicrophones}); default: the system's default input. */
  deviceId?: string;
  /** Browser echo cancellation; default false (it distorts the spectrum the rules read). */
  echoCancellation?: boolean;
  /** Browser noise suppression; default false. */
  noiseSuppression?: boolean;
  /** Browser automatic gain control; default false (it pumps the level between words). */
  autoGainControl?: boolean;
  /** Further audio constraints, merged last (e.g. `{ channelCount: 1 }`). */
  constraints?: MediaTrackConstraints;
}

/** The microphone source returned by {@link connectMicrophone}. */
export interface MicrophoneSource extends LipSyncSource {
  readonly kind: 'microphone';
  /** The stream opened; its tracks are stopped on dispose. */
  readonly stream: MediaStream;
  /** The audio track in use. */
  readonly track: MediaStreamTrack;
}

/**
 * Opens the microphone and connects it to the node, never to the speakers. Echo
 * cancellation, noise suppression and automatic gain are off unless asked for. The node's
 * context must be a realtime AudioContext; if it is suspended, resume it on a user gesture.
 *
 * @param node - The lip-sync node.
 * @param options - Device choice and processing; default `{}`.
 * @throws {@link LipSyncWebError} `insecure-context`, `permission-denied`, `no-input-device`, `device-in-use` or `not-supported`.
 */
export async function connectMicrophone(node: LipSyncNode, options: MicrophoneOptions = {}): Promise<MicrophoneSource> {
  const context = assertRealtime(node, 'the microphone');
  if ((globalThis as { isSecureContext?: boolean }).isSecureContext === false) {
    throw new LipSyncWebError(
      'the microphone needs a secure context: serve the page over https (or from localhost)',
      'insecure-context',
    );
  }
  const media = (globalThis as { navigator?: Navigator }).navigator?.mediaDevices;
  if (!media || typeof media.getUserMedia !== 'function') {
    throw new LipSyncWebError('this browser has no navigator.mediaDevices.getUserMedia', 'not-supported');
  }
  const audio: MediaTrackConstraints = {
    echoCancellation: options.echoCancellation ?? false,
    noiseSuppression: options.noiseSuppression ?? false,
    autoGainControl: options.autoGainControl ?? false,
    ...(options.deviceId !== undefined ? { deviceId: { exact: options.deviceId } } : {}),
    ...options.constraints,
  };
  let stream: MediaStream;
  try {
    stream = await media.getUserMedia({ audio, video: false });
  } catch (error) {
    throw microphoneError(error);
  }
  const track = stream.getAudioTracks()[0];
  if (!track) {
    throw new LipSyncWebError('the microphone stream has no audio track', 'no-input-device');
  }
  return connectStreamInternal(node, context, stream, track, 'microphone', true, { output: false }) as MicrophoneSource;
}

/** One audio input device. */
export interface MicrophoneInfo {
  /** Pass to {@link connectMicrophone} as `deviceId`. */
  deviceId: string;
  /** Name of the device; empty until the user has granted microphone access once. */
  label: string;
  /** Devices of one physical unit share a group id. */
  groupId: string;
}

/**
 * Lists the audio inputs. Browsers hide labels (and may list one generic entry) until
 * microphone permission has been granted, so call it again after {@link connectMicrophone}.
 *
 * @throws {@link LipSyncWebError} `insecure-context` or `not-supported`.
 */
export async function listMicrophones(): Promise<MicrophoneInfo[]> {
  if ((globalThis as { isSecureContext?: boolean }).isSecureContext === false) {
    throw new LipSyncWebError('listing microphones needs a secure context (https or localhost)', 'insecure-context');
  }
  const media = (globalThis as { navigator?: Navigator }).navigator?.mediaDevices;
  if (!media || typeof media.enumerateDevices !== 'function') {
    throw new LipSyncWebError('this browser cannot list media devices', 'not-supported');
  }
  const devices = await media.enumerateDevices();
  return devices
    .filter((device) => device.kind === 'audioinput')
    .map((device) => ({ deviceId: device.deviceId, label: device.label, groupId: device.groupId }));
}

/** The source returned by {@link connectMediaStream}. */
export interface MediaStreamSource extends PlaybackSource {
  readonly kind: 'media-stream';
  /** The analysed stream. */
  readonly stream: MediaStream;
  /** The analysed audio track. */
  readonly track: MediaStreamTrack;
}

function connectStreamInternal(
  node: LipSyncNode,
  context: AudioContext,
  stream: MediaStream,
  track: MediaStreamTrack,
  kind: 'microphone' | 'media-stream',
  ownsStream: boolean,
  options: PlaybackOptions,
): MediaStreamSource | MicrophoneSource {
  const single = stream.getAudioTracks().length === 1 ? stream : new MediaStream([track]);
  const sourceNode = context.createMediaStreamSource(single);
  // The microphone is never heard: only playback streams may reach the speakers.
  const heard = kind === 'microphone' ? null : sourceNode;
  const { leadNode, volumeNode, disconnect } = wirePlayback(node, sourceNode, heard, options, false);
  let disposed = false;
  const label = kind === 'microphone' ? 'microphone' : 'media stream';
  const onEnded = () => node.sourceEnded(attached, endedError(label));
  const dispose = () => {
    if (disposed) return;
    disposed = true;
    track.removeEventListener('ended', onEnded);
    disconnect();
    sourceNode.disconnect();
    if (ownsStream) for (const owned of stream.getTracks()) owned.stop();
    forget();
  };
  const attached: AttachedSource = {
    kind: label,
    // A live microphone always carries some noise; exact zeros mean it is muted somewhere upstream.
    describeSilence: () =>
      kind === 'microphone'
        ? 'the microphone delivers exact zeros: it is muted (system settings, a hardware switch) or the device is not sending'
        : null,
    checkEnded: () => trackEnded(track, label),
    dispose,
  };
  track.addEventListener('ended', onEnded);
  const forget = node.attachSource(attached);
  const source = withPlaybackControls(
    { kind, output: sourceNode, stream, track, leadNode, dispose },
    leadNode,
    volumeNode,
    options,
  );
  return source as MediaStreamSource;
}

/**
 * Connects a MediaStream or a single track (a WebRTC remote track, a screen-share audio
 * track, a TTS stream) to the node. It is not played unless `output` is true, because a
 * remote stream is usually already heard through an `<audio>` element.
 *
 * Chrome delivers silence to Web Audio from a remote WebRTC stream that is not also attached
 * to a media element: keep an `<audio muted>` element with `srcObject = stream`.
 *
 * @param node - The lip-sync node.
 * @param input - A MediaStream (its first audio track is used) or a MediaStreamTrack of kind audio.
 * @param options - Playback; default `{ output: false }`.
 * @throws {@link LipSyncWebError} `not-supported` without an audio track or a realtime context.
 */
export function connectMediaStream(
  node: LipSyncNode,
  input: MediaStream | MediaStreamTrack,
  options: PlaybackOptions = {},
): MediaStreamSource {
  const context = assertRealtime(node, 'a MediaStream');
  const isTrack = typeof MediaStreamTrack === 'function' && input instanceof MediaStreamTrack;
  const track = isTrack ? (input as MediaStreamTrack) : (input as MediaStream).getAudioTracks()[0];
  if (!track || track.kind !== 'audio') {
    throw new LipSyncWebError('the MediaStream has no audio track', 'not-supported');
  }
  const stream = isTrack ? new MediaStream([track]) : (input as MediaStream);
  if (track.readyState === 'ended') throw endedError('media stream');
  return connectStreamInternal(node, context, stream, track, 'media-stream', false, options) as MediaStreamSource;
}

const elementSources = new WeakMap<
  HTMLMediaElement,
  { context: BaseAudioContext; node: MediaElementAudioSourceNode }
>();

/** The source returned by {@link connectMediaElement}. */
export interface MediaElementSource extends PlaybackSource {
  readonly kind: 'media-element';
  /** The element. */
  readonly element: HTMLMediaElement;
  /**
   * Where the analysis taps the element: `capture` (element.captureStream(), before the
   * element's volume and muted, so a muted element still animates) or `element`
   * (the MediaElementAudioSourceNode, after them: where captureStream is missing, e.g. Safari).
   */
  readonly tap: 'capture' | 'element';
}

function crossOriginWithoutCors(element: HTMLMediaElement): boolean {
  const src = element.currentSrc || element.src;
  if (!src || element.crossOrigin) return false;
  try {
    const url = new URL(src, location.href);
    return url.protocol !== 'blob:' && url.protocol !== 'data:' && url.origin !== location.origin;
  } catch {
    return false;
  }
}

/**
 * Connects an `<audio>` or `<video>` element. What is heard goes through the context
 * (delayed by the visual lead); what is analysed is tapped before the element's volume, so
 * a muted element or volume 0 still animates where `captureStream()` exists (Chrome, Firefox).
 *
 * Cross-origin media: without CORS the browser hands Web Audio only silence. Serve the file
 * with `Access-Control-Allow-Origin` and set `element.crossOrigin = 'anonymous'` before `src`;
 * the node reports `silent-input` when it sees a playing element give exact zeros.
 *
 * Web Audio cannot undo `createMediaElementSource`: after dispose the element stays routed
 * through the context, straight to `destination`.
 *
 * @param node - The lip-sync node.
 * @param element - The media element.
 * @param options - Lead and output; default `{ leadMs: 50, output: true }`.
 * @throws {@link LipSyncWebError} `not-supported` in an OfflineAudioContext, or when the element belongs to another context.
 */
export function connectMediaElement(
  node: LipSyncNode,
  element: HTMLMediaElement,
  options: PlaybackOptions = {},
): MediaElementSource {
  const context = assertRealtime(node, 'a media element');
  let routed = elementSources.get(element);
  if (routed && routed.context !== context) {
    throw new LipSyncWebError('this media element is already routed through another AudioContext', 'not-supported');
  }
  if (!routed) {
    routed = { context, node: context.createMediaElementSource(element) };
    elementSources.set(element, routed);
  }
  const elementNode = routed.node;
  try {
    elementNode.disconnect(context.destination);
  } catch {
    // Not connected straight to the speakers (first use).
  }
  const capture = (element as HTMLMediaElement & { captureStream?: () => MediaStream }).captureStream;
  let captured: MediaStream | null = null;
  if (typeof capture === 'function' && !crossOriginWithoutCors(element)) {
    try {
      captured = capture.call(element);
    } catch {
      captured = null;
    }
  }
  const tapInput = context.createGain();
  let streamNode: MediaStreamAudioSourceNode | null = null;
  const attachCaptured = () => {
    if (!captured || captured.getAudioTracks().length === 0) return;
    streamNode?.disconnect();
    streamNode = context.createMediaStreamSource(captured);
    streamNode.connect(tapInput);
  };
  if (captured) {
    attachCaptured();
    captured.addEventListener('addtrack', attachCaptured);
  } else {
    elementNode.connect(tapInput);
  }
  const { leadNode, volumeNode, disconnect } = wirePlayback(node, tapInput, elementNode, options, true);
  // Unheard (`output: false`), the element must still be pulled by the graph: Chromium does not advance an element
  // whose MediaElementAudioSourceNode reaches no destination (currentTime stays 0, the captured stream silent).
  let pull: GainNode | null = null;
  if (!(options.output ?? true)) {
    pull = context.createGain();
    pull.gain.value = 0;
    elementNode.connect(pull).connect(context.destination);
  }
  let disposed = false;
  const dispose = () => {
    if (disposed) return;
    disposed = true;
    disconnect();
    if (pull) {
      elementNode.disconnect(pull);
      pull.disconnect();
    }
    captured?.removeEventListener('addtrack', attachCaptured);
    streamNode?.disconnect();
    for (const track of captured?.getTracks() ?? []) track.stop();
    if (!captured) elementNode.disconnect(tapInput);
    if (options.output ?? true) elementNode.connect(context.destination);
    forget();
  };
  const attached: AttachedSource = {
    kind: 'media element',
    describeSilence: () => {
      if (element.paused || element.ended || element.readyState < 2) return null;
      if (crossOriginWithoutCors(element) || !captured) {
        return crossOriginWithoutCors(element)
          ? `the media element plays cross-origin audio (${element.currentSrc}) without CORS, so the browser gives Web Audio only silence: serve it with Access-Control-Allow-Origin and set element.crossOrigin = 'anonymous' before src`
          : 'the media element is playing but its audio reaches Web Audio as exact zeros: it is muted or at volume 0 (this browser taps after the volume), or cross-origin without CORS';
      }
      return 'the media element is playing but its audio is exact zeros (a silent track?)';
    },
    checkEnded: () => null,
    dispose,
  };
  const forget = node.attachSource(attached);
  const source = withPlaybackControls(
    { kind: 'media-element', output: tapInput, element, tap: captured ? 'capture' : 'element', leadNode, dispose },
    leadNode,
    volumeNode,
    options,
  );
  return source as MediaElementSource;
}

/** Options of {@link playAudioBuffer} and {@link playUrl}. */
export interface BufferPlaybackOptions extends PlaybackOptions {
  /** Start time on the context clock in seconds; default now. */
  when?: number;
  /** Offset into the buffer in seconds; default 0. */
  offset?: number;
  /** Loop the buffer; default false. */
  loop?: boolean;
}

/** The source returned by {@link playAudioBuffer}. */
export interface BufferSource extends PlaybackSource {
  readonly kind: 'buffer';
  /** The AudioBufferSourceNode playing. */
  readonly player: AudioBufferSourceNode;
  /** Resolves when playback ends (the end of the buffer, `stop()` or dispose). */
  readonly ended: Promise<void>;
  /** Stops playback now. */
  stop(): void;
}

/**
 * Plays an AudioBuffer to the speakers (delayed by the visual lead) and into the node.
 * Works in an OfflineAudioContext too.
 *
 * @param node - The lip-sync node.
 * @param buffer - The audio.
 * @param options - Start, loop, lead, output; default: now, once, 50 ms lead, heard.
 */
export function playAudioBuffer(
  node: LipSyncNode,
  buffer: AudioBuffer,
  options: BufferPlaybackOptions = {},
): BufferSource {
  const context = node.context;
  const player = context.createBufferSource();
  player.buffer = buffer;
  player.loop = options.loop ?? false;
  const { leadNode, volumeNode, disconnect } = wirePlayback(node, player, player, options, true);
  let disposed = false;
  let resolveEnded = () => undefined as void;
  const ended = new Promise<void>((resolve) => {
    resolveEnded = resolve;
  });
  const onEnded = () => resolveEnded();
  player.addEventListener('ended', onEnded);
  const stop = () => {
    try {
      player.stop();
    } catch {
      // Never started or already stopped.
    }
  };
  const dispose = () => {
    if (disposed) return;
    disposed = true;
    player.removeEventListener('ended', onEnded);
    stop();
    disconnect();
    player.disconnect();
    resolveEnded();
    forget();
  };
  const forget = node.attachSource({
    kind: 'audio buffer',
    describeSilence: () => null,
    checkEnded: () => null,
    dispose,
  });
  player.start(options.when ?? context.currentTime, options.offset ?? 0);
  const source = withPlaybackControls(
    { kind: 'buffer', output: player, player, ended, stop, leadNode, dispose },
    leadNode,
    volumeNode,
    options,
  );
  return source as BufferSource;
}

/**
 * Fetches and decodes an audio file, then plays it like {@link playAudioBuffer}.
 *
 * @param node - The lip-sync node.
 * @param url - The file (same origin, or served with CORS).
 * @param options - As for {@link playAudioBuffer}.
 * @throws {@link LipSyncWebError} `load-failed` when the fetch or the decoding fails.
 */
export async function playUrl(
  node: LipSyncNode,
  url: string | URL,
  options: BufferPlaybackOptions = {},
): Promise<BufferSource> {
  let bytes: ArrayBuffer;
  try {
    const response = await fetch(url);
    if (!response.ok) throw new Error(`HTTP ${response.status}`);
    bytes = await response.arrayBuffer();
  } catch (error) {
    throw new LipSyncWebError(
      `could not fetch ${String(url)} (${String(error)}); cross-origin files need CORS`,
      'load-failed',
      error,
    );
  }
  let buffer: AudioBuffer;
  try {
    buffer = await node.context.decodeAudioData(bytes);
  } catch (error) {
    throw new LipSyncWebError(`could not decode ${String(url)} as audio (${String(error)})`, 'load-failed', error);
  }
  return playAudioBuffer(node, buffer, options);
}

/**
 * Connects any AudioNode (an oscillator, a TTS graph, a gain in your mix, or an existing
 * AnalyserNode, whose output passes its input through unchanged) into the lip-sync node.
 * Nothing is routed to the speakers: the node stays wherever your graph already sends it.
 *
 * @param node - The lip-sync node.
 * @param source - Any AudioNode with an output, in the same context.
 * @param outputIndex - Which output of `source`; default 0.
 */
export function connectNode(node: LipSyncNode, source: AudioNode, outputIndex = 0): LipSyncSource {
  if (source.context !== node.context) {
    throw new LipSyncWebError('the source node belongs to another AudioContext', 'not-supported');
  }
  source.connect(node.input, outputIndex);
  let disposed = false;
  const dispose = () => {
    if (disposed) return;
    disposed = true;
    try {
      source.disconnect(node.input);
    } catch {
      // Already disconnected by the application.
    }
    forget();
  };
  const forget = node.attachSource({
    kind: 'audio node',
    describeSilence: () => null,
    checkEnded: () => null,
    dispose,
  });
  return { kind: 'node', output: source, dispose };
}

/**
 * Connects an existing AnalyserNode of the application (e.g. one that draws a spectrum) as a
 * source. Its settings are not touched; the lip-sync node analyses its pass-through output.
 *
 * @param node - The lip-sync node.
 * @param analyser - The application's AnalyserNode.
 */
export function connectAnalyserNode(node: LipSyncNode, analyser: AnalyserNode): LipSyncSource {
  return connectNode(node, analyser);
}
