/**
 * The Blackman window of the Web Audio API's AnalyserNode.
 *
 * w[n] = a0 − a1·cos(2πn/N) + a2·cos(4πn/N), with a0 = (1 − α)/2, a1 = 1/2, a2 = α/2
 * and N = the window length (the spec divides by N, not N − 1: the window is periodic).
 *
 * @param length - Window length N in samples (the analyser's fftSize).
 * @param alpha - Blackman α; default 0.16, the value the Web Audio spec fixes.
 * @returns The window, one coefficient per sample.
 */
export function blackmanWindow(length: number, alpha = 0.16): Float64Array {
  const a0 = 0.5 * (1 - alpha);
  const a1 = 0.5;
  const a2 = 0.5 * alpha;
  const window = new Float64Array(length);
  for (let n = 0; n < length; n++) {
    const phase = (2 * Math.PI * n) / length;
    window[n] = a0 - a1 * Math.cos(phase) + a2 * Math.cos(2 * phase);
  }
  return window;
}
