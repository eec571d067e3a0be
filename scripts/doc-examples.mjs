// Keeps the CLI examples in docs/cli.md true: every line "`lipsync analyze ARGS`…" is followed by a fenced block
// holding that command's standard output. `node scripts/doc-examples.mjs` rewrites the blocks from the built CLI
// (run `npm run build` first); `--check` exits 1, naming the first stale command, when a block differs.
import { execFileSync } from 'node:child_process';
import { readFileSync, writeFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { join } from 'node:path';

const root = fileURLToPath(new URL('..', import.meta.url));
const doc = join(root, 'docs/cli.md');
const cli = join(root, 'dist/cli/main.js');
const check = process.argv.includes('--check');

const lines = readFileSync(doc, 'utf8').split('\n');
let stale = null;
let commands = 0;
for (let i = 0; i < lines.length; i++) {
  const command = /^`lipsync (analyze [^`]+)`/.exec(lines[i]);
  if (!command) continue;
  const open = lines.findIndex((line, at) => at > i && line.startsWith('```'));
  const close = lines.findIndex((line, at) => at > open && line === '```');
  if (open < 0 || close < 0) throw new Error(`docs/cli.md: no code block after line ${i + 1}`);
  const args = command[1].split(' ');
  const output = execFileSync(process.execPath, [cli, ...args], { cwd: root, encoding: 'utf8' });
  const fresh = output.replace(/\n$/, '').split('\n');
  const current = lines.slice(open + 1, close);
  commands++;
  if (current.join('\n') !== fresh.join('\n')) {
    stale ??= `lipsync ${command[1]}`;
    lines.splice(open + 1, close - open - 1, ...fresh);
  }
  i = open + 1 + fresh.length;
}
if (check) {
  if (stale) {
    process.stderr.write(
      `doc-examples: docs/cli.md is stale at "${stale}"; run: npm run build && node scripts/doc-examples.mjs\n`,
    );
    process.exit(1);
  }
  process.stdout.write(`doc-examples: ${commands} examples in docs/cli.md match the CLI\n`);
} else {
  writeFileSync(doc, lines.join('\n'));
  process.stdout.write(
    `doc-examples: ${commands} examples checked, ${stale ? 'rewrote the stale ones' : 'all current'}\n`,
  );
}
