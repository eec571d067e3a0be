import js from '@eslint/js';
import tseslint from 'typescript-eslint';

export default tseslint.config(
  { ignores: ['dist/**', 'node_modules/**', 'coverage/**', 'python/**', '.tmp/**'] },
  js.configs.recommended,
  ...tseslint.configs.recommended,
  {
    files: ['**/*.{js,mjs}'],
    languageOptions: { globals: { console: 'readonly', process: 'readonly', URL: 'readonly' } },
  },
  {
    // The examples are plain browser ESM (and JSX for React Three Fiber), as a user would write them.
    files: ['examples/**/*.{js,jsx}'],
    languageOptions: {
      parserOptions: { ecmaFeatures: { jsx: true } },
      globals: Object.fromEntries(
        [
          'window',
          'document',
          'AudioContext',
          'addEventListener',
          'devicePixelRatio',
          'innerWidth',
          'innerHeight',
          'location',
          'URLSearchParams',
          'WebSocket',
        ].map((name) => [name, 'readonly']),
      ),
    },
  },
  {
    // The streaming example's stand-in voice agent runs in Node.
    files: ['examples/**/*.mjs'],
    languageOptions: {
      globals: Object.fromEntries(['Buffer', 'performance', 'setTimeout'].map((name) => [name, 'readonly'])),
    },
  },
  {
    files: ['src/core/**/*.ts'],
    rules: {
      'no-restricted-imports': [
        'error',
        {
          patterns: [
            {
              group: ['node:*', 'three', 'three/*', '**/web/*', '**/three/*', '**/cli/*'],
              message: 'src/core is pure DSP: no Node built-ins, no three, no upper layers.',
            },
          ],
        },
      ],
    },
  },
  {
    files: ['src/web/**/*.ts'],
    rules: {
      'no-restricted-imports': [
        'error',
        {
          patterns: [
            {
              group: ['node:*', 'three', 'three/*', '**/three/*', '**/cli/*'],
              message: 'src/web may only import src/core.',
            },
          ],
        },
      ],
    },
  },
  {
    files: ['src/three/**/*.ts'],
    rules: {
      'no-restricted-imports': [
        'error',
        {
          patterns: [
            { group: ['node:*', '**/web/*', '**/cli/*'], message: 'src/three may import src/core (and three) only.' },
          ],
        },
      ],
    },
  },
  {
    files: ['src/cli/**/*.ts'],
    rules: {
      'no-restricted-imports': [
        'error',
        { patterns: [{ group: ['**/web/*', '**/three/*'], message: 'src/cli may import src/core only.' }] },
      ],
    },
  },
);
