/* global AudioWorkletProcessor, currentFrame, sampleRate, registerProcessor -- the AudioWorkletGlobalScope */
// Audio-thread tap: copies the input's first channel into blocks of BLOCK samples and posts
// each block, with the audio time of its last sample, to the page. It produces no output.
const BLOCK = 512;

class LipSyncTap extends AudioWorkletProcessor {
  constructor() {
    super();
    this.block = new Float32Array(BLOCK);
    this.filled = 0;
  }

  process(inputs) {
    const channel = inputs[0] && inputs[0][0];
    if (!channel) return true;
    let offset = 0;
    while (offset < channel.length) {
      const count = Math.min(channel.length - offset, BLOCK - this.filled);
      this.block.set(channel.subarray(offset, offset + count), this.filled);
      this.filled += count;
      offset += count;
      if (this.filled === BLOCK) {
        const endTime = (currentFrame + offset) / sampleRate;
        this.port.postMessage({ samples: this.block, endTime }, [this.block.buffer]);
        this.block = new Float32Array(BLOCK);
        this.filled = 0;
      }
    }
    return true;
  }
}

registerProcessor('lipsync-tap', LipSyncTap);
