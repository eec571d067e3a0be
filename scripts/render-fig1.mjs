// Draws docs/fig1-bands.svg: the processed spectrum Ŷ[k] (eq. 3) of a formant-like /a/ with the paper's
// band edges and the band energies E[m] (eq. 6), like Fig. 1 of Llorach et al. (2016). Run after `npm run build`.
import { writeFileSync } from 'node:fs';
import { analyzeBuffer, PRESETS } from '../dist/core/index.js';
import { bandBins } from '../dist/core/dsp.js';

const sampleRate = 44100;
const f0 = 180;
const formants = [
  [850, 90],
  [1610, 110],
  [2800, 160],
];
const samples = new Float32Array(sampleRate / 2);
for (let h = 1; h * f0 < 5000; h++) {
  const f = h * f0;
  const gain = formants.reduce((g, [centre, bw]) => g + 1 / (1 + ((f - centre) / bw) ** 2), 0) / h;
  for (let i = 0; i < samples.length; i++) samples[i] += 0.08 * gain * Math.sin((2 * Math.PI * f * i) / sampleRate);
}
const frames = analyzeBuffer(samples, sampleRate, {
  preset: 'paper',
  causal: true,
  includeSpectrum: true,
  includeEnergies: true,
});
const frame = frames.at(-1);
const preset = PRESETS.paper;
const bins = bandBins(preset.bandEdges, 1, preset.fftSize, sampleRate);

const width = 760;
const height = 360;
const left = 60;
const right = 20;
const top = 30;
const bottom = 50;
const maxHz = 7000;
const yMin = -0.6;
const yMax = 0.6;
const x = (hz) => left + ((width - left - right) * hz) / maxHz;
const y = (v) => top + ((height - top - bottom) * (yMax - v)) / (yMax - yMin);
const binHz = sampleRate / preset.fftSize;

const points = [];
for (let k = 0; k * binHz <= maxHz; k++) {
  const value = Math.max(yMin, Math.min(yMax, frame.spectrum[k]));
  points.push(`${x(k * binHz).toFixed(1)},${y(value).toFixed(1)}`);
}
const colours = ['#bbbbbb', '#e4572e', '#29335c', '#17bebb'];
const bands = [];
for (let m = 0; m < bins.length - 1; m++) {
  const x0 = x(bins[m] * binHz);
  const x1 = x(bins[m + 1] * binHz);
  const e = frame.energies[m];
  bands.push(
    `<rect x="${x0.toFixed(1)}" y="${y(yMax)}" width="${(x1 - x0).toFixed(1)}" height="${y(yMin) - y(yMax)}" fill="${colours[m]}" fill-opacity="0.08"/>`,
    `<line x1="${x0.toFixed(1)}" x2="${x1.toFixed(1)}" y1="${y(e).toFixed(1)}" y2="${y(e).toFixed(1)}" stroke="${colours[m]}" stroke-width="3"/>`,
    `<text x="${(m < 2 ? x0 + 4 : (x0 + x1) / 2).toFixed(1)}" y="${(y(e) - 8 - (m < 2 ? 70 - 35 * m : 0)).toFixed(1)}" text-anchor="${m < 2 ? 'start' : 'middle'}" font-size="12" fill="${colours[m]}">E[${m}] = ${e.toFixed(3)}</text>`,
  );
}
const edges = preset.bandEdges
  .map(
    (hz) =>
      `<line x1="${x(hz)}" x2="${x(hz)}" y1="${y(yMax)}" y2="${y(yMin)}" stroke="#555" stroke-dasharray="4 3"/>` +
      `<text x="${x(hz)}" y="${height - bottom + 16}" text-anchor="middle" font-size="11">${hz}</text>`,
  )
  .join('\n');
const ticks = [-0.5, -0.25, 0, 0.25, 0.5]
  .map(
    (v) =>
      `<line x1="${left - 4}" x2="${width - right}" y1="${y(v)}" y2="${y(v)}" stroke="#ddd"/>` +
      `<text x="${left - 8}" y="${y(v) + 4}" text-anchor="end" font-size="11">${v}</text>`,
  )
  .join('\n');
const svg = `<svg xmlns="http://www.w3.org/2000/svg" width="${width}" height="${height}" viewBox="0 0 ${width} ${height}" font-family="sans-serif">
<rect width="100%" height="100%" fill="#fff"/>
<text x="${left}" y="18" font-size="13">Ŷ[k] of a formant-like /a/ (F1 850, F2 1610 Hz), 44.1 kHz, paper preset: bands and energies E[m]</text>
${ticks}
${bands.join('\n')}
${edges}
<polyline points="${points.join(' ')}" fill="none" stroke="#222" stroke-width="1.5"/>
<line x1="${left}" x2="${width - right}" y1="${y(0)}" y2="${y(0)}" stroke="#888"/>
<text x="${(left + width - right) / 2}" y="${height - 12}" text-anchor="middle" font-size="12">frequency (Hz); band edges [0, 500, 700, 3000, 6000]·γ, γ = 1</text>
<text x="16" y="${(top + height - bottom) / 2}" font-size="12" transform="rotate(-90 16 ${(top + height - bottom) / 2})" text-anchor="middle">Ŷ = δ + (Y + 20)/140</text>
<text x="${width - right}" y="${top + 34}" text-anchor="end" font-size="12">kiss ${frame.kiss.toFixed(2)} · lipsClosed ${frame.lipsClosed.toFixed(2)} · mouthOpen ${frame.mouthOpen.toFixed(2)}</text>
</svg>
`;
writeFileSync(new URL('../docs/fig1-bands.svg', import.meta.url), svg);
console.error('wrote docs/fig1-bands.svg');
