// The page drivers' entry. `src/web/index.js` is bundled as an import of `lipsync-live/web` (the built package,
// through the page's import map), never as source: see `bundle(…, { shipped: true })` in test/helpers/browser.ts.
import * as LipSync from '../../src/web/index.js';
import * as T from './page.js';
import * as S from './stream-page.js';

window.LipSync = LipSync;
window.T = T;
window.S = S;
document.documentElement.dataset['ready'] = 'true';
