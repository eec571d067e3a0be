import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { describe, expect, it } from 'vitest';
import { ROOT, runEvalScript } from '../helpers/eval-script.js';

const runVoices = (args: string[]) => runEvalScript('eval/real-voices.ts', args);

describe('npm run eval:voices (processes)', () => {
  it('refuses a bad command line with a prefixed message, its usage and exit code 2, before any work', () => {
    for (const [args, message] of [
      [['--bogus'], /^lipsync-live: unknown option --bogus /],
      [['--variants', 'orig,pink'], /^lipsync-live: unknown variant "pink" \(known: orig, dark, bright, tel\)\n/],
      [['--corpus'], /^lipsync-live: --corpus needs a value\n/],
    ] as const) {
      const run = runVoices([...args]);
      expect(run.status, args.join(' ')).toBe(2);
      expect(run.stderr).toMatch(message);
      expect(run.stderr).toMatch(/\nusage: npm run eval:voices -- /);
      expect(run.stderr).not.toMatch(/\n\s+at /);
      expect(run.stdout).toBe('');
    }
  });

  it('names a folder that is not a corpus and exits 1 without a stack trace', () => {
    const run = runVoices(['--corpus', join(ROOT, 'docs'), '--no-cue']);
    expect(run.status).toBe(1);
    expect(run.stderr).toMatch(/^lipsync-live: .*docs: no corpus\.json \(not a corpus folder\)\n$/);
    expect(run.stdout).toBe('');
  });

  it('prints the per-group table with the vowel column, fresh and after the warm20 lead-in', () => {
    const run = runVoices(['--corpus', join(ROOT, 'eval/corpus-real'), '--variants', 'orig', '--warm', '--no-cue']);
    expect(run.status, run.stderr).toBe(0);
    expect(run.stdout).toMatch(
      /\| variant \| group \| items \| open_r \| lag \| round_auc \| closure \| rest \| jitter \| vowel balanced \|/,
    );
    const items = (JSON.parse(readFileSync(join(ROOT, 'eval/corpus-real/corpus.json'), 'utf8')) as unknown[]).length;
    const all = run.stdout.split('\n').find((line) => line.startsWith(`| orig (warm) | all | ${items} |`));
    expect(all, run.stdout).toBeDefined();
    const cells = (all as string).split('|').map((cell) => cell.trim());
    // open_r and the vowel accuracy are numbers in [0, 1] (never NaN).
    for (const cell of [cells[4], cells[10]]) {
      expect(Number(cell)).toBeGreaterThan(0);
      expect(Number(cell)).toBeLessThanOrEqual(1);
    }
    // The wideband copies of the telephone prompts are a group of their own.
    expect(run.stdout).toMatch(/\| orig \(warm\) \| voice asterisk-allison-g722 \(en F, 16 kHz\) \| 8 \|/);
  });
});
