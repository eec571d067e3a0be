import { readdirSync, readFileSync } from 'node:fs';
import { join, relative } from 'node:path';
import { describe, expect, it } from 'vitest';
import { CORE_ERROR_CODES, LipSyncError } from '../../src/core/index.js';
import { WEB_ERROR_CODES } from '../../src/web/errors.js';

const root = new URL('../../', import.meta.url).pathname;

function sourceFiles(dir: string): string[] {
  return readdirSync(dir, { withFileTypes: true }).flatMap((entry) => {
    const path = join(dir, entry.name);
    if (entry.isDirectory()) return sourceFiles(path);
    return entry.name.endsWith('.ts') ? [path] : [];
  });
}

/** The top-level arguments of the call whose `(` is at `open`, as source text (strings and templates skipped over). */
function callArguments(code: string, open: number): string[] {
  const args: string[] = [];
  let depth = 0;
  let start = open + 1;
  for (let i = open; i < code.length; i++) {
    const c = code[i] as string;
    if (c === "'" || c === '"' || c === '`') {
      // Skip the literal; a template's ${…} holds no top-level comma of this call.
      let j = i + 1;
      let braces = 0;
      while (j < code.length) {
        const d = code[j] as string;
        if (d === '\\') j++;
        else if (c === '`' && d === '$' && code[j + 1] === '{') braces++;
        else if (c === '`' && d === '}' && braces > 0) braces--;
        else if (d === c && braces === 0) break;
        j++;
      }
      i = j;
    } else if (c === '(' || c === '[' || c === '{') depth++;
    else if (c === ')' || c === ']' || c === '}') {
      depth--;
      if (depth === 0) {
        args.push(code.slice(start, i));
        break;
      }
    } else if (c === ',' && depth === 1) {
      args.push(code.slice(start, i));
      start = i + 1;
    }
  }
  return args.map((arg) => arg.trim()).filter((arg) => arg !== '');
}

interface Thrown {
  readonly where: string;
  readonly className: string;
  readonly code: string;
}

/** Every `new LipSyncError(…)` and `new LipSyncWebError(…)` in src/, with the code it carries. */
function thrownCodes(): Thrown[] {
  const found: Thrown[] = [];
  for (const file of sourceFiles(join(root, 'src'))) {
    const code = readFileSync(file, 'utf8');
    for (const match of code.matchAll(/new (LipSyncError|LipSyncWebError)\(/g)) {
      const open = (match.index ?? 0) + match[0].length - 1;
      const args = callArguments(code, open);
      const where = `${relative(root, file)}:${code.slice(0, open).split('\n').length}`;
      const className = match[1] as string;
      const second = args[1];
      if (second === undefined) {
        found.push({ where, className, code: className === 'LipSyncError' ? 'invalid-option' : '(none)' });
        continue;
      }
      const literal = /^'([a-z-]+)'$/.exec(second);
      found.push({ where, className, code: literal ? (literal[1] as string) : `(not a literal: ${second})` });
    }
  }
  return found;
}

describe('error codes', () => {
  const thrown = thrownCodes();
  const listed = new Set<string>([...CORE_ERROR_CODES, ...WEB_ERROR_CODES]);

  it('finds the library’s throws', () => {
    expect(thrown.length).toBeGreaterThan(30);
    expect(thrown.map((t) => t.code)).toContain('disposed');
  });

  it('lists every code the library throws, each as a string literal', () => {
    expect(thrown.filter((t) => !listed.has(t.code))).toEqual([]);
  });

  it('throws every code it lists (no stale entry)', () => {
    const used = new Set(thrown.map((t) => t.code));
    expect([...listed].filter((code) => !used.has(code))).toEqual([]);
  });

  it('keeps the core and web lists apart, each without repeats', () => {
    expect(new Set(CORE_ERROR_CODES).size).toBe(CORE_ERROR_CODES.length);
    expect(new Set(WEB_ERROR_CODES).size).toBe(WEB_ERROR_CODES.length);
    expect(CORE_ERROR_CODES.filter((code) => (WEB_ERROR_CODES as readonly string[]).includes(code))).toEqual([]);
  });

  it('gives LipSyncError the first core code by default', () => {
    expect(new LipSyncError('x').code).toBe(CORE_ERROR_CODES[0]);
  });
});
