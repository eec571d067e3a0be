/**
 * Worker-thread entry of a batch: receives `{ index, job }` messages, runs each job and posts
 * `{ type: 'progress', index, fraction }` and `{ type: 'result', index, result }` back.
 */
import { parentPort, workerData } from 'node:worker_threads';
import { runJob, type Job, type JobSettings } from './job.js';

/** A message from the main thread: run this job. */
export interface WorkerRequest {
  /** The job's index in the batch. */
  readonly index: number;
  /** The job. */
  readonly job: Job;
}

/** A message to the main thread. */
export type WorkerReply =
  | { readonly type: 'progress'; readonly index: number; readonly fraction: number }
  | { readonly type: 'result'; readonly index: number; readonly result: import('./job.js').JobResult };

const settings = workerData as JobSettings;
const port = parentPort;
if (port) {
  port.on('message', (request: WorkerRequest) => {
    void runJob(request.job, settings, null, (fraction) =>
      port.postMessage({ type: 'progress', index: request.index, fraction } satisfies WorkerReply),
    ).then((result) => port.postMessage({ type: 'result', index: request.index, result } satisfies WorkerReply));
  });
}
