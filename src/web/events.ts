/** Removes the listener it was returned for; calling it twice is harmless. */
export type Unsubscribe = () => void;

/**
 * @internal A small typed event emitter (the node's `on`): `on()` returns its own unsubscribe function. A listener that
 * throws does not stop the others; its error is rethrown asynchronously so the console still shows it.
 */
export class TypedEmitter<Events extends object> {
  private readonly listeners = new Map<keyof Events, Set<(value: never) => void>>();

  /**
   * Subscribes to an event.
   *
   * @param type - The event name.
   * @param listener - Called with the event's value.
   * @returns A function that unsubscribes.
   */
  on<K extends keyof Events>(type: K, listener: (value: Events[K]) => void): Unsubscribe {
    let set = this.listeners.get(type);
    if (!set) {
      set = new Set();
      this.listeners.set(type, set);
    }
    set.add(listener as (value: never) => void);
    return () => this.off(type, listener);
  }

  /**
   * Unsubscribes a listener added with {@link TypedEmitter.on}.
   *
   * @param type - The event name.
   * @param listener - The listener to remove.
   */
  off<K extends keyof Events>(type: K, listener: (value: Events[K]) => void): void {
    const set = this.listeners.get(type);
    if (!set) return;
    set.delete(listener as (value: never) => void);
    if (set.size === 0) this.listeners.delete(type);
  }

  /** Number of listeners of one event, or of all events. */
  listenerCount(type?: keyof Events): number {
    if (type !== undefined) return this.listeners.get(type)?.size ?? 0;
    let total = 0;
    for (const set of this.listeners.values()) total += set.size;
    return total;
  }

  /** Calls every listener of `type` with `value`. */
  emit<K extends keyof Events>(type: K, value: Events[K]): void {
    const set = this.listeners.get(type);
    if (!set) return;
    for (const listener of [...set]) {
      try {
        (listener as (value: Events[K]) => void)(value);
      } catch (error) {
        queueMicrotask(() => {
          throw error;
        });
      }
    }
  }

  /** Removes every listener. */
  clear(): void {
    this.listeners.clear();
  }
}
