// The README as a user reads it: its Node example runs as pasted against the built package, and its options table
// gives the values the presets really have.
import { execFileSync } from 'node:child_process';
import { mkdirSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { describe, expect, it } from 'vitest';
import { PRESETS } from '../src/core/index.js';

const root = new URL('../', import.meta.url).pathname;
const readme = readFileSync(join(root, 'README.md'), 'utf8');
const blocks = (language: string) =>
  [...readme.matchAll(new RegExp('```' + language + '\\n([\\s\\S]*?)```', 'g'))].map((match) => match[1] as string);

describe('README.md', () => {
  it('its Node example runs as pasted: the package by its own name, the bundled sample, CSV on stdout', () => {
    const example = blocks('js').find((block) => block.includes("from 'lipsync-live/cli'"));
    expect(example, 'a js block importing lipsync-live/cli').toBeDefined();
    // Inside the repository, `lipsync-live` resolves to the package itself (its exports, i.e. the built dist/).
    mkdirSync(join(root, '.tmp'), { recursive: true });
    const file = join(root, '.tmp', `readme-node-${process.pid}.mjs`);
    writeFileSync(file, example as string);
    try {
      const out = execFileSync(process.execPath, [file], { cwd: root, encoding: 'utf8' });
      const [summary, header, ...rows] = out.trimEnd().split('\n');
      const peak = Number(/^(\d+) frames; peak mouthOpen ([\d.]+)$/.exec(summary ?? '')?.[2]);
      expect(peak).toBeGreaterThan(0.5);
      expect(header).toBe('time,kiss,lipsClosed,mouthOpen');
      expect(rows.length).toBe(Math.ceil(1.6905625 * 30));
    } finally {
      rmSync(file, { force: true });
    }
  });

  it('its options table gives the default and paper presets as they are', () => {
    const table = readme.slice(readme.indexOf('| option | unit | with `default`'));
    const row = (option: string) => {
      const line = table.split('\n').find((text) => text.startsWith(`| \`${option}\` |`)) ?? '';
      return line.split('|').map((cell) => cell.trim());
    };
    expect(row('preset')[3]).toBe("`'default'`");
    for (const [option, key] of [
      ['sensitivity', 'sensitivity'],
      ['smoothing', 'smoothing'],
      ['frameRate', 'frameRate'],
    ] as const) {
      expect(Number.parseFloat(row(option)[3] ?? ''), option).toBe(PRESETS.default[key]);
      expect(Number.parseFloat(row(option)[4] ?? ''), option).toBe(PRESETS.paper[key]);
    }
    expect(row('vocalTract')[3]).toBe(`\`'${PRESETS.default.vocalTract}'\``);
    expect(Number(row('vocalTract')[4])).toBe(PRESETS.paper.vocalTract);
    expect(Number(row('fftSize')[4])).toBe(PRESETS.paper.fftSize);
    expect(row('bandEdges')[4]).toBe(`[${PRESETS.paper.bandEdges.join(', ')}]`);
  });
});

describe('README.md live quick start', () => {
  it('is examples/live-three/main.js verbatim (the consumer test runs that file)', () => {
    const example = readFileSync(join(root, 'examples/live-three/main.js'), 'utf8');
    const start = readme.indexOf('### Live quick start');
    const block = /```js\n([\s\S]*?)```/.exec(readme.slice(start))?.[1];
    expect(block).toBe(example);
  });
});
