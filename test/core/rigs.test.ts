import { describe, expect, it } from 'vitest';
import {
  ARKIT_RIG,
  OCULUS_RIG,
  RIGS,
  RIG_NAMES,
  VRM_RIG,
  applyRig,
  evaluateChannel,
  resolveRig,
  rigChannels,
  type LipWeights,
  type RigChannelMapping,
  type RigMapping,
} from '../../src/core/index.js';

const rest: LipWeights = { kiss: 0, lipsClosed: 0, mouthOpen: 0 };
const open: LipWeights = { kiss: 0, lipsClosed: 0, mouthOpen: 1 };
const kiss: LipWeights = { kiss: 1, lipsClosed: 0, mouthOpen: 0 };
const pressed: LipWeights = { kiss: 0, lipsClosed: 1, mouthOpen: 0 };

/** The channel of `rig` with the largest value for `weights`. */
function strongest(weights: LipWeights, rig: RigMapping): string {
  const values = applyRig(weights, rig, {});
  return Object.entries(values).sort((a, b) => b[1] - a[1])[0]?.[0] ?? '';
}

describe('rig tables', () => {
  it('names the four built-in rigs', () => {
    expect(RIG_NAMES).toEqual(['paper', 'arkit', 'oculus', 'vrm']);
  });

  it('every table entry is a finite clamped-linear mapping', () => {
    for (const name of RIG_NAMES) {
      expect(resolveRig(name)).toBe(RIGS[name]);
      expect(rigChannels(name).length).toBeGreaterThan(0);
    }
  });

  it('oculus has exactly the 15 OVR visemes', () => {
    expect(rigChannels('oculus').sort()).toEqual(
      [
        'viseme_sil',
        'viseme_PP',
        'viseme_FF',
        'viseme_TH',
        'viseme_DD',
        'viseme_kk',
        'viseme_CH',
        'viseme_SS',
        'viseme_nn',
        'viseme_RR',
        'viseme_aa',
        'viseme_E',
        'viseme_I',
        'viseme_O',
        'viseme_U',
      ].sort(),
    );
  });

  it('vrm has the five mouth presets', () => {
    expect(rigChannels(VRM_RIG)).toEqual(['aa', 'ih', 'ou', 'ee', 'oh']);
  });

  it('arkit drives the named mouth shapes', () => {
    for (const name of ['jawOpen', 'mouthClose', 'mouthFunnel', 'mouthPucker', 'mouthPressLeft', 'mouthPressRight']) {
      expect(rigChannels(ARKIT_RIG)).toContain(name);
    }
  });
});

describe('applyRig', () => {
  it('paper is the identity', () => {
    expect(applyRig({ kiss: 0.2, lipsClosed: 0.5, mouthOpen: 0.9 }, 'paper')).toEqual({
      kiss: 0.2,
      lipsClosed: 0.5,
      mouthOpen: 0.9,
    });
  });

  it('each of the three shapes lands on the channel that looks like it', () => {
    expect(strongest(open, ARKIT_RIG)).toBe('jawOpen');
    expect(strongest(kiss, ARKIT_RIG)).toBe('mouthPucker');
    expect(['mouthPressLeft', 'mouthPressRight']).toContain(strongest(pressed, ARKIT_RIG));
    expect(strongest(open, OCULUS_RIG)).toBe('viseme_aa');
    expect(strongest(kiss, OCULUS_RIG)).toBe('viseme_U');
    expect(strongest(pressed, OCULUS_RIG)).toBe('viseme_SS');
    expect(strongest(open, VRM_RIG)).toBe('aa');
    expect(strongest(kiss, VRM_RIG)).toBe('ou');
    expect(strongest(rest, OCULUS_RIG)).toBe('viseme_sil');
  });

  it('rest gives silence only', () => {
    const values = applyRig(rest, 'oculus');
    expect(values['viseme_sil']).toBe(1);
    for (const [name, value] of Object.entries(values)) if (name !== 'viseme_sil') expect(value).toBe(0);
    for (const name of ['paper', 'arkit', 'vrm'] as const) {
      for (const value of Object.values(applyRig(rest, name))) expect(value).toBe(0);
    }
  });

  it('clamps to [0, 1], maps NaN and out-of-range weights safely', () => {
    const wild: LipWeights = { kiss: Number.NaN, lipsClosed: 7, mouthOpen: -3 };
    for (const name of RIG_NAMES) {
      for (const value of Object.values(applyRig(wild, name))) {
        expect(Number.isNaN(value)).toBe(false);
        expect(value).toBeGreaterThanOrEqual(0);
        expect(value).toBeLessThanOrEqual(1);
      }
    }
    expect(applyRig(wild, 'paper')).toEqual({ kiss: 0, lipsClosed: 1, mouthOpen: 0 });
  });

  it('stays in [0, 1] over a grid of weights for every table', () => {
    const out: Record<string, number> = {};
    let low = Infinity;
    let high = -Infinity;
    for (let k = 0; k <= 4; k++)
      for (let l = 0; l <= 4; l++)
        for (let m = 0; m <= 4; m++) {
          for (const name of RIG_NAMES) {
            applyRig({ kiss: k / 4, lipsClosed: l / 4, mouthOpen: m / 4 }, name, out);
            for (const value of Object.values(out)) {
              low = Math.min(low, value);
              high = Math.max(high, value);
            }
          }
        }
    expect(low).toBe(0);
    expect(high).toBe(1);
  });

  it('evaluates a custom mapping and reuses the out object', () => {
    const custom = { Jaw: { mouthOpen: 0.5, bias: 0.1 }, Smile: { kiss: -1, bias: 1 } } as const;
    const out: Record<string, number> = {};
    expect(applyRig({ kiss: 0.25, lipsClosed: 0, mouthOpen: 1 }, custom, out)).toBe(out);
    expect(out['Jaw']).toBeCloseTo(0.6, 12);
    expect(out['Smile']).toBeCloseTo(0.75, 12);
    expect(evaluateChannel({ bias: 2 }, rest)).toBe(1);
  });

  it('matches the documented ARKit example', () => {
    expect(applyRig(open, 'arkit')['jawOpen']).toBeCloseTo(0.7, 12);
  });
});

describe('resolveRig errors', () => {
  it('rejects an unknown name with a prefixed message', () => {
    expect(() => resolveRig('blender' as never)).toThrow(/^lipsync-live: unknown rig "blender"; expected one of paper/);
  });

  it('rejects malformed mappings', () => {
    expect(() => resolveRig(null as never)).toThrow(/^lipsync-live: a rig must be/);
    expect(() => resolveRig({ jaw: 1 } as never)).toThrow(/^lipsync-live: rig channel "jaw" must be an object/);
    expect(() => resolveRig({ jaw: { open: 1 } } as never)).toThrow(/unknown key "open"/);
    expect(() => resolveRig({ jaw: { mouthOpen: Number.NaN } })).toThrow(/must be a finite number, got NaN/);
  });

  it('does not treat inherited object keys as rig names', () => {
    expect(() => resolveRig('toString' as never)).toThrow(/unknown rig/);
  });
});

describe('the vowel channels (issue 14)', () => {
  const vowel = (name: 'a' | 'i' | 'u' | 'e' | 'o', level = 1) => ({
    kiss: name === 'u' || name === 'o' ? 0.6 : 0,
    lipsClosed: 0,
    mouthOpen: name === 'a' ? 0.9 : 0.3,
    vowels: { a: 0, i: 0, u: 0, e: 0, o: 0, [name]: level },
  });

  it('drive the five VRM expressions and the five Oculus vowel visemes one to one', () => {
    const pairs = [
      ['a', 'aa', 'viseme_aa'],
      ['i', 'ih', 'viseme_I'],
      ['u', 'ou', 'viseme_U'],
      ['e', 'ee', 'viseme_E'],
      ['o', 'oh', 'viseme_O'],
    ] as const;
    for (const [name, vrm, oculus] of pairs) {
      const values = applyRig(vowel(name, 0.8), 'vrm', {});
      expect(values).toEqual({ aa: 0, ih: 0, ou: 0, ee: 0, oh: 0, [vrm]: 0.8 });
      const visemes = applyRig(vowel(name, 0.8), 'oculus', {});
      expect(visemes[oculus]).toBe(0.8);
      for (const other of pairs) if (other[2] !== oculus) expect(visemes[other[2]]).toBe(0);
    }
  });

  it('spread ARKit’s mouth for /i e/ (mouthStretch*, mouthSmile*) and tell a funnelled /o/ from a puckered /u/', () => {
    const i = applyRig(vowel('i'), 'arkit', {});
    const e = applyRig(vowel('e'), 'arkit', {});
    const o = applyRig(vowel('o'), 'arkit', {});
    const u = applyRig(vowel('u'), 'arkit', {});
    for (const side of ['Left', 'Right']) {
      expect(i[`mouthStretch${side}`]).toBeGreaterThan(e[`mouthStretch${side}`] as number);
      expect(e[`mouthStretch${side}`]).toBeGreaterThan(0);
      expect(i[`mouthSmile${side}`]).toBeGreaterThan(0);
      expect(o[`mouthStretch${side}`]).toBe(0);
    }
    expect(o.mouthFunnel).toBeGreaterThan(o.mouthPucker as number);
    expect(u.mouthPucker).toBeGreaterThan(u.mouthFunnel as number);
  });

  it('fall back to the linear mix of the three weights on frames without vowel weights (the paper model)', () => {
    // Without `vowels`, VRM aa is the old mouthOpen − 0.6·kiss: a paper-preset mouth still opens.
    expect(evaluateChannel(VRM_RIG.aa, open)).toBe(1);
    expect(evaluateChannel(VRM_RIG.ou, kiss)).toBe(0.9);
    expect(evaluateChannel(OCULUS_RIG.viseme_aa, open)).toBe(1);
    expect(applyRig(open, 'arkit', {}).mouthSmileLeft).toBe(0);
    // With vowel weights the same frame follows them instead.
    expect(evaluateChannel(VRM_RIG.aa, { ...open, vowels: { a: 0.25, i: 0, u: 0, e: 0, o: 0 } })).toBe(0.25);
    expect(evaluateChannel(ARKIT_RIG.jawOpen, { ...open, vowels: { a: 0, i: 1, u: 0, e: 0, o: 0 } })).toBe(0.7);
  });

  it('are validated: vowel keys are numbers, withoutVowels holds no vowels, unknown keys are refused', () => {
    expect(resolveRig({ jaw: { a: 1, o: 0.5, withoutVowels: { mouthOpen: 1 } } })).toBeDefined();
    expect(() => resolveRig({ jaw: { a: 'x' as unknown as number } })).toThrow(
      /^lipsync-live: rig channel "jaw" key "a" must be a finite number/,
    );
    expect(() => resolveRig({ jaw: { withoutVowels: { a: 1 } } })).toThrow(/withoutVowels .* cannot use "a"/);
    expect(() => resolveRig({ jaw: { y: 1 } as unknown as RigChannelMapping })).toThrow(
      /unknown key "y"; expected kiss, lipsClosed, mouthOpen, bias, the vowels a i u e o or withoutVowels/,
    );
  });
});
