import type { Job, JobResult } from './job.js';

/** Receives what happens in a batch; one implementation per kind of stderr. */
export interface Reporter {
  /** The batch starts with this many jobs on this many threads. */
  start(jobs: readonly Job[], threads: number): void;
  /** Job `index` has read `fraction` (0 … 1) of its input. */
  progress(index: number, fraction: number): void;
  /** Job `index` ended. */
  done(index: number, result: JobResult): void;
  /** A failure found before any job ran (missing input, folder without audio). */
  failure(message: string): void;
  /** The batch is over. */
  finish(succeeded: number, failed: number): void;
}

type Write = (text: string) => void;

/** Plain stderr: only failure lines, one per failed input. Used with `--quiet` and when stderr is not a terminal. */
export class PlainReporter implements Reporter {
  /** @param write - Writes to stderr. */
  constructor(private readonly write: Write) {}
  start(): void {}
  progress(): void {}
  done(_index: number, result: JobResult): void {
    if (!result.ok) this.write(result.message + '\n');
  }
  failure(message: string): void {
    this.write(message + '\n');
  }
  finish(): void {}
}

/** Least interval between two progress events of one job in `--machine-readable` mode, in ms. */
const MACHINE_PROGRESS_INTERVAL_MS = 200;

/**
 * `--machine-readable`: one JSON object per line on stderr: `start` `{files, threads}`, `progress`
 * `{file, index, progress}` (0 … 1, at most every 200 ms per file), `success` `{file, index, output,
 * duration}` (output `null` for stdout), `failure` `{file?, index?, message}`, `done` `{succeeded, failed}`.
 */
export class MachineReporter implements Reporter {
  private jobs: readonly Job[] = [];
  private lastProgress = new Map<number, number>();

  /** @param write - Writes to stderr. */
  constructor(private readonly write: Write) {}

  private event(value: object): void {
    this.write(JSON.stringify(value) + '\n');
  }

  start(jobs: readonly Job[], threads: number): void {
    this.jobs = jobs;
    this.event({ type: 'start', files: jobs.length, threads });
  }

  progress(index: number, fraction: number): void {
    const now = Date.now();
    if (fraction < 1 && now - (this.lastProgress.get(index) ?? 0) < MACHINE_PROGRESS_INTERVAL_MS) return;
    this.lastProgress.set(index, now);
    this.event({ type: 'progress', file: this.jobs[index]?.input, index, progress: Number(fraction.toFixed(4)) });
  }

  done(index: number, result: JobResult): void {
    const file = this.jobs[index]?.input;
    if (result.ok) this.event({ type: 'success', file, index, output: result.output, duration: result.duration });
    else this.event({ type: 'failure', file, index, message: result.message });
  }

  failure(message: string): void {
    this.event({ type: 'failure', message });
  }

  finish(succeeded: number, failed: number): void {
    this.event({ type: 'done', succeeded, failed });
  }
}

/** Least interval between two redraws of the progress bar, in ms. */
const BAR_REDRAW_INTERVAL_MS = 100;
const BAR_WIDTH = 30;

/** A one-line progress bar redrawn in place on a terminal's stderr; failure lines scroll above it. */
export class BarReporter implements Reporter {
  private fractions: number[] = [];
  private finished = 0;
  private lastDraw = 0;
  private shown = false;

  /**
   * @param write - Writes to stderr (a TTY).
   * @param columns - Terminal width in characters.
   */
  constructor(
    private readonly write: Write,
    private readonly columns: number,
  ) {}

  start(jobs: readonly Job[]): void {
    this.fractions = jobs.map(() => 0);
    this.draw(true);
  }

  progress(index: number, fraction: number): void {
    this.fractions[index] = fraction;
    this.draw(false);
  }

  done(index: number, result: JobResult): void {
    this.fractions[index] = 1;
    this.finished++;
    if (!result.ok) this.failure(result.message);
    this.draw(true);
  }

  failure(message: string): void {
    this.clear();
    this.write(message + '\n');
    this.draw(true);
  }

  finish(succeeded: number, failed: number): void {
    this.clear();
    this.write(`lipsync-live: ${succeeded} done, ${failed} failed\n`);
  }

  private clear(): void {
    if (this.shown) this.write('\r\x1b[2K');
    this.shown = false;
  }

  private draw(force: boolean): void {
    const now = Date.now();
    if (!force && now - this.lastDraw < BAR_REDRAW_INTERVAL_MS) return;
    if (this.fractions.length === 0) return;
    this.lastDraw = now;
    const total = this.fractions.reduce((sum, value) => sum + value, 0) / this.fractions.length;
    const filled = Math.round(total * BAR_WIDTH);
    const line = `[${'#'.repeat(filled)}${'-'.repeat(BAR_WIDTH - filled)}] ${(total * 100).toFixed(0).padStart(3)}%  ${this.finished}/${this.fractions.length} files`;
    this.write('\r\x1b[2K' + line.slice(0, Math.max(10, this.columns - 1)));
    this.shown = true;
  }
}
