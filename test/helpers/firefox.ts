/**
 * Firefox for the browser tests: Debian's `firefox-esr`, driven by puppeteer-core over WebDriver BiDi
 * (playwright-core's Firefox path needs its own patched build, and its BiDi path calls a command this Firefox lacks).
 *
 * Realtime audio in Firefox needs an output device: with no audio server, starting an AudioContext crashes the
 * content process. A headless machine has no sound card, so every launch first makes sure a PulseAudio server
 * runs with a null sink (`module-null-sink`, audio goes nowhere) as its default sink.
 */
import { execFileSync, spawn, spawnSync } from 'node:child_process';
import { existsSync } from 'node:fs';
import puppeteer, { type Browser, type LaunchOptions } from 'puppeteer-core';

/** The Debian Firefox ESR binary; nothing here downloads a browser. */
export const FIREFOX_PATH = process.env['FIREFOX_PATH'] ?? '/usr/bin/firefox-esr';

/** Name of the null sink the tests play into. */
export const NULL_SINK = 'null';

/** Preferences for headless audio tests: a fake microphone granted without a prompt, autoplay allowed. */
export const FIREFOX_PREFS: Record<string, unknown> = {
  // getUserMedia opens Firefox's fake device (a 1 kHz tone) and asks no permission.
  'media.navigator.streams.fake': true,
  'media.navigator.permission.disabled': true,
  // Audible media and AudioContexts may start without a user gesture.
  'media.autoplay.default': 0,
  'media.autoplay.blocking_policy': 0,
  'media.autoplay.block-webaudio': false,
  // A closed network: no first-run pages, updates, telemetry or HTTPS upgrades of the test hosts.
  'dom.security.https_first': false,
  'dom.security.https_only_mode': false,
  'app.update.enabled': false,
  'browser.shell.checkDefaultBrowser': false,
  'datareporting.policy.dataSubmissionEnabled': false,
  'toolkit.telemetry.enabled': false,
};

const INSTALL_HINT = 'install it with `bash scripts/setup.sh` (apt-get install firefox-esr pulseaudio)';

function run(command: string, args: string[]): { ok: boolean; out: string } {
  const result = spawnSync(command, args, { encoding: 'utf8', timeout: 15_000 });
  return { ok: result.status === 0, out: `${result.stdout ?? ''}${result.stderr ?? ''}`.trim() };
}

function hasCommand(command: string): boolean {
  return spawnSync('sh', ['-c', `command -v ${command}`], { stdio: 'ignore' }).status === 0;
}

let sinkReady = false;

/**
 * Makes sure a PulseAudio server answers and that its default sink is a null sink named {@link NULL_SINK}.
 * Starts the server if none answers (`pulseaudio -D --exit-idle-time=-1`; as root it prints a warning and runs),
 * loads the sink once and sets it as default. Idempotent, within one process and across processes.
 *
 * @throws Error naming what is missing and how to install it.
 */
export function ensurePulseAudioSink(): void {
  if (sinkReady) return;
  for (const command of ['pulseaudio', 'pactl']) {
    if (!hasCommand(command)) {
      throw new Error(
        `firefox tests: \`${command}\` not found; Firefox needs a PulseAudio sink for realtime audio: ${INSTALL_HINT}`,
      );
    }
  }
  if (!run('pactl', ['info']).ok) {
    // --exit-idle-time=-1: the server stays up between test files; -D returns once it is ready.
    const started = run('pulseaudio', ['-D', '--exit-idle-time=-1']);
    let answering = false;
    for (let attempt = 0; attempt < 50 && !answering; attempt++) {
      answering = run('pactl', ['info']).ok;
      if (!answering) execFileSync('sleep', ['0.1']);
    }
    if (!answering) {
      throw new Error(`firefox tests: could not start a PulseAudio server (pulseaudio -D): ${started.out}`);
    }
  }
  const sinks = () =>
    run('pactl', ['list', 'short', 'sinks'])
      .out.split('\n')
      .map((line) => line.split('\t')[1]);
  if (!sinks().includes(NULL_SINK)) {
    const loaded = run('pactl', ['load-module', 'module-null-sink', `sink_name=${NULL_SINK}`]);
    if (!loaded.ok && !sinks().includes(NULL_SINK)) {
      throw new Error(`firefox tests: could not load module-null-sink: ${loaded.out}`);
    }
  }
  const defaulted = run('pactl', ['set-default-sink', NULL_SINK]);
  if (!defaulted.ok) throw new Error(`firefox tests: could not make the null sink the default: ${defaulted.out}`);
  sinkReady = true;
}

/**
 * Launches headless Firefox ESR with {@link FIREFOX_PREFS} plus `prefs` (a value of `undefined` removes a
 * default), after {@link ensurePulseAudioSink}.
 */
export async function launchFirefox(
  prefs: Record<string, unknown> = {},
  options: Partial<LaunchOptions> = {},
): Promise<Browser> {
  if (!existsSync(FIREFOX_PATH)) throw new Error(`firefox tests: ${FIREFOX_PATH} not found; ${INSTALL_HINT}`);
  ensurePulseAudioSink();
  const merged: Record<string, unknown> = { ...FIREFOX_PREFS };
  for (const [name, value] of Object.entries(prefs)) {
    if (value === undefined) delete merged[name];
    else merged[name] = value;
  }
  return puppeteer.launch({
    browser: 'firefox',
    executablePath: FIREFOX_PATH,
    headless: true,
    protocol: 'webDriverBiDi',
    extraPrefsFirefox: merged,
    ...options,
  });
}

/** A PulseAudio source that plays samples in a loop, for Firefox to open as a microphone. */
export interface PulseMicrophone {
  /** The label Firefox gives the device (`Monitor of …`). */
  readonly label: string;
  /** Stops the playback (the sink stays loaded for the next test file). */
  stop(): Promise<void>;
}

/**
 * Plays mono float `samples` in a loop into a null sink of its own, `sinkName`, whose monitor Firefox lists as an
 * input device (with `media.navigator.streams.fake` off): a microphone that hears a file through Firefox's real
 * capture path (cubeb, PulseAudio, resampling), as Chromium's `--use-file-for-fake-audio-capture` does for it.
 * Playback is `pacat` fed in real time from here, so it starts and stops with the test.
 */
export function playIntoPulseMicrophone(
  samples: Float32Array,
  sampleRate: number,
  sinkName = 'lipsync_speech',
): PulseMicrophone {
  ensurePulseAudioSink();
  const description = `lipsync-live-${sinkName}`;
  const sinks = run('pactl', ['list', 'short', 'sinks'])
    .out.split('\n')
    .map((line) => line.split('\t')[1]);
  if (!sinks.includes(sinkName)) {
    const loaded = run('pactl', [
      'load-module',
      'module-null-sink',
      `sink_name=${sinkName}`,
      `sink_properties=device.description=${description}`,
      `rate=${sampleRate}`,
      'channels=1',
    ]);
    if (!loaded.ok) throw new Error(`firefox tests: could not load the microphone sink ${sinkName}: ${loaded.out}`);
  }
  const player = spawn(
    'pacat',
    [
      '--playback',
      `--device=${sinkName}`,
      '--format=float32le',
      `--rate=${sampleRate}`,
      '--channels=1',
      '--latency-msec=40',
    ],
    { stdio: ['pipe', 'ignore', 'pipe'] },
  );
  const loop = Buffer.from(samples.buffer, samples.byteOffset, samples.byteLength);
  let stopped = false;
  const feed = () => {
    // The pipe applies back-pressure: pacat takes the audio at the sink's rate, so one loop is queued at a time.
    while (!stopped && player.stdin.write(loop));
  };
  player.stdin.on('drain', feed);
  player.stdin.on('error', () => undefined);
  feed();
  const exited = new Promise<void>((resolve) => player.once('exit', () => resolve()));
  return {
    label: `Monitor of ${description}`,
    stop: async () => {
      stopped = true;
      player.kill();
      await exited;
    },
  };
}
