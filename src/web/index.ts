/**
 * lipsync-live/web: the live browser path. An AudioWorklet node (or the paper's AnalyserNode
 * path) in the application's AudioContext, sources for every kind of input, and the error
 * states a UI needs.
 *
 * @packageDocumentation
 */
export {
  createLipSync,
  LipSyncNode,
  DEFAULT_WORKLET_HOP,
  DEFAULT_SILENCE_TIMEOUT,
  type CreateLipSyncOptions,
  type LipSyncBackend,
  type FrameTransport,
  type LipSyncState,
  type LipSyncEvents,
  type WebLipSyncFrame,
} from './lipsync-node.js';
export {
  connectMicrophone,
  listMicrophones,
  connectMediaElement,
  connectMediaStream,
  playAudioBuffer,
  playUrl,
  connectNode,
  connectAnalyserNode,
  DEFAULT_VISUAL_LEAD_MS,
  MAX_VISUAL_LEAD_MS,
  type LipSyncSource,
  type PlaybackSource,
  type PlaybackOptions,
  type MicrophoneOptions,
  type MicrophoneSource,
  type MicrophoneInfo,
  type MediaStreamSource,
  type MediaElementSource,
  type BufferPlaybackOptions,
  type BufferSource,
} from './sources.js';
export {
  describeAutoplay,
  resumeOnUserGesture,
  createAudioContext,
  isOfflineContext,
  GESTURE_EVENTS,
  type AutoplayStatus,
  type GestureResume,
} from './autoplay.js';
export {
  createPcmStream,
  DEFAULT_START_THRESHOLD_MS,
  DEFAULT_STREAM_CAPACITY_SECONDS,
  type PcmStream,
  type PcmStreamOptions,
  type PcmStreamEvents,
  type PcmStreamState,
  type PcmStreamMoment,
  type PcmStreamInterruption,
} from './pcm-stream.js';
export { decodeBase64Pcm16, decodeBase64, type PcmFormat, type PcmChunk } from './pcm-chunks.js';
export { loadLipSyncWorklet, defaultWorkletUrl } from './worklet-loader.js';
export { LipSyncWebError, WEB_ERROR_CODES, microphoneError, type WebErrorCode } from './errors.js';
export { type Unsubscribe } from './events.js';
