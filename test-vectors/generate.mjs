// Regenerates the language-neutral test vectors in test-vectors/ from the built engine (npm run vectors).
// Inputs are deterministic; every number is written as a JSON number, and −∞ dB as null.
import { mkdirSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { analyzeBuffer, resolveOptions, PRESETS } from '../dist/core/index.js';
import {
  blackmanWindow,
  SpectrumAnalyser,
  applySensitivity,
  bandBins,
  bandEnergies,
  paperRules,
  clamp01,
  RealFft,
  FormantSpacing,
  VocalTractEstimator,
  DefaultModel,
  DEFAULT_MODEL_TUNING,
} from '../dist/core/dsp.js';

const here = new URL('./', import.meta.url);
for (const dir of ['inputs', 'expected']) rmSync(new URL(dir, here), { recursive: true, force: true });
const FORMAT_VERSION = 1;
const SPECTRUM_FRAMES = 3;

function lcg(seed) {
  let state = seed >>> 0;
  return () => {
    state = (Math.imul(state, 1664525) + 1013904223) >>> 0;
    return state / 4294967296;
  };
}

const f32 = (values) => Array.from(Float32Array.from(values));
const finiteOrNull = (values) => Array.from(values, (v) => (Number.isFinite(v) ? v : null));

function sine(sr, seconds, freq, amp) {
  return f32(Array.from({ length: Math.round(sr * seconds) }, (_, i) => amp * Math.sin((2 * Math.PI * freq * i) / sr)));
}

function vowel(sr, seconds, f0, formants, amp) {
  const n = Math.round(sr * seconds);
  const out = new Float64Array(n);
  for (let h = 1; h * f0 < Math.min(5000, sr / 2); h++) {
    const f = h * f0;
    const gain = formants.reduce((g, [centre, bw]) => g + 1 / (1 + ((f - centre) / bw) ** 2), 0) / h;
    for (let i = 0; i < n; i++) out[i] += amp * gain * Math.sin((2 * Math.PI * f * i) / sr);
  }
  return f32(out);
}

// Vowels of a short (child-like) vocal tract: formant n of each vowel sits at (n − ½)·spacing·factor[n], so the
// factors are the articulation and `spacing` the speaker. Each vowel glides its f0 linearly from f0 to f1 and
// fades in and out over 10 ms; digital silence comes before every vowel, so the default gate opens and closes.
function voice(sr, spacing, vowels, gapSeconds, amp, topHz = 5000) {
  const ramp = Math.round(0.01 * sr);
  const out = new Array(Math.round(gapSeconds * sr)).fill(0);
  for (const v of vowels) {
    const n = Math.round(sr * v.seconds);
    const formants = v.factors.map((factor, i) => [(i + 0.5) * spacing * factor, v.bandwidths[i]]);
    const glide = (v.f1 - v.f0) / v.seconds;
    const part = new Float64Array(n);
    for (let h = 1; h * Math.max(v.f0, v.f1) < Math.min(topHz, sr / 2); h++) {
      for (let i = 0; i < n; i++) {
        const t = i / sr;
        const f = h * (v.f0 + glide * t);
        const gain = formants.reduce((g, [centre, bw]) => g + 1 / (1 + ((f - centre) / bw) ** 2), 0) / h;
        part[i] += amp * gain * Math.sin(2 * Math.PI * h * (v.f0 * t + 0.5 * glide * t * t));
      }
    }
    for (let i = 0; i < n; i++) out.push(part[i] * Math.min(1, i / ramp, (n - 1 - i) / ramp));
    for (let i = 0; i < Math.round(gapSeconds * sr); i++) out.push(0);
  }
  return f32(out);
}

const CHILD_VOWELS = [
  ['a', [1.45, 0.8, 1.0], 250, 280],
  ['i', [0.55, 1.45, 1.1], 290, 270],
  ['o', [1.05, 0.6, 0.97], 260, 285],
  ['e', [0.85, 1.25, 1.05], 280, 250],
  ['a', [1.45, 0.8, 1.0], 240, 265],
  ['u', [0.6, 0.55, 0.95], 270, 255],
].map(([name, factors, f0, f1]) => ({ name, factors, f0, f1, seconds: 0.17, bandwidths: [110, 140, 200] }));

// A man's vowels (formant spacing 1000 Hz, f0 110–130 Hz) with no harmonic above 3.4 kHz, at 48 kHz: a telephone call
// or headset played in a 48 kHz context, which the vowel stage must read as band-limited.
const TELEPHONE_VOWELS = CHILD_VOWELS.map((v, i) => ({ ...v, f0: 110 + 4 * i, f1: 125 - 3 * i }));

function noise(sr, seconds, seed, amp) {
  const next = lcg(seed);
  return f32(Array.from({ length: Math.round(sr * seconds) }, () => amp * (2 * next() - 1)));
}

function clicks(sr, seconds, every, amp) {
  return f32(Array.from({ length: Math.round(sr * seconds) }, (_, i) => (i % every === 0 ? amp : 0)));
}

function speechClip(seconds = 0.5) {
  const bytes = readFileSync(new URL('../test/fixtures/speech-22050.wav', import.meta.url));
  const dataAt = bytes.indexOf('data') + 8;
  const start = Math.round(0.25 * 22050);
  const length = Math.round(seconds * 22050);
  const out = [];
  for (let i = 0; i < length; i++) out.push(bytes.readInt16LE(dataAt + 2 * (start + i)) / 32768);
  return out;
}

/**
 * `samples` in a room: convolved with a generated impulse response, the direct sound and a tail of seeded noise
 * falling 60 dB in `rt60` s, scaled to a direct-to-reverberant ratio of 0 dB (the eval's `reverb` variant, smaller).
 */
function inRoom(samples, sr, rt60, seed) {
  const length = Math.round(rt60 * sr);
  const next = lcg(seed);
  const tail = Array.from({ length }, (_, n) =>
    n === 0 ? 0 : (2 * next() - 1) * Math.exp((-3 * Math.LN10 * n) / length),
  );
  const gain = 1 / Math.sqrt(tail.reduce((sum, x) => sum + x * x, 0));
  const impulse = tail.map((x, n) => (n === 0 ? 1 : x * gain));
  const out = new Float64Array(samples.length);
  for (let i = 0; i < samples.length; i++) {
    let sum = 0;
    for (let n = 0; n < length && n <= i; n++) sum += impulse[n] * samples[i - n];
    out[i] = sum * 0.5;
  }
  return f32(out);
}

const inputs = [
  {
    name: 'sine-440',
    description: '440 Hz sine, amplitude 0.5, 0.25 s at 44100 Hz',
    sampleRate: 44100,
    samples: sine(44100, 0.25, 440, 0.5),
  },
  {
    name: 'sine-3500-48k',
    description: '3500 Hz sine, amplitude 0.3, 0.25 s at 48000 Hz',
    sampleRate: 48000,
    samples: sine(48000, 0.25, 3500, 0.3),
  },
  {
    name: 'vowel-a',
    description: 'formant-like /a/: harmonics of 180 Hz shaped by resonances at 850/1610/2800 Hz, 0.3 s at 44100 Hz',
    sampleRate: 44100,
    samples: vowel(
      44100,
      0.3,
      180,
      [
        [850, 90],
        [1610, 110],
        [2800, 160],
      ],
      0.08,
    ),
  },
  {
    name: 'vowel-u',
    description: 'formant-like /u/: harmonics of 220 Hz shaped by resonances at 250/595/2400 Hz, 0.3 s at 16000 Hz',
    sampleRate: 16000,
    samples: vowel(
      16000,
      0.3,
      220,
      [
        [250, 60],
        [595, 80],
        [2400, 160],
      ],
      0.08,
    ),
  },
  {
    name: 'noise',
    description: 'uniform white noise from a 32-bit LCG (seed 12345), amplitude 0.2, 0.25 s at 22050 Hz',
    sampleRate: 22050,
    samples: noise(22050, 0.25, 12345, 0.2),
  },
  {
    name: 'silence',
    description: 'digital silence, 0.2 s at 48000 Hz',
    sampleRate: 48000,
    samples: new Array(9600).fill(0),
  },
  {
    name: 'clicks',
    description: 'unit impulses every 441 samples (100 Hz), amplitude 0.9, 0.25 s at 44100 Hz',
    sampleRate: 44100,
    samples: clicks(44100, 0.25, 441, 0.9),
  },
  {
    name: 'speech',
    description:
      'espeak-ng en-us "Bob bought a blue balloon…", 0.25–0.75 s of test/fixtures/speech-22050.wav (16-bit PCM / 32768)',
    sampleRate: 22050,
    samples: speechClip(),
  },
  {
    name: 'speech-room',
    description:
      'the espeak-ng speech of `speech`, 0.25–1.45 s of the fixture, in a room: convolved with direct sound + seeded noise tail (RT60 0.4 s, direct-to-reverberant 0 dB), × 0.5',
    sampleRate: 22050,
    samples: inRoom(speechClip(1.2), 22050, 0.4, 11),
  },
  {
    name: 'child-vowels',
    description:
      'child-like voice: vowels /a i o e a u/ of 0.17 s, formants (n − ½)·1300 Hz·articulation, f0 glides within 240–290 Hz, 50 ms silences, 1.37 s at 44100 Hz',
    sampleRate: 44100,
    samples: voice(44100, 1300, CHILD_VOWELS, 0.05, 0.06),
  },
  {
    name: 'telephone-vowels-48k',
    description:
      "a man's voice through a telephone band at 48 kHz: the vowels /a i o e a u/ of child-vowels with formants (n − ½)·1000 Hz·articulation, f0 110–130 Hz, harmonics below 3.4 kHz only, 1.37 s",
    sampleRate: 48000,
    samples: voice(48000, 1000, TELEPHONE_VOWELS, 0.05, 0.06, 3400),
  },
];

const manifest = { formatVersion: FORMAT_VERSION, windows: [], inputs: [], expected: [], vocalTract: [], vowels: [] };
mkdirSync(new URL('inputs/', here), { recursive: true });
mkdirSync(new URL('expected/', here), { recursive: true });
for (const input of inputs) {
  const file = `inputs/${input.name}.json`;
  writeFileSync(new URL(file, here), JSON.stringify({ formatVersion: FORMAT_VERSION, ...input }) + '\n');
  manifest.inputs.push(file);
}

for (const size of [32, 1024]) {
  const file = `window-${size}.json`;
  writeFileSync(
    new URL(file, here),
    JSON.stringify({
      formatVersion: FORMAT_VERSION,
      fftSize: size,
      alpha: 0.16,
      window: Array.from(blackmanWindow(size)),
    }) + '\n',
  );
  manifest.windows.push(file);
}

for (const preset of ['paper', 'paper-male', 'default']) {
  for (const input of inputs) {
    const options = resolveOptions({ preset });
    const { sampleRate, samples } = input;
    const frames = analyzeBuffer(Float32Array.from(samples), sampleRate, {
      causal: true,
      preset,
      includeEnergies: true,
      includeSpectrum: options.model === 'default',
    });
    const bins = Array.from(bandBins(options.bandEdges, options.vocalTract, options.fftSize, sampleRate));
    const picks = new Set(
      Array.from({ length: SPECTRUM_FRAMES }, (_, i) => Math.floor(((i + 1) * frames.length) / (SPECTRUM_FRAMES + 1))),
    );
    if (options.model === 'default') {
      const file = `expected/${preset}--${input.name}.json`;
      const vector = {
        formatVersion: FORMAT_VERSION,
        input: `inputs/${input.name}.json`,
        preset,
        params: { ...PRESETS[preset] },
        sampleRate,
        frames: {
          end: frames.map((f) => Math.round(f.time * sampleRate)),
          time: frames.map((f) => f.time),
          energies: frames.map((f) => Array.from(f.energies)),
          weights: frames.map((f) => [f.kiss, f.lipsClosed, f.mouthOpen]),
          vowels: frames.map((f) => [f.vowels.a, f.vowels.i, f.vowels.u, f.vowels.e, f.vowels.o]),
        },
        spectra: frames.flatMap((f, index) =>
          picks.has(index) ? [{ frame: index, powerDb: Array.from(f.spectrum) }] : [],
        ),
      };
      writeFileSync(new URL(file, here), JSON.stringify(vector) + '\n');
      manifest.expected.push(file);
      continue;
    }
    // Spectrum-level stages for a few frames, recomputed stage by stage through the same chain.
    const analyser = new SpectrumAnalyser(options.fftSize, options.smoothing);
    const block = new Float64Array(options.fftSize);
    const spectra = [];
    frames.forEach((frame, index) => {
      const end = Math.round(frame.time * sampleRate);
      block.fill(0);
      for (let i = 0; i < options.fftSize; i++) {
        const at = end - options.fftSize + i;
        if (at >= 0) block[i] = Math.fround(samples[at]);
      }
      const decibels = analyser.analyse(block);
      if (!picks.has(index)) return;
      const processed = applySensitivity(decibels, options.sensitivity, new Float64Array(decibels.length));
      const energies = bandEnergies(processed, bins, new Float64Array(bins.length - 1));
      const weights = paperRules(energies, { kiss: 0, lipsClosed: 0, mouthOpen: 0 });
      spectra.push({
        frame: index,
        magnitudes: Array.from(analyser.magnitudes),
        smoothed: Array.from(analyser.smoothed),
        decibels: finiteOrNull(decibels),
        processed: finiteOrNull(processed),
        energies: Array.from(energies),
        weights: [weights.kiss, weights.lipsClosed, weights.mouthOpen],
      });
    });
    const file = `expected/${preset}--${input.name}.json`;
    const vector = {
      formatVersion: FORMAT_VERSION,
      input: `inputs/${input.name}.json`,
      preset,
      params: { ...PRESETS[preset] },
      sampleRate,
      bandBins: bins,
      frames: {
        end: frames.map((f) => Math.round(f.time * sampleRate)),
        time: frames.map((f) => f.time),
        energies: frames.map((f) => Array.from(f.energies)),
        weights: frames.map((f) => [f.kiss, f.lipsClosed, f.mouthOpen]),
      },
      spectra,
    };
    writeFileSync(new URL(file, here), JSON.stringify(vector) + '\n');
    manifest.expected.push(file);
  }
}

// The estimator's stages on the default model's frames: the power spectrum the model reads (rebuilt here and
// checked bit for bit against the frames' own spectrum), the formants and spacing FormantSpacing.measure finds
// in it, which frames are vowel nuclei, and the running estimate of γ they give.
for (const input of inputs) {
  const { sampleRate, samples } = input;
  const options = resolveOptions({ preset: 'default', includeSpectrum: true });
  const frames = analyzeBuffer(Float32Array.from(samples), sampleRate, {
    causal: true,
    preset: 'default',
    includeEnergies: true,
    includeSpectrum: true,
  });
  const hop = 1 / options.frameRate;
  const model = new DefaultModel(options, sampleRate, hop);
  const length = model.historyLength;
  const size = model.fftSize;
  const fft = new RealFft(size);
  const input64 = new Float64Array(size);
  const power = new Float64Array(size >> 1);
  const spacing = new FormantSpacing(sampleRate / size, size >> 1);
  const estimator = new VocalTractEstimator();
  const t = DEFAULT_MODEL_TUNING;
  const stage = { end: [], formantSpacing: [], formants: [], vowel: [], gamma: [] };
  let bandsGamma = 1;
  let measuredSeconds = 0;
  frames.forEach((frame) => {
    const end = Math.round(frame.time * sampleRate);
    input64.fill(0);
    for (let n = 0; n < length; n++) {
      const at = end - length + n;
      const w = 0.5 - 0.5 * Math.cos((2 * Math.PI * (n + 0.5)) / length);
      input64[n] = at >= 0 ? Math.fround(samples[at]) * w : 0;
    }
    fft.power(input64, power);
    const scale = 4 / (length * length);
    for (let k = 0; k < power.length; k++) {
      power[k] *= scale;
      if (10 * Math.log10(power[k] + 1e-14) !== frame.spectrum[k]) {
        throw new Error(`${input.name}: the rebuilt power spectrum differs from the model's at ${end}, bin ${k}`);
      }
    }
    const dF = spacing.measure(power);
    const e = frame.energies;
    const openLevel = clamp01((e[1] + t.openRangeDb) / t.openRangeDb);
    const vowel = e[4] >= t.vowelGate && openLevel >= t.vowelLevel;
    if (vowel) {
      // Every vowel frame is measured until gammaSettleSeconds of them gave formants; no input here gets that far.
      if (Number.isFinite(dF)) measuredSeconds += hop;
      if (measuredSeconds > t.gammaSettleSeconds) throw new Error(`${input.name}: long enough for the settled regime`);
      estimator.addSpacing(dF, hop);
      if (Math.abs(estimator.gamma - bandsGamma) >= t.gammaStep) bandsGamma = estimator.gamma;
    }
    if (bandsGamma !== e[5]) throw new Error(`${input.name}: the model's γ ${e[5]} at ${end} is not ${bandsGamma}`);
    stage.end.push(end);
    stage.formantSpacing.push(Number.isFinite(dF) ? dF : null);
    stage.formants.push(Number.isFinite(dF) ? Array.from(spacing.formants) : null);
    stage.vowel.push(vowel);
    stage.gamma.push(estimator.gamma);
  });
  const file = `expected/vocal-tract--${input.name}.json`;
  const vector = {
    formatVersion: FORMAT_VERSION,
    input: `inputs/${input.name}.json`,
    preset: 'default',
    sampleRate,
    windowLength: length,
    fftSize: size,
    topBin: spacing.topBin,
    frames: stage,
  };
  writeFileSync(new URL(file, here), JSON.stringify(vector) + '\n');
  manifest.vocalTract.push(file);
}

// The opt-in vowel stage on the paper model's path: the paper's weights (the same as paper--NAME.json's, bit for bit)
// and the five vowel weights read from the newest 16 ms of each frame's audio.
for (const input of inputs) {
  const { sampleRate, samples } = input;
  const frames = analyzeBuffer(Float32Array.from(samples), sampleRate, { causal: true, preset: 'paper', vowels: true });
  const plain = analyzeBuffer(Float32Array.from(samples), sampleRate, { causal: true, preset: 'paper' });
  plain.forEach((f, i) => {
    const g = frames[i];
    if (f.kiss !== g.kiss || f.lipsClosed !== g.lipsClosed || f.mouthOpen !== g.mouthOpen || f.time !== g.time) {
      throw new Error(`${input.name}: the vowel stage changed the paper's weights at frame ${i}`);
    }
  });
  const file = `expected/paper-vowels--${input.name}.json`;
  const vector = {
    formatVersion: FORMAT_VERSION,
    input: `inputs/${input.name}.json`,
    preset: 'paper',
    options: { vowels: true },
    sampleRate,
    frames: {
      end: frames.map((f) => Math.round(f.time * sampleRate)),
      weights: frames.map((f) => [f.kiss, f.lipsClosed, f.mouthOpen]),
      vowels: frames.map((f) => [f.vowels.a, f.vowels.i, f.vowels.u, f.vowels.e, f.vowels.o]),
    },
  };
  writeFileSync(new URL(file, here), JSON.stringify(vector) + '\n');
  manifest.vowels.push(file);
}

writeFileSync(new URL('manifest.json', here), JSON.stringify(manifest, null, 1) + '\n');
console.error(
  `test-vectors: wrote ${manifest.inputs.length} inputs, ${manifest.expected.length} expected outputs, ${manifest.vocalTract.length} vocal-tract stages, ${manifest.vowels.length} paper vowel outputs and ${manifest.windows.length} windows`,
);
