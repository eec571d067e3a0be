// Scratch projects for the consumer matrix: the packed tarball installed from the npm cache (no network) into
// copies of the examples, the way a user installs the package, and the servers that show them to a browser.
import { spawn } from 'node:child_process';
import { createHash } from 'node:crypto';
import { cpSync, existsSync, readFileSync, readdirSync, statSync, writeFileSync } from 'node:fs';
import { readFile } from 'node:fs/promises';
import { createServer as createNetServer } from 'node:net';
import { createServer, type Server } from 'node:http';
import { extname, join, normalize, sep } from 'node:path';
import { REPO_ROOT } from '../helpers/browser.js';

/**
 * The environment of a user's shell: this process's, without what vitest adds. `NODE_ENV=test` in particular would
 * make `vite build` bundle React's development build (StrictMode then mounts twice, as in `vite` dev).
 */
export function userEnvironment(extra: Record<string, string> = {}): Record<string, string | undefined> {
  const env: Record<string, string | undefined> = { ...process.env, ...extra };
  for (const key of Object.keys(env)) if (key === 'NODE_ENV' || key.startsWith('VITEST')) delete env[key];
  return env;
}

/** Runs a command; resolves with its output, rejects with the output when it exits non-zero. */
export function run(
  command: string,
  args: string[],
  cwd: string,
  env: Record<string, string> = {},
): Promise<{ stdout: string; stderr: string }> {
  return new Promise((resolve, reject) => {
    const child = spawn(command, args, { cwd, env: userEnvironment(env), stdio: ['ignore', 'pipe', 'pipe'] });
    let stdout = '';
    let stderr = '';
    child.stdout.on('data', (chunk: Buffer) => (stdout += chunk.toString()));
    child.stderr.on('data', (chunk: Buffer) => (stderr += chunk.toString()));
    child.on('error', reject);
    child.on('close', (code) => {
      if (code === 0) resolve({ stdout, stderr });
      else reject(new Error(`${command} ${args.join(' ')} (in ${cwd}) exited ${code}:\n${stdout}\n${stderr}`));
    });
  });
}

const NPM_ENV = { npm_config_fund: 'false', npm_config_audit: 'false', npm_config_update_notifier: 'false' };

function newestMtime(dir: string): number {
  let newest = 0;
  for (const entry of readdirSync(dir, { recursive: true, withFileTypes: true })) {
    if (entry.isFile()) newest = Math.max(newest, statSync(join(entry.parentPath, entry.name)).mtimeMs);
  }
  return newest;
}

/**
 * `npm pack` of the repository into `destination`, returning the tarball's path. It packs the `dist/` that
 * `npm run build` made (`npm test` builds first; `--ignore-scripts` skips the `prepack` rebuild, which would delete
 * `dist/` under other tests), after checking that `dist/` is not older than `src/`.
 */
export async function packRepository(destination: string): Promise<string> {
  // A tarball made elsewhere (a release candidate, or a build of another checkout) can stand in for the pack.
  const given = process.env['LIPSYNC_CONSUMER_TARBALL'];
  if (given) return given;
  const built = join(REPO_ROOT, 'dist/web/lipsync.worklet.js');
  if (!existsSync(built)) throw new Error('consumer test: dist/ is missing: run npm run build first');
  if (newestMtime(join(REPO_ROOT, 'src')) > statSync(join(REPO_ROOT, 'dist/core/index.js')).mtimeMs) {
    throw new Error('consumer test: src/ changed after dist/ was built: run npm run build first');
  }
  const { stdout } = await run(
    'npm',
    ['pack', '--ignore-scripts', '--json', '--pack-destination', destination],
    REPO_ROOT,
    NPM_ENV,
  );
  const [info] = JSON.parse(stdout) as { filename: string }[];
  if (!info) throw new Error('consumer test: npm pack printed no file');
  return join(destination, info.filename);
}

interface LockEntry {
  version: string;
  dependencies?: Record<string, string>;
  optionalDependencies?: Record<string, string>;
  peerDependencies?: Record<string, string>;
  peerDependenciesMeta?: Record<string, { optional?: boolean }>;
  dev?: boolean;
  devOptional?: boolean;
  peer?: boolean;
  [key: string]: unknown;
}

/** The registry whose tarballs `npm ci` cached (npm's default unless configured). */
const REGISTRY = (process.env['npm_config_registry'] ?? 'https://registry.npmjs.org/').replace(/\/?$/, '/');

const repoLock = JSON.parse(readFileSync(join(REPO_ROOT, 'package-lock.json'), 'utf8')) as {
  packages: Record<string, LockEntry>;
};

/** Where Node would find `name` from the package installed at `from` (a lock path such as `node_modules/vite`). */
function locate(from: string, name: string): string | null {
  let base = from;
  for (;;) {
    const candidate = `${base ? `${base}/` : ''}node_modules/${name}`;
    if (repoLock.packages[candidate]) return candidate;
    if (!base) return null;
    const cut = base.lastIndexOf('/node_modules/');
    base = cut < 0 ? '' : base.slice(0, cut);
  }
}

/** `^x.y.z` (the only range the examples use) accepts `version`. */
export function caretAccepts(range: string, version: string): boolean {
  const match = /^\^(\d+)\.(\d+)\.(\d+)$/.exec(range);
  if (!match) return false;
  const [major, minor, patch] = match.slice(1).map(Number) as [number, number, number];
  const [vMajor, vMinor, vPatch] = version.split(/[.-]/).map(Number) as [number, number, number];
  if (vMajor !== major) return false;
  if (major === 0) return vMinor === minor && vPatch >= patch;
  return vMinor > minor || (vMinor === minor && vPatch >= patch);
}

/** The version the repository's lock (what `npm ci` put in the npm cache) has for a top-level package. */
export function lockedVersion(name: string): string {
  const entry = repoLock.packages[`node_modules/${name}`];
  if (!entry) throw new Error(`consumer test: ${name} is not in package-lock.json (add it to devDependencies)`);
  return entry.version;
}

/**
 * Writes `package.json` and `package-lock.json` into `dir`: `dependencies` (name → range from the example) pinned
 * to the versions of the repository's lock, `lipsync-live` from the tarball. The lock holds those packages and
 * everything they need, with the repository lock's versions and integrity hashes, so `npm install --offline` takes
 * every tarball from the npm cache that `npm ci` filled and asks the registry nothing.
 */
export function writeManifest(dir: string, name: string, dependencies: Record<string, string>, tarball: string): void {
  const pinned: Record<string, string> = {};
  const want: string[] = [];
  for (const [dependency, range] of Object.entries(dependencies)) {
    if (dependency === 'lipsync-live') continue;
    const version = lockedVersion(dependency);
    if (!caretAccepts(range, version)) {
      throw new Error(`consumer test: ${name} asks ${dependency}@${range}, the repository locks ${version}`);
    }
    pinned[dependency] = version;
    want.push(`node_modules/${dependency}`);
  }
  const self = repoLock.packages[''] as LockEntry;
  if (dependencies['lipsync-live'] && !caretAccepts(dependencies['lipsync-live'], self.version)) {
    throw new Error(
      `consumer test: ${name} asks lipsync-live@${dependencies['lipsync-live']}, this is ${self.version}`,
    );
  }
  pinned['lipsync-live'] = `file:${tarball}`;
  const packages: Record<string, unknown> = {
    '': { name, dependencies: pinned },
    'node_modules/lipsync-live': {
      version: self.version,
      resolved: `file:${tarball}`,
      integrity: `sha512-${createHash('sha512').update(readFileSync(tarball)).digest('base64')}`,
      license: self['license'],
      dependencies: self.dependencies,
      peerDependencies: self.peerDependencies,
      peerDependenciesMeta: self.peerDependenciesMeta,
    },
  };
  for (const dependency of Object.keys(self.dependencies ?? {})) want.push(`node_modules/${dependency}`);
  while (want.length > 0) {
    const at = want.pop() as string;
    if (packages[at]) continue;
    const entry: LockEntry = { ...(repoLock.packages[at] as LockEntry) };
    // The repository's flags (dev, peer): npm works out this project's own.
    delete entry.dev;
    delete entry.devOptional;
    delete entry.peer;
    // The repository's lock names no tarball URLs; without one npm would ask for the package's metadata, which the
    // cache may hold only in another variant (full vs abbreviated). With the URL and the integrity npm goes straight
    // to the cached tarball.
    if (!entry['resolved']) {
      const packageName = (entry['name'] as string | undefined) ?? at.slice(at.lastIndexOf('node_modules/') + 13);
      const file = `${packageName.slice(packageName.lastIndexOf('/') + 1)}-${entry.version}.tgz`;
      entry['resolved'] = `${REGISTRY}${packageName}/-/${file}`;
    }
    packages[at] = entry;
    const optionalPeers = new Set(
      Object.entries(entry.peerDependenciesMeta ?? {})
        .filter(([, meta]) => meta.optional)
        .map(([peerName]) => peerName),
    );
    const needed = [
      ...Object.keys(entry.dependencies ?? {}),
      ...Object.keys(entry.optionalDependencies ?? {}),
      ...Object.keys(entry.peerDependencies ?? {}).filter((peerName) => !optionalPeers.has(peerName)),
    ];
    for (const dependency of needed) {
      const found = locate(at, dependency);
      if (found) want.push(found);
      // An optional dependency for another platform (fsevents, a Windows binary) is not in the lock.
      else if (!entry.optionalDependencies?.[dependency]) {
        throw new Error(`consumer test: ${at} needs ${dependency}, which package-lock.json does not hold`);
      }
    }
  }
  const manifest = JSON.parse(readFileSync(join(dir, 'package.json'), 'utf8')) as Record<string, unknown>;
  delete manifest['devDependencies'];
  writeFileSync(join(dir, 'package.json'), JSON.stringify({ ...manifest, name, dependencies: pinned }, null, 2));
  writeFileSync(
    join(dir, 'package-lock.json'),
    JSON.stringify({ name, lockfileVersion: 3, requires: true, packages }, null, 2),
  );
}

/**
 * A scratch project: the example folder copied to `dir`, its dependencies (plus `extra`, and its devDependencies
 * unless `production`) installed offline with the tarball.
 */
export async function scratchProject(
  example: string,
  dir: string,
  tarball: string,
  options: { extra?: Record<string, string>; production?: boolean } = {},
): Promise<string> {
  const source = join(REPO_ROOT, 'examples', example);
  cpSync(source, dir, {
    recursive: true,
    filter: (path) =>
      !path
        .slice(source.length)
        .split(sep)
        .some((part) => part === 'node_modules' || part === 'dist'),
  });
  const manifest = JSON.parse(readFileSync(join(dir, 'package.json'), 'utf8')) as {
    dependencies?: Record<string, string>;
    devDependencies?: Record<string, string>;
  };
  const dependencies = {
    ...manifest.dependencies,
    ...(options.production ? {} : manifest.devDependencies),
    ...options.extra,
  };
  writeManifest(dir, `scratch-${example}`, dependencies, tarball);
  await run('npm', ['install', '--offline', '--no-audit', '--no-fund'], dir, NPM_ENV);
  return dir;
}

const MIME: Record<string, string> = {
  '.html': 'text/html; charset=utf-8',
  '.js': 'text/javascript; charset=utf-8',
  '.mjs': 'text/javascript; charset=utf-8',
  '.css': 'text/css',
  '.json': 'application/json',
  '.wav': 'audio/wav',
  '.svg': 'image/svg+xml',
  '.png': 'image/png',
};

/** A static server on 127.0.0.1: what a user's `python3 -m http.server` or CDN does. */
export interface StaticServer {
  origin: string;
  close(): Promise<void>;
}

/** Serves the files under `root` (`/` is `index.html`), nothing else. */
export async function serveDirectory(root: string): Promise<StaticServer> {
  const server: Server = createServer((request, response) => {
    let path = decodeURIComponent(new URL(request.url ?? '/', 'http://x').pathname);
    if (path.endsWith('/')) path += 'index.html';
    const file = normalize(join(root, path));
    const send = (status: number, body: string | Buffer, type: string) => {
      response.writeHead(status, { 'content-type': type, 'cache-control': 'no-store' });
      response.end(body);
    };
    if (!file.startsWith(root)) return send(403, 'forbidden', 'text/plain');
    readFile(file).then(
      (body) => send(200, body, MIME[extname(file)] ?? 'application/octet-stream'),
      () => send(404, 'not found', 'text/plain'),
    );
  });
  await new Promise<void>((resolve) => server.listen(0, '127.0.0.1', resolve));
  const address = server.address();
  const port = typeof address === 'object' && address ? address.port : 0;
  return {
    origin: `http://127.0.0.1:${port}`,
    close: () =>
      new Promise<void>((resolve) => {
        server.closeAllConnections();
        server.close(() => resolve());
      }),
  };
}

/** A free TCP port on the loopback address. */
export async function freePort(): Promise<number> {
  const probe = createNetServer();
  await new Promise<void>((resolve) => probe.listen(0, '127.0.0.1', resolve));
  const address = probe.address();
  const port = typeof address === 'object' && address ? address.port : 0;
  await new Promise<void>((resolve) => probe.close(() => resolve()));
  return port;
}

/** `vite` (the dev server) in a scratch project, as `npx vite` starts it. */
export async function startViteDev(dir: string): Promise<StaticServer> {
  const port = await freePort();
  const child = spawn(
    process.execPath,
    [join(dir, 'node_modules/vite/bin/vite.js'), '--host', '127.0.0.1', '--port', String(port), '--strictPort'],
    { cwd: dir, stdio: ['ignore', 'pipe', 'pipe'], env: userEnvironment({ NO_COLOR: '1' }) },
  );
  let output = '';
  const origin = `http://127.0.0.1:${port}`;
  await new Promise<void>((resolve, reject) => {
    const timer = setTimeout(() => reject(new Error(`vite dev did not start in 60 s:\n${output}`)), 60_000);
    const listen = (chunk: Buffer) => {
      output += chunk.toString();
      if (output.includes(origin)) {
        clearTimeout(timer);
        resolve();
      }
    };
    child.stdout.on('data', listen);
    child.stderr.on('data', listen);
    child.on('exit', (code) => {
      clearTimeout(timer);
      reject(new Error(`vite dev exited ${code}:\n${output}`));
    });
  });
  return {
    origin,
    close: () =>
      new Promise<void>((resolve) => {
        if (child.exitCode !== null) return resolve();
        child.once('exit', () => resolve());
        child.kill('SIGTERM');
      }),
  };
}
