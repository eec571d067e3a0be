import { DEFAULT_MODEL_TUNING } from './default-model.js';
import type { ResolvedOptions } from './options.js';

/**
 * Delay of a one-pole smoother y += (x − y)·rate applied once per hop, at low frequencies (its group delay
 * at DC), in hops: (1 − rate) / rate.
 */
function onePoleDelayHops(rate: number): number {
  return rate >= 1 ? 0 : (1 - rate) / rate;
}

/**
 * How late the engine's frames are against the audio they describe, in seconds, from the preset's own
 * parameters: half the analysis window (a frame's time is the end of its window; the window's centre is
 * `historyLength / 2` samples earlier) plus the group delay of the model's smoothing.
 *
 * - paper model: the analyser smooths the magnitude spectrum once per frame, X̂ = τ·X̂₋₁ + (1 − τ)·|X|, a
 *   one-pole filter whose DC group delay is τ / (1 − τ) frames (τ 0.6: 1.5 frames, 25 ms at 60 frames/s);
 * - default model: the weights follow their targets with an attack and a release one-pole per hop
 *   (release time −(1/60) / ln τ s, attack `DEFAULT_MODEL_TUNING.attackRatio` of it; rate 1 − e^(−hop/T)).
 *   A mouth that opens moves with the attack, one that closes with the release: the delay is the mean of
 *   the two poles' delays.
 *
 * @param options - Resolved options.
 * @param historyLength - Samples of audio each frame analyses (the model's window).
 * @param sampleRate - Sample rate in Hz.
 * @param hopSeconds - Hop between frames in s.
 * @returns The delay in seconds, ≥ 0.
 */
export function analysisDelaySeconds(
  options: ResolvedOptions,
  historyLength: number,
  sampleRate: number,
  hopSeconds: number,
): number {
  const window = historyLength / 2 / sampleRate;
  const tau = options.smoothing;
  if (options.model === 'paper') return window + (tau / (1 - tau)) * hopSeconds;
  const releaseS = tau > 0 ? -1 / 60 / Math.log(tau) : 0;
  const attackS = releaseS * DEFAULT_MODEL_TUNING.attackRatio;
  const rate = (seconds: number) => (seconds > 0 ? 1 - Math.exp(-hopSeconds / seconds) : 1);
  const smoothingHops = (onePoleDelayHops(rate(attackS)) + onePoleDelayHops(rate(releaseS))) / 2;
  return window + smoothingHops * hopSeconds;
}
