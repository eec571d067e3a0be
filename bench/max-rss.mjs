// Runs a Node script (argv[2]) with the remaining arguments and reports its peak resident set size
// and CPU time (user + system, all threads) on stderr as `max-rss-kb N cpu-us M` when it exits, for the memory figures of bench/cli.mjs.
import { pathToFileURL } from 'node:url';

const [script, ...args] = process.argv.slice(2);
process.argv = [process.argv[0], script, ...args];
process.on('exit', () => {
  const usage = process.resourceUsage();
  process.stderr.write(`max-rss-kb ${usage.maxRSS} cpu-us ${usage.userCPUTime + usage.systemCPUTime}\n`);
});
await import(pathToFileURL(script).href);
