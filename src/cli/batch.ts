import { Worker } from 'node:worker_threads';
import type { Writable } from 'node:stream';
import { runJob, type Job, type JobResult, type JobSettings } from './job.js';
import type { Reporter } from './progress.js';
import type { WorkerReply, WorkerRequest } from './worker.js';

/** Counts of a finished batch. */
export interface BatchSummary {
  /** Jobs that wrote their output. */
  readonly succeeded: number;
  /** Jobs that failed. */
  readonly failed: number;
}

/**
 * Runs the jobs on `threads` threads: this one and `threads − 1` worker threads, reporting as they go.
 * Each thread takes the next job when it finishes one, so long and short files balance out; this thread
 * working too saves one worker's start-up, which is most of the time of a batch of short files.
 *
 * @param jobs - The jobs; a job with a `null` output writes to `stdout` (only ever the single job of a run).
 * @param settings - Analysis and format settings.
 * @param threads - Worker threads wanted (≥ 1); never more than there are jobs.
 * @param reporter - Receives progress and results.
 * @param stdout - Standard output.
 */
export async function runBatch(
  jobs: readonly Job[],
  settings: JobSettings,
  threads: number,
  reporter: Reporter,
  stdout: Writable,
): Promise<BatchSummary> {
  const count = Math.max(1, Math.min(threads, jobs.length));
  reporter.start(jobs, count);
  let succeeded = 0;
  let failed = 0;
  const record = (index: number, result: JobResult): void => {
    if (result.ok) succeeded++;
    else failed++;
    reporter.done(index, result);
  };
  if (count === 1 || jobs.some((job) => job.output === null)) {
    for (let index = 0; index < jobs.length; index++) {
      record(
        index,
        await runJob(jobs[index] as Job, settings, stdout, (fraction) => reporter.progress(index, fraction)),
      );
    }
    return { succeeded, failed };
  }
  let next = 0;
  let running = 0;
  const workers = new Set<Worker>();
  const thisThread = (async () => {
    while (next < jobs.length) {
      const index = next++;
      record(
        index,
        await runJob(jobs[index] as Job, settings, stdout, (fraction) => reporter.progress(index, fraction)),
      );
    }
  })();
  const workerThreads = new Promise<void>((resolve) => {
    const settle = (): void => {
      if (running === 0 && next >= jobs.length) resolve();
    };
    const dispatch = (worker: Worker, slot: { index: number | null }): void => {
      if (next >= jobs.length) {
        slot.index = null;
        settle();
        return;
      }
      const index = next++;
      running++;
      slot.index = index;
      worker.postMessage({ index, job: jobs[index] as Job } satisfies WorkerRequest);
    };
    const spawn = (): void => {
      const worker = new Worker(new URL('./worker.js', import.meta.url), { workerData: settings });
      const slot: { index: number | null } = { index: null };
      workers.add(worker);
      worker.on('message', (reply: WorkerReply) => {
        if (reply.type === 'progress') {
          reporter.progress(reply.index, reply.fraction);
          return;
        }
        running--;
        record(reply.index, reply.result);
        dispatch(worker, slot);
      });
      worker.on('error', (error) => {
        // A worker that dies takes only its current job with it; a fresh one takes over the queue.
        workers.delete(worker);
        if (slot.index !== null) {
          running--;
          record(slot.index, {
            ok: false,
            message: `lipsync-live: ${jobs[slot.index]?.input}: analysis thread failed (${error.message})`,
          });
          slot.index = null;
        }
        if (next < jobs.length) spawn();
        else settle();
      });
      dispatch(worker, slot);
    };
    for (let i = 1; i < count; i++) spawn();
  });
  await Promise.all([thisThread, workerThreads]);
  await Promise.all([...workers].map((worker) => worker.terminate()));
  return { succeeded, failed };
}
