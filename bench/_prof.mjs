import { LipSyncEngine } from '../dist/core/index.js';
const a = new Float32Array(44100 * 60).map((_, i) => Math.sin(i * 0.05) * 0.3 + Math.sin(i * 0.31) * 0.1);
const e = new LipSyncEngine(44100, { preset: 'paper', hopSize: 441 });
let n = 0;
for (let r = 0; r < 3; r++) for (let o = 0; o < a.length; o += 128) e.push(a.subarray(o, o + 128), () => n++);
