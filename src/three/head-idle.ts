import type { Object3D } from 'three';
import { EYES } from './head-shapes.js';
import { seededRandom } from '../core/random.js';

/**
 * The built-in head's idle life: blinks, gaze shifts and a slow sway of the whole head. It moves
 * only the eyelids, the eyeballs and the sway pivot, never a mouth morph target, so it cannot
 * fight the lip-sync. The timing is drawn from a seeded generator, so a seed always gives the same
 * motion for the same sequence of time steps.
 */

/** The tuning of the idle motion. Times in seconds, angles in radians, rates per second. */
export const IDLE_MOTION = {
  /** Longest time step `update` takes, so a tab that was hidden does not jump. */
  maxStep: 0.1,
  blink: {
    /** Length of one blink (the lids close and reopen on a half sine). */
    duration: 0.16,
    /** Time of the first blink after creation. */
    first: 1.5,
    /** Pause after a blink: `pause + spread · random` in [2, 6) s. */
    pause: 2,
    spread: 4,
  },
  gaze: {
    /** Time of the first gaze shift. */
    first: 0.8,
    /** Full range of a gaze target's yaw (left–right), centred on straight ahead. */
    yawRange: 0.25,
    /** Full range of a gaze target's pitch (up–down). */
    pitchRange: 0.12,
    /** Time to the next shift: `pause + spread · random`. */
    pause: 0.8,
    spread: 2.5,
    /** How fast the eyes ease towards the target, as a share per second (capped at 1 per step). */
    follow: 25,
  },
  /**
   * The sway of the head about the pivot on top of the neck, per rotation axis: a sum of
   * `amplitude · sin(t · frequency + phase)` (amplitude and phase in radians, frequency in radians per second).
   */
  sway: {
    x: [
      { amplitude: 0.025, frequency: 0.7, phase: 0 },
      { amplitude: 0.012, frequency: 1.9, phase: 1 },
    ],
    y: [
      { amplitude: 0.045, frequency: 0.45, phase: 2 },
      { amplitude: 0.015, frequency: 1.3, phase: 0 },
    ],
    z: [{ amplitude: 0.018, frequency: 0.6, phase: 4 }],
  },
} as const;

/** One sine term of {@link IDLE_MOTION}'s sway. */
interface SwayTerm {
  readonly amplitude: number;
  readonly frequency: number;
  readonly phase: number;
}

/** The parts the idle motion moves. */
export interface IdleRig {
  /** The group the whole head sways about (on top of the neck). */
  readonly pivot: Object3D;
  /** The eyeballs, turned for the gaze. */
  readonly eyes: readonly Object3D[];
  /** The upper lids, rotated about x to blink. */
  readonly lids: readonly Object3D[];
}

/** Sets how far the lids are closed, 0 (open) to 1 (shut); values outside are clamped. */
export function setLidsClosed(lids: readonly Object3D[], amount: number): void {
  const closed = Math.min(1, Math.max(0, amount));
  for (const lid of lids) lid.rotation.x = EYES.lidOpenAngle + (EYES.lidClosedAngle - EYES.lidOpenAngle) * closed;
}

function sway(terms: readonly SwayTerm[], t: number): number {
  let angle = 0;
  for (const term of terms) angle += term.amplitude * Math.sin(t * term.frequency + term.phase);
  return angle;
}

/** The clock and the random timing of blinks and gaze shifts of one head. */
export class IdleMotion {
  private readonly random: () => number;
  private clock = 0;
  private nextBlink: number = IDLE_MOTION.blink.first;
  private blinkStart = -1;
  private nextGaze: number = IDLE_MOTION.gaze.first;
  private gazeYaw = 0;
  private gazePitch = 0;

  /**
   * @param rig - What to move.
   * @param seed - Seed of the blink and gaze timing, any integer.
   * @param setEyesClosed - Sets the lids, 0 (open) to 1 (shut), each step.
   */
  constructor(
    private readonly rig: IdleRig,
    seed: number,
    private readonly setEyesClosed: (amount: number) => void,
  ) {
    this.random = seededRandom(seed);
  }

  /** Advances the motion by `deltaSeconds` (clamped to [0, {@link IDLE_MOTION}.maxStep]; not finite counts as 0). */
  update(deltaSeconds: number): void {
    const dt = Math.min(IDLE_MOTION.maxStep, Math.max(0, Number.isFinite(deltaSeconds) ? deltaSeconds : 0));
    this.clock += dt;
    const t = this.clock;
    const { blink, gaze } = IDLE_MOTION;
    if (this.blinkStart < 0 && t >= this.nextBlink) this.blinkStart = t;
    let closed = 0;
    if (this.blinkStart >= 0) {
      const phase = (t - this.blinkStart) / blink.duration;
      closed = phase < 1 ? Math.sin(Math.PI * phase) : 0;
      if (phase >= 1) {
        this.blinkStart = -1;
        this.nextBlink = t + blink.pause + blink.spread * this.random();
      }
    }
    this.setEyesClosed(closed);
    if (t >= this.nextGaze) {
      this.gazeYaw = (this.random() - 0.5) * gaze.yawRange;
      this.gazePitch = (this.random() - 0.5) * gaze.pitchRange;
      this.nextGaze = t + gaze.pause + gaze.spread * this.random();
    }
    for (const eye of this.rig.eyes) {
      eye.rotation.y += (this.gazeYaw - eye.rotation.y) * Math.min(1, dt * gaze.follow);
      eye.rotation.x += (this.gazePitch - eye.rotation.x) * Math.min(1, dt * gaze.follow);
    }
    this.rig.pivot.rotation.set(sway(IDLE_MOTION.sway.x, t), sway(IDLE_MOTION.sway.y, t), sway(IDLE_MOTION.sway.z, t));
  }
}
