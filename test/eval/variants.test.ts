import { describe, expect, it } from 'vitest';
import {
  convolve,
  filterCascade,
  laptopMicrophoneFilters,
  leadInFor,
  mixSecondTalker,
  responseDb,
  reverberationTime,
  roomImpulseResponse,
  ROOM,
  HALL,
  secondTalkerIndex,
  speechPower,
  stretchedTime,
  telephoneLineFilters,
  timeStretch,
} from '../../eval/lib/variants.js';
import { makeVariant, MIC_VARIANTS, VARIANT_DOC } from '../../eval/lib/evaluate.js';
import type { CorpusItem } from '../../eval/lib/corpus.js';
import type { PhoneInterval } from '../../eval/lib/score.js';

function tone(rate: number, hz: number, seconds = 0.5): Float32Array {
  return Float32Array.from({ length: Math.round(rate * seconds) }, (_, n) => Math.sin((2 * Math.PI * hz * n) / rate));
}

/** Gain in dB of a steady tone through a filter (the second half, after the transient). */
function gainDb(rate: number, hz: number): number {
  const input = tone(rate, hz);
  const output = filterCascade(input, laptopMicrophoneFilters(rate));
  const half = input.length >> 1;
  let pin = 0;
  let pout = 0;
  for (let n = half; n < input.length; n++) {
    pin += (input[n] as number) ** 2;
    pout += (output[n] as number) ** 2;
  }
  return 10 * Math.log10(pout / pin);
}

const labels = (duration: number): PhoneInterval[] => [
  { start: 0, end: 0.1, phone: 'sil', viseme: 'sil' },
  { start: 0.1, end: duration - 0.1, phone: 'a', viseme: 'open' },
  { start: duration - 0.1, end: duration, phone: 'sil', viseme: 'sil' },
];

function item(id: string, voice: string, rate: number, hz: number, amplitude = 0.3): CorpusItem {
  const samples = tone(rate, hz, 1).map((v) => v * amplitude);
  return {
    id,
    voice,
    lang: 'en',
    sex: 'F',
    text: id,
    phoneSetName: 'mbrola-sampa',
    variant: 'orig',
    sampleRate: rate,
    samples,
    duration: 1,
    labels: labels(1),
  } as unknown as CorpusItem;
}

describe('laptop microphone variant', () => {
  it('passes the speech band, cuts below 200 Hz and above 7 kHz, and tilts +6 dB above 2 kHz', () => {
    for (const rate of [16000, 44100]) {
      const filters = laptopMicrophoneFilters(rate);
      expect(responseDb(filters, 200, rate)).toBeCloseTo(-3 + responseDb([filters[2]!], 200, rate), 1);
      expect(gainDb(rate, 50)).toBeLessThan(-20);
      expect(Math.abs(gainDb(rate, 500))).toBeLessThan(1);
      expect(gainDb(rate, 2000)).toBeCloseTo(responseDb(filters, 2000, rate), 1);
      expect(responseDb(filters, 2000, rate)).toBeGreaterThan(2);
      expect(responseDb(filters, 2000, rate)).toBeLessThan(4);
      expect(gainDb(rate, 5000)).toBeGreaterThan(4.5);
    }
    // 7 kHz: the low-pass's −3 dB point on top of the shelf's +6 dB.
    expect(responseDb(laptopMicrophoneFilters(44100), 7000, 44100)).toBeCloseTo(3, 0);
    expect(gainDb(44100, 14000)).toBeLessThan(-5);
    // At 8 kHz there is no 7 kHz band: high-pass and shelf only.
    expect(laptopMicrophoneFilters(8000)).toHaveLength(2);
  });

  it('is deterministic', () => {
    const input = tone(16000, 440);
    expect(filterCascade(input, laptopMicrophoneFilters(16000))).toEqual(
      filterCascade(input, laptopMicrophoneFilters(16000)),
    );
  });
});

describe('room reverberation variant', () => {
  it('has the stated RT60 and direct-to-reverberant ratio, from a fixed seed', () => {
    for (const rate of [8000, 16000, 48000]) {
      const ir = roomImpulseResponse(rate, ROOM.rt60, 42);
      expect(ir[0]).toBe(1);
      expect(reverberationTime(ir, rate)).toBeGreaterThan(ROOM.rt60 * 0.93);
      expect(reverberationTime(ir, rate)).toBeLessThan(ROOM.rt60 * 1.07);
      const tail = ir.subarray(1).reduce((s, v) => s + v * v, 0);
      expect(10 * Math.log10(1 / tail)).toBeCloseTo(ROOM.drrDb, 4);
      expect(roomImpulseResponse(rate, ROOM.rt60, 42)).toEqual(ir);
      expect(roomImpulseResponse(rate, ROOM.rt60, 43)).not.toEqual(ir);
    }
    expect(reverberationTime(roomImpulseResponse(16000, 0.8, 1), 16000)).toBeCloseTo(0.8, 1);
  });

  it('gives the hall its longer RT60 and its reverberant field above the direct sound', () => {
    for (const rate of [8000, 16000, 48000]) {
      const ir = roomImpulseResponse(rate, HALL.rt60, 7, HALL.drrDb);
      expect(ir[0]).toBe(1);
      expect(reverberationTime(ir, rate)).toBeGreaterThan(HALL.rt60 * 0.93);
      expect(reverberationTime(ir, rate)).toBeLessThan(HALL.rt60 * 1.07);
      const tail = ir.subarray(1).reduce((s, v) => s + v * v, 0);
      expect(10 * Math.log10(1 / tail)).toBeCloseTo(HALL.drrDb, 4);
    }
    expect(HALL.rt60).toBeGreaterThan(2 * ROOM.rt60);
    expect(HALL.drrDb).toBeLessThan(ROOM.drrDb);
  });

  it('convolves exactly (an impulse gives the IR back; the length is the input’s)', () => {
    const ir = roomImpulseResponse(8000, 0.1, 5);
    const impulse = new Float32Array(2000);
    impulse[10] = 1;
    const out = convolve(impulse, ir);
    expect(out).toHaveLength(2000);
    for (let n = 0; n < ir.length; n++) expect(out[10 + n]).toBeCloseTo(ir[n] as number, 5);
    expect(out[5]).toBeCloseTo(0, 6);
  });
});

describe('second talker variant', () => {
  it('adds another voice exactly 20 dB below the speech, repeated to the item’s length', () => {
    const target = item('a', 'v1', 16000, 300);
    const other = { samples: tone(8000, 700, 0.6).map((v) => v * 0.05), sampleRate: 8000, labels: labels(0.6) };
    const mixed = mixSecondTalker(target.samples, 16000, target.labels, other);
    const added = mixed.map((v, i) => v - (target.samples[i] as number));
    const ratio = speechPower(target.samples, 16000, target.labels) / speechPower(added, 16000, other.labels);
    expect(10 * Math.log10(ratio)).toBeCloseTo(20, 1);
    // Repeated: the 0.6 s voice starts again at 0.6 s.
    expect(added[9600 + 100]).toBeCloseTo(added[100] as number, 5);
    expect(mixSecondTalker(target.samples, 16000, target.labels, other)).toEqual(mixed);
  });

  it('takes another voice half the corpus away, else another item', () => {
    expect(secondTalkerIndex(['a', 'a', 'b', 'b'], 0)).toBe(2);
    expect(secondTalkerIndex(['a', 'a', 'b', 'b'], 2)).toBe(0);
    expect(secondTalkerIndex(['a', 'a', 'a', 'b'], 0)).toBe(3);
    expect(secondTalkerIndex(['a', 'a', 'a'], 1)).toBe(2);
    expect(secondTalkerIndex(['a', 'a'], 0)).toBe(1);
    expect(secondTalkerIndex(['a'], 0)).toBeNull();
  });
});

describe('makeVariant for the microphone variants', () => {
  const items = [item('a', 'v1', 8000, 300), item('b', 'v2', 16000, 500), item('c', 'v3', 48000, 400)];
  it('resamples only the items below 44.1 kHz in up44k1 and up48k', () => {
    for (const [variant, rate] of [
      ['up44k1', 44100],
      ['up48k', 48000],
    ] as const) {
      const out = makeVariant(items, variant);
      expect(out.map((i) => i.id)).toEqual(['a', 'b']);
      for (const i of out) {
        expect(i.sampleRate).toBe(rate);
        expect(i.samples.length).toBe(rate);
      }
    }
  });

  it('resamples only the items above 8 kHz to 8 kHz in down8k, through a 300–3400 Hz telephone band', () => {
    const out = makeVariant(items, 'down8k');
    expect(out.map((i) => i.id)).toEqual(['b', 'c']);
    for (const i of out) {
      expect(i.sampleRate).toBe(8000);
      expect(i.samples.length).toBe(8000);
    }
    // A 6 kHz tone does not survive a telephone line; a 1 kHz tone does, at its level.
    const rms = (x: Float32Array) => Math.sqrt(x.subarray(800, 7200).reduce((sum, v) => sum + v * v, 0) / 6400);
    const through = (hz: number) =>
      rms((makeVariant([item('t', 'v', 16000, hz, 1)], 'down8k')[0] as CorpusItem).samples);
    expect(through(1000)).toBeCloseTo(Math.SQRT1_2, 2);
    expect(through(6000)).toBeLessThan(0.01);
    // The line's band: 300 Hz … 3.4 kHz at −3 / −6 dB, nothing left of 100 Hz or 3.8 kHz.
    const line = telephoneLineFilters(8000);
    expect(responseDb(line, 300, 8000)).toBeCloseTo(-3, 0);
    expect(responseDb(line, 3400, 8000)).toBeCloseTo(-6, 0);
    expect(responseDb(line, 100, 8000)).toBeLessThan(-15);
    expect(responseDb(line, 3800, 8000)).toBeLessThan(-30);
    expect(through(3800)).toBeLessThan(0.02);
    expect(MIC_VARIANTS).toContain('down8k');
  });

  it('keeps every item, its rate, length and labels in laptop, reverb, hall and talker20, deterministically', () => {
    for (const variant of ['laptop', 'reverb', 'hall', 'talker20'] as const) {
      const out = makeVariant(items, variant);
      expect(out).toHaveLength(3);
      out.forEach((i, k) => {
        const original = items[k] as CorpusItem;
        expect(i.sampleRate).toBe(original.sampleRate);
        expect(i.samples.length).toBe(original.samples.length);
        expect(i.labels).toEqual(original.labels);
        expect(i.samples).not.toEqual(original.samples);
      });
      expect(makeVariant(items, variant)).toEqual(out);
    }
    expect(MIC_VARIANTS.every((v) => VARIANT_DOC[v].length > 0)).toBe(true);
  });
});

describe('warm20: a long session before the item', () => {
  it('joins the other items of the same voice and rate, from the next one on, cut to the lead-in length', () => {
    const voiceItems = [
      item('a', 'v1', 8000, 300),
      item('b', 'v2', 8000, 400),
      item('c', 'v1', 8000, 500),
      item('d', 'v1', 16000, 600),
    ];
    const leadIn = leadInFor(voiceItems, 0, 1.5);
    expect(leadIn).toHaveLength(8000);
    expect(Array.from(leadIn)).toEqual(Array.from((voiceItems[2] as CorpusItem).samples));
    expect(leadInFor(voiceItems, 2, 1.5)).toEqual((voiceItems[0] as CorpusItem).samples);
    expect(leadInFor(voiceItems, 1, 20)).toHaveLength(0);
    expect(leadInFor([item('a', 'v1', 8000, 300), item('b', 'v1', 8000, 400)], 0, 0.25)).toHaveLength(2000);
  });

  it('puts the lead-in before the item’s own samples and says how long it is; labels and duration stay the item’s', () => {
    const voiceItems = [item('a', 'v1', 8000, 300), item('b', 'v1', 8000, 400), item('c', 'v2', 8000, 500)];
    const out = makeVariant(voiceItems, 'warm20');
    const first = out[0] as CorpusItem;
    expect(first.leadInSeconds).toBe(1);
    expect(first.samples).toHaveLength(16000);
    expect(Array.from(first.samples.subarray(8000))).toEqual(Array.from((voiceItems[0] as CorpusItem).samples));
    expect(Array.from(first.samples.subarray(0, 8000))).toEqual(Array.from((voiceItems[1] as CorpusItem).samples));
    expect(first.labels).toEqual((voiceItems[0] as CorpusItem).labels);
    expect(first.duration).toBe(1);
    expect((out[2] as CorpusItem).leadInSeconds).toBe(0);
    expect(MIC_VARIANTS).toContain('warm20');
  });
});

describe('fast130: fast speech by WSOLA time-compression', () => {
  /** Frequency of a signal from its upward zero crossings, in Hz. */
  const frequency = (x: Float32Array, rate: number) => {
    const crossings: number[] = [];
    for (let n = 1; n < x.length; n++) if ((x[n - 1] as number) < 0 && (x[n] as number) >= 0) crossings.push(n);
    return ((crossings.length - 1) * rate) / ((crossings.at(-1) as number) - (crossings[0] as number));
  };
  const rms = (x: Float32Array) => Math.sqrt(x.reduce((sum, v) => sum + v * v, 0) / x.length);

  it('shortens a tone by the tempo and keeps its pitch and level', () => {
    for (const rate of [8000, 16000, 48000]) {
      const input = tone(rate, 210, 1);
      const out = timeStretch(input, rate, 1.3).samples;
      expect(out.length).toBe(Math.round(rate / 1.3));
      // Away from the first half frame (no frame before it):
      const body = out.subarray(Math.round(0.03 * rate), out.length - Math.round(0.03 * rate));
      expect(frequency(body, rate)).toBeCloseTo(210, 0);
      expect(rms(body)).toBeCloseTo(Math.SQRT1_2, 1);
    }
  });

  it('keeps a pulse train’s period (a voice’s pitch) instead of resampling it', () => {
    const rate = 16000;
    const period = 100; // 160 Hz
    const input = Float32Array.from({ length: rate }, (_, n) => (n % period === 0 ? 1 : 0));
    const out = timeStretch(input, rate, 1.3).samples;
    const pulses: number[] = [];
    for (let n = 1000; n < out.length - 1000; n++) if ((out[n] as number) > 0.5) pulses.push(n);
    const gaps = pulses.slice(1).map((p, k) => p - (pulses[k] as number));
    expect(gaps.length).toBeGreaterThan(50);
    // Where two frames overlap, a pulse may sit one frame's shift off; the typical gap is the period.
    const sorted = [...gaps].sort((a, b) => a - b);
    expect(sorted[sorted.length >> 1]).toBe(period);
  });

  it('moves an event by at most the search range (8 ms), and its time map says where it went (within 3 ms)', () => {
    const rate = 16000;
    for (const at of [5000, 8000, 9000, 12000, 15000]) {
      const input = new Float32Array(20000);
      for (let n = 4800; n < 11200; n += 100) input[n] = 0.3; // a voice-like pulse train, 0.3–0.7 s
      input[at] = (input[at] as number) + 1;
      const stretched = timeStretch(input, rate, 1.3);
      const out = stretched.samples;
      let peak = 0;
      for (let n = 1; n < out.length; n++) if (Math.abs(out[n] as number) > Math.abs(out[peak] as number)) peak = n;
      expect(Math.abs(peak - at / 1.3)).toBeLessThanOrEqual(0.008 * rate);
      expect(Math.abs(peak - stretchedTime(stretched, at / rate, rate, 1.3) * rate)).toBeLessThanOrEqual(0.003 * rate);
    }
  });

  it('is deterministic, rejects a tempo ≤ 0, and compresses the labels and the duration by the tempo', () => {
    const input = tone(16000, 300, 1);
    expect(timeStretch(input, 16000, 1.3).samples).toEqual(timeStretch(input, 16000, 1.3).samples);
    expect(() => timeStretch(input, 16000, 0)).toThrow(RangeError);
    const items = [item('a', 'v1', 16000, 300)];
    const out = makeVariant(items, 'fast130')[0] as CorpusItem;
    expect(out.samples.length).toBe(Math.round(16000 / 1.3));
    expect(out.duration).toBeCloseTo(1 / 1.3, 9);
    // The labels go through the frames' time map: from 0 to the new duration, in order, each within 8 ms of t / 1.3.
    const original = (items[0] as CorpusItem).labels;
    expect(out.labels[0]?.start).toBe(0);
    expect(out.labels.at(-1)?.end).toBeCloseTo(1 / 1.3, 9);
    out.labels.forEach((l, k) => {
      expect(l.end).toBeGreaterThan(l.start);
      expect(Math.abs(l.start - (original[k] as PhoneInterval).start / 1.3)).toBeLessThanOrEqual(0.008);
      if (k > 0) expect(l.start).toBe((out.labels[k - 1] as PhoneInterval).end);
    });
    expect(MIC_VARIANTS).toContain('fast130');
  });
});
