import { mkdirSync, mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';
import ts from 'typescript';
import { describe, expect, it } from 'vitest';

const root = fileURLToPath(new URL('../../', import.meta.url));

/** What the examples take from the reader's page, declared so that only the library's API is checked. */
const PAGE_DECLARATIONS = `
declare const status: HTMLElement;
declare const startButton: HTMLButtonElement;
declare const avatar: { setMouth(shape: { open: number; round: number; pressed: number }): void };
export {};
`;

describe('docs/web.md', () => {
  it('its code examples type-check against the library', () => {
    const markdown = readFileSync(join(root, 'docs/web.md'), 'utf8');
    const blocks = [...markdown.matchAll(/```js\n([\s\S]*?)```/g)].map((match) => match[1] as string);
    // The streaming section's page is examples/streaming/main.js verbatim, which streaming-example.test.ts runs.
    const examples = blocks.filter(
      (block) => block.includes("from 'lipsync-live/web'") && !block.includes("from 'lipsync-live/three'"),
    );
    expect(examples.length).toBeGreaterThan(0);
    const quickStart = examples[0] as string;
    expect(quickStart.trimEnd().split('\n').length).toBeLessThanOrEqual(15);
    mkdirSync(join(root, '.tmp'), { recursive: true });
    const directory = mkdtempSync(join(root, '.tmp', 'docs-'));
    try {
      const files = examples.map((example, i) => {
        const file = join(directory, `example-${i}.ts`);
        writeFileSync(file, example + PAGE_DECLARATIONS);
        return file;
      });
      const program = ts.createProgram(files, {
        target: ts.ScriptTarget.ES2022,
        module: ts.ModuleKind.ESNext,
        moduleResolution: ts.ModuleResolutionKind.Bundler,
        lib: ['lib.es2022.d.ts', 'lib.dom.d.ts'],
        types: [],
        strict: true,
        noEmit: true,
        skipLibCheck: true,
        baseUrl: root,
        paths: { 'lipsync-live/web': ['src/web/index.ts'] },
      });
      const diagnostics = ts
        .getPreEmitDiagnostics(program)
        .map((diagnostic) => ts.flattenDiagnosticMessageText(diagnostic.messageText, '\n'));
      expect(diagnostics).toEqual([]);
    } finally {
      rmSync(directory, { recursive: true, force: true });
    }
  }, 60_000);
});
