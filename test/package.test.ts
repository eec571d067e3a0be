import { execFileSync } from 'node:child_process';
import { mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { afterAll, describe, expect, it } from 'vitest';

const root = new URL('../', import.meta.url).pathname;
const pkg = JSON.parse(readFileSync(join(root, 'package.json'), 'utf8')) as {
  name: string;
  exports: Record<string, { types?: string; default?: string } | string>;
  peerDependencies?: Record<string, string>;
};
const scratch = mkdtempSync(join(tmpdir(), 'lipsync-pack-'));
const npm = (args: string[], cwd: string) =>
  execFileSync('npm', args, {
    cwd,
    encoding: 'utf8',
    stdio: ['ignore', 'pipe', 'pipe'],
    env: { ...process.env, npm_config_fund: 'false', npm_config_audit: 'false' },
  });

afterAll(() => rmSync(scratch, { recursive: true, force: true }));

describe('the packed tarball', () => {
  it('installs into a scratch project and every entry point imports (., dsp, web, three, cli, formats)', () => {
    const packed = JSON.parse(npm(['pack', '--json', '--pack-destination', scratch], root)) as {
      filename: string;
      files: { path: string }[];
    }[];
    const info = packed[0];
    expect(info).toBeDefined();
    const files = info?.files.map((f) => f.path) ?? [];
    expect(files.some((f) => f.startsWith('src/') || f.startsWith('test/'))).toBe(false);
    expect(files).toContain('dist/core/index.js');
    // Source maps would point to src/*.ts, which is not shipped.
    expect(files.filter((f) => f.endsWith('.map'))).toEqual([]);
    // Nothing shipped imports a bare specifier a browser cannot resolve without a bundler: only the optional peers
    // (three, for lipsync-live/three) and, in the Node-only CLI, Node built-ins and its decoders.
    const bare = new Set<string>();
    for (const file of files.filter((f) => f.endsWith('.js') && !f.startsWith('dist/cli/'))) {
      const code = readFileSync(join(root, file), 'utf8');
      for (const match of code.matchAll(/(?:^|[;\n])\s*(?:import|export)\b[^'"]*?from\s*['"]([^'"./][^'"]*)['"]/g))
        bare.add(match[1] as string);
    }
    expect([...bare].filter((name) => name !== 'three' && !name.startsWith('three/'))).toEqual([]);

    writeFileSync(join(scratch, 'package.json'), JSON.stringify({ name: 'scratch', private: true, type: 'module' }));
    const peers = Object.keys(pkg.peerDependencies ?? {}).map((name) => {
      const installed = JSON.parse(readFileSync(join(root, 'node_modules', name, 'package.json'), 'utf8')) as {
        version: string;
      };
      return `${name}@${installed.version}`;
    });
    npm(['install', '--prefer-offline', '--no-save', join(scratch, info?.filename ?? ''), ...peers], scratch);

    const entries = Object.entries(pkg.exports).filter(([key]) => key !== './package.json');
    expect(entries.length).toBeGreaterThanOrEqual(1);
    for (const [key, target] of entries) {
      expect(typeof target === 'object' && Object.keys(target)[0]).toBe('types');
      const specifier = key === '.' ? pkg.name : `${pkg.name}/${key.slice(2)}`;
      const script = `const m = await import(${JSON.stringify(specifier)}); const names = Object.keys(m); if (names.length === 0) throw new Error('no exports'); console.log(names.length);`;
      const out = execFileSync(process.execPath, ['--input-type=module', '-e', script], {
        cwd: scratch,
        encoding: 'utf8',
      });
      expect(Number(out.trim()), specifier).toBeGreaterThan(0);
    }

    expect(entries.map(([key]) => key)).toEqual(expect.arrayContaining(['.', './dsp', './web', './three', './cli']));

    // The public surface: the building blocks are in lipsync-live/dsp and not in the main entry; internals are
    // nowhere (neither exported nor in the declarations, which stripInternal leaves out).
    const surface = `const core = await import('${pkg.name}'); const dsp = await import('${pkg.name}/dsp'); const web = await import('${pkg.name}/web'); console.log(JSON.stringify({ core: Object.keys(core), dsp: Object.keys(dsp), web: Object.keys(web) }));`;
    const names = JSON.parse(
      execFileSync(process.execPath, ['--input-type=module', '-e', surface], { cwd: scratch, encoding: 'utf8' }),
    ) as { core: string[]; dsp: string[]; web: string[] };
    const building = ['RealFft', 'blackmanWindow', 'SpectrumAnalyser', 'bandEnergies', 'PaperModel', 'DefaultModel'];
    expect(names.dsp).toEqual(expect.arrayContaining([...building, 'VocalTractEstimator', 'paperRules']));
    expect(names.core.filter((name) => building.includes(name))).toEqual([]);
    for (const internal of ['windowRing', 'assertFftSize', 'TypedEmitter', 'PROCESSOR_NAME']) {
      expect([...names.core, ...names.dsp, ...names.web]).not.toContain(internal);
    }
    const declarations = files.filter((f) => f.endsWith('.d.ts'));
    expect(declarations).toContain('dist/core/dsp.d.ts');
    for (const file of declarations) {
      expect(readFileSync(join(root, file), 'utf8'), file).not.toContain('@internal');
    }

    writeFileSync(
      join(scratch, 'consumer.ts'),
      [
        `import { analyzeBuffer, type LipSyncFrame } from '${pkg.name}';`,
        `import { RealFft, blackmanWindow } from '${pkg.name}/dsp';`,
        `import { createLipSync } from '${pkg.name}/web';`,
        `import { decodeWavBuffer } from '${pkg.name}/cli';`,
        `import * as formats from '${pkg.name}/formats';`,
        `import { createHead } from '${pkg.name}/three';`,
        `const frames: LipSyncFrame[] = analyzeBuffer(new Float32Array(4800), 48000);`,
        `export const open: number = frames[0]?.mouthOpen ?? 0;`,
        `export const size: number = new RealFft(1024).size + blackmanWindow(16).length;`,
        `export const used = [createLipSync, decodeWavBuffer, formats, createHead];`,
        '',
      ].join('\n'),
    );
    execFileSync(
      process.execPath,
      [
        join(root, 'node_modules/typescript/bin/tsc'),
        '--noEmit',
        '--strict',
        '--module',
        'nodenext',
        '--moduleResolution',
        'nodenext',
        '--skipLibCheck',
        'consumer.ts',
      ],
      { cwd: scratch, encoding: 'utf8' },
    );
  }, 180_000);

  it('is built by npm pack itself (prepack), so a publish never ships a stale or missing dist/', () => {
    const scripts = (pkg as { scripts?: Record<string, string> }).scripts ?? {};
    expect(scripts['prepack']).toBe('npm run build');
  });
});
