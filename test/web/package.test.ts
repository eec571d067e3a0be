import { existsSync, readFileSync } from 'node:fs';
import { describe, expect, it } from 'vitest';

const root = new URL('../../', import.meta.url);
const worklet = new URL('dist/web/lipsync.worklet.js', root);

describe('the built web entry (npm run build)', () => {
  it('exports lipsync-live/web with its types first', () => {
    const pkg = JSON.parse(readFileSync(new URL('package.json', root), 'utf8')) as {
      exports: Record<string, Record<string, string> | string>;
    };
    const web = pkg.exports['./web'] as Record<string, string>;
    expect(Object.keys(web)[0]).toBe('types');
    expect(web).toEqual({ types: './dist/web/index.d.ts', default: './dist/web/index.js' });
  });

  it('bundles the worklet self-contained: no imports left, fft.js inside, the processor registered', () => {
    expect(existsSync(worklet), 'run `npm run build` first').toBe(true);
    const code = readFileSync(worklet, 'utf8');
    expect(code).not.toMatch(/^\s*import\s/m);
    expect(code).not.toMatch(/\brequire\(/);
    expect(code).toContain('registerProcessor(');
    expect(code).toContain('"lipsync-live"');
    expect(code).toMatch(/realTransform/);
  });

  it('resolves lipsync-live/web by name and imports without touching the DOM', async () => {
    // A computed specifier, so that type-checking does not depend on a build having run.
    const specifier = ['lipsync-live', 'web'].join('/');
    const web = (await import(specifier)) as typeof import('../../src/web/index.js');
    expect(typeof web.createLipSync).toBe('function');
    expect(typeof web.connectMicrophone).toBe('function');
    expect(web.DEFAULT_WORKLET_HOP).toBeLessThanOrEqual(256);
    expect(web.DEFAULT_VISUAL_LEAD_MS).toBe(50);
    expect(String(web.defaultWorkletUrl())).toMatch(/dist\/web\/lipsync\.worklet\.js$/);
  });
});
