import { describe, expect, it } from 'vitest';
import { readFileSync } from 'node:fs';
import { analyzeBuffer, DEFAULT_PRESET, LipSyncEngine, type LipSyncFrame } from '../../src/core/index.js';
import { DEFAULT_MODEL_TUNING } from '../../src/core/dsp.js';
import { readWav } from '../helpers/wav.js';

const speech = readWav(new URL('../fixtures/speech-48000.wav', import.meta.url));
const speech16 = readWav(new URL('../fixtures/speech-22050.wav', import.meta.url));

function scaled(samples: Float32Array, gainDb: number): Float32Array {
  const gain = 10 ** (gainDb / 20);
  return samples.map((x) => x * gain);
}

function noise(length: number, amplitude: number, seed = 1): Float32Array {
  let state = seed;
  return Float32Array.from({ length }, () => {
    state = (Math.imul(state, 1664525) + 1013904223) >>> 0;
    return amplitude * (state / 2 ** 31 - 1);
  });
}

function holdAt(frames: LipSyncFrame[], times: number[], key: 'mouthOpen' | 'kiss' | 'lipsClosed'): number[] {
  let i = -1;
  return times.map((t) => {
    while (i + 1 < frames.length && (frames[i + 1] as LipSyncFrame).time <= t + 1e-9) i++;
    return i < 0 ? 0 : (frames[i] as LipSyncFrame)[key];
  });
}

function correlation(a: number[], b: number[]): number {
  const mean = (v: number[]) => v.reduce((s, x) => s + x, 0) / v.length;
  const ma = mean(a);
  const mb = mean(b);
  let num = 0;
  let da = 0;
  let db = 0;
  a.forEach((x, i) => {
    num += (x - ma) * ((b[i] as number) - mb);
    da += (x - ma) ** 2;
    db += ((b[i] as number) - mb) ** 2;
  });
  return num / Math.sqrt(da * db);
}

const grid = (seconds: number) => Array.from({ length: Math.floor(seconds * 100) - 1 }, (_, k) => 0.005 + 0.01 * k);

describe('the default preset', () => {
  it('is the preset used when none is named', () => {
    expect(DEFAULT_PRESET).toBe('default');
    expect(new LipSyncEngine(48000).options.model).toBe('default');
  });

  it('opens the mouth in speech and rests in digital silence and in steady noise', () => {
    const frames = analyzeBuffer(speech.samples, speech.sampleRate);
    expect(Math.max(...frames.map((f) => f.mouthOpen))).toBeGreaterThan(0.6);
    expect(Math.max(...frames.map((f) => f.kiss))).toBeGreaterThan(0.2);
    for (const f of analyzeBuffer(new Float32Array(48000), 48000))
      expect(f).toMatchObject({ kiss: 0, lipsClosed: 0, mouthOpen: 0 });
    const noisy = analyzeBuffer(noise(48000 * 2, 0.05), 48000);
    for (const f of noisy.filter((f) => f.time > 0.5)) {
      expect(f.mouthOpen).toBeLessThan(0.1);
      expect(f.kiss).toBeLessThan(0.1);
    }
  });

  it('opens for a steady vowel that starts after digital silence, and keeps it open', () => {
    const fs = 48000;
    const input = new Float32Array(fs * 3);
    for (let h = 1; h * 150 < 4000; h++) {
      const f = h * 150;
      const gain = [800, 1200, 2500].reduce((g, formant) => g + 1 / (1 + ((f - formant) / 120) ** 2), 0) / h;
      for (let i = fs / 2; i < input.length; i++)
        input[i] = (input[i] as number) + 0.1 * gain * Math.sin((2 * Math.PI * f * i) / fs);
    }
    const frames = analyzeBuffer(input, fs);
    const during = frames.filter((f) => f.time > 0.6);
    expect(Math.min(...during.map((f) => f.mouthOpen))).toBeGreaterThan(0.3);
    for (const f of frames.filter((f) => f.time < 0.49)) expect(f.mouthOpen).toBe(0);
  });

  it('rounds /u/ and not /a/ whatever the spectral tilt of the voice or microphone (running rounding reference)', () => {
    // /a/ and /u/ in turn (0.28 s, then 0.12 s of faint noise), flat, darkened (−6 dB/octave above 500 Hz)
    // and brightened (+6 dB/octave): the tilt shifts every vowel's rounding balance alike.
    const fs = 16000;
    const segment = 0.4;
    const flat = noise(fs * 6, 1e-4, 7);
    const vowels = [
      [800, 1200, 2500],
      [300, 800, 2300],
    ];
    for (let s = 0; s * segment < 6; s++) {
      const formants = vowels[s % 2] as number[];
      const end = Math.min(flat.length, Math.round((s + 0.7) * segment * fs));
      for (let h = 1; h * 150 < 7000; h++) {
        const f = h * 150;
        const gain = formants.reduce((g, formant) => g + 1 / (1 + ((f - formant) / 100) ** 2), 0) / h;
        for (let i = Math.round(s * segment * fs); i < end; i++)
          flat[i] = (flat[i] as number) + 0.1 * gain * Math.sin((2 * Math.PI * f * i) / fs);
      }
    }
    const dark = new Float32Array(flat.length);
    const pole = Math.exp((-2 * Math.PI * 500) / fs);
    let state = 0;
    for (let i = 0; i < flat.length; i++) dark[i] = 3 * (state = (1 - pole) * (flat[i] as number) + pole * state);
    const bright = flat.map((x, i) => x - 0.95 * (i > 0 ? (flat[i - 1] as number) : 0));
    for (const [name, input] of [
      ['flat', flat],
      ['dark', dark],
      ['bright', bright],
    ] as const) {
      const frames = analyzeBuffer(input, fs);
      const kissOf = (vowel: number) => {
        const inside = frames.filter((f) => {
          const at = (f.time - 0.05) % segment;
          return f.time > 3 && Math.floor((f.time - 0.05) / segment) % 2 === vowel && at > 0.05 && at < 0.25;
        });
        return inside.reduce((sum, f) => sum + f.kiss, 0) / inside.length;
      };
      expect(kissOf(0), `${name}: /a/`).toBeLessThan(0.05);
      expect(kissOf(1) - kissOf(0), `${name}: /u/ over /a/`).toBeGreaterThan(0.05);
    }
  });

  it('keeps rounding a voice that only says rounded vowels (the rounding reference never rises above its start)', () => {
    // 8 s of a dark /u/ (0.28 s, then 0.12 s of faint noise; −6 dB/octave above 500 Hz): the running median of the
    // vowels' rounding balance is this /u/'s own, far above the start; following it would fade the kiss (to about
    // half of its start within the 8 s, measured).
    const fs = 16000;
    const segment = 0.4;
    const flat = noise(fs * 8, 1e-4, 3);
    for (let s = 0; s * segment < 8; s++) {
      const end = Math.min(flat.length, Math.round((s + 0.7) * segment * fs));
      for (let h = 1; h * 150 < 7000; h++) {
        const f = h * 150;
        const gain = [300, 700, 2500].reduce((g, formant) => g + 1 / (1 + ((f - formant) / 100) ** 2), 0) / h;
        for (let i = Math.round(s * segment * fs); i < end; i++)
          flat[i] = (flat[i] as number) + 0.1 * gain * Math.sin((2 * Math.PI * f * i) / fs);
      }
    }
    const pole = Math.exp((-2 * Math.PI * 500) / fs);
    let state = 0;
    const input = flat.map((x) => 3 * (state = (1 - pole) * x + pole * state));
    const frames = analyzeBuffer(input, fs);
    const kissBetween = (from: number, to: number) => {
      const inside = frames.filter((f) => {
        const at = (f.time - 0.05) % segment;
        return f.time > from && f.time < to && at > 0.05 && at < 0.25;
      });
      return inside.reduce((sum, f) => sum + f.kiss, 0) / inside.length;
    };
    const early = kissBetween(1, 2);
    expect(early).toBeGreaterThan(0.6);
    expect(kissBetween(7, 8)).toBeGreaterThan(0.95 * early);
  });

  it('keeps the teeth a little apart on a sibilant between two vowels (fricative jaw floor)', () => {
    // 0.5 s of digital silence, then a vowel, an /s/ (a dense comb of sines at 3–8 kHz: nothing in the jaw band), the
    // vowel again, silence.
    const fs = 48000;
    const input = new Float32Array(Math.round(fs * 1.8));
    const vowel = (from: number, to: number) => {
      for (let h = 1; h * 150 < 4000; h++) {
        const f = h * 150;
        const gain = [800, 1200, 2500].reduce((g, formant) => g + 1 / (1 + ((f - formant) / 120) ** 2), 0) / h;
        for (let i = Math.round(from * fs); i < Math.round(to * fs); i++)
          input[i] = (input[i] as number) + 0.1 * gain * Math.sin((2 * Math.PI * f * i) / fs);
      }
    };
    vowel(0.5, 0.8);
    const phases = noise(400, Math.PI, 7);
    for (let k = 0; 3000 + 25 * k <= 8000; k++) {
      const f = 3000 + 25 * k;
      for (let i = Math.round(0.8 * fs); i < Math.round(1.0 * fs); i++)
        input[i] = (input[i] as number) + 0.003 * Math.sin((2 * Math.PI * f * i) / fs + (phases[k] as number));
    }
    vowel(1.0, 1.3);
    const run = (floor: number) => {
      const tuning = DEFAULT_MODEL_TUNING as unknown as Record<string, number>;
      const saved = tuning['fricativeJawFloor'] as number;
      tuning['fricativeJawFloor'] = floor;
      try {
        return analyzeBuffer(input, fs, { causal: true });
      } finally {
        tuning['fricativeJawFloor'] = saved;
      }
    };
    const on = run(DEFAULT_MODEL_TUNING.fricativeJawFloor);
    const off = run(0);
    expect(DEFAULT_MODEL_TUNING.fricativeJawFloor).toBeGreaterThan(0);
    // The floor only ever raises the mouth, and only where the fricative weight is up.
    on.forEach((f, i) => {
      const without = off[i] as LipSyncFrame;
      expect(f.mouthOpen).toBeGreaterThanOrEqual(without.mouthOpen - 1e-12);
      expect(f.lipsClosed).toBe(without.lipsClosed);
      if (f.mouthOpen > without.mouthOpen + 1e-9) expect(f.lipsClosed).toBeGreaterThan(0);
    });
    const inHiss = (frames: LipSyncFrame[]) => frames.filter((f) => f.time > 0.86 && f.time < 1.0);
    for (const f of inHiss(on)) expect(f.lipsClosed).toBeGreaterThan(0.7);
    expect(Math.max(...inHiss(off).map((f) => f.mouthOpen))).toBeLessThan(0.03);
    const floor = DEFAULT_MODEL_TUNING.fricativeJawFloor;
    for (const f of inHiss(on)) expect(f.mouthOpen).toBeGreaterThan(0.7 * floor);
    // Once the vowel's release has gone, the mouth sits at the floor times the fricative weight.
    for (const f of on.filter((f) => f.time > 0.92 && f.time < 1.0))
      expect(f.mouthOpen).toBeCloseTo(floor * f.lipsClosed, 2);
    // The vowels around it and the silence are untouched.
    for (const f of on.filter((f) => f.time < 0.5)) expect(f.mouthOpen).toBe(0);
    expect(Math.min(...on.filter((f) => f.time > 0.6 && f.time < 0.8).map((f) => f.mouthOpen))).toBeGreaterThan(0.3);
  });

  it('maps a quiet and a loud input to the same mouth (automatic level)', () => {
    const times = grid(4.3);
    const reference = holdAt(analyzeBuffer(speech.samples, 48000), times, 'mouthOpen');
    for (const gainDb of [-24, -12, 6]) {
      const other = holdAt(analyzeBuffer(scaled(speech.samples, gainDb), 48000), times, 'mouthOpen');
      expect(correlation(reference, other), `${gainDb} dB`).toBeGreaterThan(0.95);
      const peak = (v: number[]) => Math.max(...v);
      expect(Math.abs(peak(other) - peak(reference)), `${gainDb} dB`).toBeLessThan(0.1);
    }
  });

  it('keeps moving with the speech in noise at 20 dB SNR', () => {
    const times = grid(4.3);
    const clean = holdAt(analyzeBuffer(speech.samples, 48000), times, 'mouthOpen');
    let power = 0;
    for (const x of speech.samples) power += x * x;
    const rms = Math.sqrt(power / speech.samples.length);
    const added = noise(speech.samples.length, rms * 0.1 * Math.sqrt(3), 7);
    const noisy = speech.samples.map((x, i) => x + (added[i] as number));
    const withNoise = holdAt(analyzeBuffer(noisy, 48000), times, 'mouthOpen');
    expect(correlation(clean, withNoise)).toBeGreaterThan(0.85);
  });

  it('gives the same motion at 100 and 200 frames/s (smoothing in audio time)', () => {
    const times = grid(4.3);
    const at100 = holdAt(analyzeBuffer(speech.samples, 48000, { frameRate: 100 }), times, 'mouthOpen');
    const at200 = holdAt(analyzeBuffer(speech.samples, 48000, { frameRate: 200 }), times, 'mouthOpen');
    expect(correlation(at100, at200)).toBeGreaterThan(0.95);
    const mean = (v: number[]) => v.reduce((s, x) => s + x, 0) / v.length;
    expect(Math.abs(mean(at100) - mean(at200))).toBeLessThan(0.03);
  });

  it('gives the same motion at 22.05 and 48 kHz', () => {
    const times = grid(4.3);
    const low = holdAt(analyzeBuffer(speech16.samples, speech16.sampleRate), times, 'mouthOpen');
    const high = holdAt(analyzeBuffer(speech.samples, 48000), times, 'mouthOpen');
    expect(correlation(low, high)).toBeGreaterThan(0.9);
  });

  it('never yields NaN for non-finite or extreme input', () => {
    const bad = speech.samples.slice(0, 48000);
    for (let i = 0; i < bad.length; i += 97) bad[i] = i % 2 ? NaN : Infinity;
    bad.fill(1e30, 20000, 20100);
    for (const f of analyzeBuffer(bad, 48000, { includeEnergies: true, includeSpectrum: true })) {
      for (const w of [f.kiss, f.lipsClosed, f.mouthOpen]) {
        expect(Number.isFinite(w)).toBe(true);
        expect(w).toBeGreaterThanOrEqual(0);
        expect(w).toBeLessThanOrEqual(1);
      }
    }
  });

  it('switches between paper and default while running', () => {
    const engine = new LipSyncEngine(48000, { preset: 'paper' });
    const got: number[] = [];
    engine.push(speech.samples.subarray(0, 48000), (f) => got.push(f.time));
    engine.setOptions({ preset: 'default' });
    engine.push(speech.samples.subarray(48000, 96000), (f) => got.push(f.time));
    expect(engine.options.model).toBe('default');
    expect(got.length).toBe(60 + 100);
    expect(got.at(-1)).toBeCloseTo(2, 6);
  });
});

describe('the default model features by name', () => {
  it('are the six energies values in the order of DEFAULT_FEATURE_NAMES, copied with the frame', async () => {
    const { analyzeBuffer, DEFAULT_FEATURE_NAMES, LipSyncEngine, copyFrame } = await import('../../src/core/index.js');
    const rate = 16000;
    const samples = new Float32Array(rate).map(
      (_, i) => 0.3 * Math.sin((2 * Math.PI * 220 * i) / rate) * (i > 4000 ? 1 : 0),
    );
    const frames = analyzeBuffer(samples, rate, { includeEnergies: true, causal: true });
    const last = frames[frames.length - 1];
    expect(last?.features).toBeDefined();
    expect(DEFAULT_FEATURE_NAMES.map((name) => last?.features?.[name])).toEqual([...(last?.energies ?? [])]);
    expect(last?.features?.vocalTract).toBeGreaterThan(0.5);
    const engine = new LipSyncEngine(rate, { includeEnergies: true });
    const kept: ReturnType<typeof copyFrame>[] = [];
    engine.push(samples, (frame) => kept.push(copyFrame(frame)));
    expect(kept[0]?.features).not.toBe(kept[1]?.features);
    expect(analyzeBuffer(samples, rate, { preset: 'paper', includeEnergies: true })[0]?.features).toBeUndefined();
    expect(analyzeBuffer(samples, rate)[0]?.features).toBeUndefined();
  });
});

describe('the reverberation closure', () => {
  const vector = (name: string) =>
    JSON.parse(readFileSync(new URL(`../../test-vectors/inputs/${name}.json`, import.meta.url), 'utf8')) as {
      sampleRate: number;
      samples: number[];
    };
  /**
   * mouthOpen per frame, with the closure as tuned or switched off (a dip that never starts). The fricative jaw floor
   * is off in both, so that what is compared is the closure alone (the floor lifts a closed mouth on a sibilant).
   */
  const open = (name: string, off: boolean) => {
    const { sampleRate, samples } = vector(name);
    const tuning = DEFAULT_MODEL_TUNING as unknown as Record<string, number>;
    const saved = tuning['closureDipStartDb'] as number;
    const savedFloor = tuning['fricativeJawFloor'] as number;
    if (off) tuning['closureDipStartDb'] = 1e9;
    tuning['fricativeJawFloor'] = 0;
    try {
      return analyzeBuffer(Float32Array.from(samples), sampleRate, { causal: true }).map((f) => f.mouthOpen);
    } finally {
      tuning['closureDipStartDb'] = saved;
      tuning['fricativeJawFloor'] = savedFloor;
    }
  };

  it('closes the mouth between syllables that a room’s tail holds open', () => {
    const on = open('speech-room', false);
    const off = open('speech-room', true);
    // The steepest fall of the voice in the room stays under roomFallStartDb and sinks towards roomWetFallDb, so the
    // closure grows stronger through the file; it only ever lowers the mouth.
    expect(on.every((v, i) => v <= (off[i] as number) + 1e-12)).toBe(true);
    // At the dips between syllables (the frames where the mouth is lowest within ±50 ms, with the closure off) the
    // closure brings the mouth further down.
    const dips = off.flatMap((v, i) => {
      const around = off.slice(Math.max(0, i - 5), i + 6);
      return i > 5 && i < off.length - 5 && v === Math.min(...around) && Math.max(...around) > v + 0.2 ? [i] : [];
    });
    const ratios = dips.filter((i) => (off[i] as number) >= 0.05).map((i) => (on[i] as number) / (off[i] as number));
    expect(ratios.length).toBeGreaterThanOrEqual(3);
    expect(ratios.reduce((a, b) => a + b, 0) / ratios.length).toBeLessThan(0.8);
    expect(ratios.filter((r) => r < 0.6).length).toBeGreaterThanOrEqual(2);
  });

  it('leaves a dry voice alone once it has shown one steep fall', () => {
    const run = (off: boolean) => {
      const tuning = DEFAULT_MODEL_TUNING as unknown as Record<string, number>;
      const saved = tuning['closureDipStartDb'] as number;
      if (off) tuning['closureDipStartDb'] = 1e9;
      try {
        return analyzeBuffer(speech16.samples, speech16.sampleRate, { causal: true });
      } finally {
        tuning['closureDipStartDb'] = saved;
      }
    };
    const on = run(false);
    const off = run(true);
    // Before the first fall steeper than roomDryFallDb (here at 0.55 s, where espeak's first syllable ends) the
    // input counts as half reverberant; from 0.8 s on the smoothing has forgotten it.
    const late = on
      .filter((f) => f.time >= 0.8)
      .map((f, i, all) => Math.abs(f.mouthOpen - (off[off.length - all.length + i] as LipSyncFrame).mouthOpen));
    expect(late.length).toBeGreaterThan(100);
    expect(Math.max(...late)).toBeLessThan(1e-6);
  });
});
