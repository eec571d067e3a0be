import * as LipSync from '../../src/web/index.js';
import * as T from './page.js';

window.LipSync = LipSync;
window.T = T;
document.documentElement.dataset['ready'] = 'true';
