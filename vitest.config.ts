import { defineConfig } from 'vitest/config';

export default defineConfig({
  test: {
    include: ['test/**/*.test.ts'],
    testTimeout: 60_000,
    hookTimeout: 120_000,
    // Real-time browser tests (fake microphone, live AudioContext) starve each other on a 2-core machine when two
    // files run at once, so files run one after the other.
    fileParallelism: false,
    reporters: ['default'],
  },
});
