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
    files: ['src/core/**/*.ts'],
    rules: {
      'no-restricted-imports': [
        'error',
        {
          patterns: [
            {
              group: ['node:*', 'three', 'three/*', '../web/*', '../three/*', '../cli/*'],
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
              group: ['node:*', 'three', 'three/*', '../three/*', '../cli/*'],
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
        { patterns: [{ group: ['node:*', '../cli/*'], message: 'src/three may import src/core and src/web only.' }] },
      ],
    },
  },
);
