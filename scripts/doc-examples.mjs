// Keeps the CLI examples in docs/cli.md and README.md true: every line "`lipsync analyze ARGS`…" (or
// "`PRODUCER ARGS | lipsync analyze - ARGS`…", the producer's output piped in) is followed by a fenced block holding
// that command's standard output. `node scripts/doc-examples.mjs` rewrites the blocks from the
// built CLI (run `npm run build` first); `--check` exits 1, naming the first stale command, when a block differs.
import { execFileSync } from 'node:child_process';
import { readFileSync, writeFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { join } from 'node:path';

const root = fileURLToPath(new URL('..', import.meta.url));
const cli = join(root, 'dist/cli/main.js');
const check = process.argv.includes('--check');
const DOCS = ['docs/cli.md', 'README.md'];

let stale = null;
let commands = 0;
for (const doc of DOCS) {
  const lines = readFileSync(join(root, doc), 'utf8').split('\n');
  let changed = false;
  for (let i = 0; i < lines.length; i++) {
    // `lipsync analyze ARGS`, or `PRODUCER ARGS | lipsync analyze - ARGS` (the producer's output on stdin).
    const command = /^`(?:([^`|]+) \| )?lipsync (analyze [^`]+)`/.exec(lines[i]);
    if (!command) continue;
    const input = command[1]
      ? execFileSync(command[1].split(' ')[0], command[1].split(' ').slice(1), { cwd: root })
      : undefined;
    const open = lines.findIndex((line, at) => at > i && line.startsWith('```'));
    const close = lines.findIndex((line, at) => at > open && line === '```');
    if (open < 0 || close < 0) throw new Error(`${doc}: no code block after line ${i + 1}`);
    const args = command[2].split(' ');
    const output = execFileSync(process.execPath, [cli, ...args], { cwd: root, encoding: 'utf8', input });
    const fresh = output.replace(/\n$/, '').split('\n');
    const current = lines.slice(open + 1, close);
    commands++;
    if (current.join('\n') !== fresh.join('\n')) {
      stale ??= `${doc}: ${command[0].slice(1, -1)}`;
      changed = true;
      lines.splice(open + 1, close - open - 1, ...fresh);
    }
    i = open + 1 + fresh.length;
  }
  if (changed && !check) writeFileSync(join(root, doc), lines.join('\n'));
}
if (check) {
  if (stale) {
    process.stderr.write(`doc-examples: stale at "${stale}"; run: npm run build && node scripts/doc-examples.mjs\n`);
    process.exit(1);
  }
  process.stdout.write(`doc-examples: ${commands} examples in ${DOCS.join(' and ')} match the CLI\n`);
} else {
  process.stdout.write(
    `doc-examples: ${commands} examples checked, ${stale ? 'rewrote the stale ones' : 'all current'}\n`,
  );
}
