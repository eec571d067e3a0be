import type { PhoneInterval } from './score.js';

/** One line of the plot: values on the 100 Hz grid. */
export interface PlotSeries {
  /** Legend text. */
  readonly label: string;
  /** CSS colour. */
  readonly colour: string;
  /** Values in [0, 1], one per grid point (t = 0.005 + 0.01·k s). */
  readonly values: ArrayLike<number>;
  /** Draw as steps (targets) instead of a polyline. */
  readonly steps?: boolean;
  /** Dash pattern, e.g. `'4 3'`. */
  readonly dash?: string;
}

const escapeXml = (text: string) =>
  text.replace(/&/g, '&amp;').replace(/</g, '&lt;').replace(/>/g, '&gt;').replace(/"/g, '&quot;');

/**
 * Draws target and predicted mouth opening of one utterance over time, with the phones along the
 * time axis (after Fig. 3 of Llorach et al. 2016). Returns an SVG document.
 *
 * @param title - Heading above the plot.
 * @param duration - Length of the utterance in s.
 * @param labels - Its phone intervals (drawn as a band of phone names).
 * @param series - The lines.
 */
export function mouthPlotSvg(
  title: string,
  duration: number,
  labels: readonly PhoneInterval[],
  series: readonly PlotSeries[],
): string {
  const width = 960;
  const height = 360;
  const left = 48;
  const right = 16;
  const top = 40;
  const plotHeight = 220;
  const phoneBand = 22;
  const plotWidth = width - left - right;
  const x = (t: number) => left + (t / duration) * plotWidth;
  const y = (v: number) => top + (1 - Math.max(0, Math.min(1, v))) * plotHeight;
  const parts: string[] = [];
  parts.push(
    `<svg xmlns="http://www.w3.org/2000/svg" width="${width}" height="${height}" viewBox="0 0 ${width} ${height}" font-family="sans-serif" font-size="12">`,
    `<rect width="${width}" height="${height}" fill="white"/>`,
    `<text x="${left}" y="22" font-size="14" font-weight="bold">${escapeXml(title)}</text>`,
  );
  for (const v of [0, 0.25, 0.5, 0.75, 1]) {
    parts.push(
      `<line x1="${left}" x2="${left + plotWidth}" y1="${y(v).toFixed(1)}" y2="${y(v).toFixed(1)}" stroke="#ddd"/>`,
      `<text x="${left - 6}" y="${(y(v) + 4).toFixed(1)}" text-anchor="end" fill="#555">${v}</text>`,
    );
  }
  const bandTop = top + plotHeight + 8;
  labels.forEach((phone, index) => {
    const x0 = x(phone.start);
    const x1 = x(phone.end);
    parts.push(
      `<rect x="${x0.toFixed(1)}" y="${bandTop}" width="${Math.max(0, x1 - x0).toFixed(1)}" height="${phoneBand}" fill="${index % 2 ? '#f2f2f2' : '#e4e4e4'}"/>`,
    );
    if (phone.viseme !== 'sil' && x1 - x0 > 10) {
      parts.push(
        `<text x="${((x0 + x1) / 2).toFixed(1)}" y="${bandTop + 15}" text-anchor="middle" font-size="10">${escapeXml(phone.phone)}</text>`,
      );
    }
  });
  for (let t = 0; t <= duration + 1e-9; t += 0.5) {
    parts.push(
      `<text x="${x(t).toFixed(1)}" y="${bandTop + phoneBand + 16}" text-anchor="middle" fill="#555">${t.toFixed(1)} s</text>`,
    );
  }
  for (const line of series) {
    const points: string[] = [];
    for (let k = 0; k < line.values.length; k++) {
      const t = 0.005 + 0.01 * k;
      const value = line.values[k] as number;
      if (line.steps)
        points.push(
          `${x(t - 0.005).toFixed(1)},${y(value).toFixed(1)}`,
          `${x(t + 0.005).toFixed(1)},${y(value).toFixed(1)}`,
        );
      else points.push(`${x(t).toFixed(1)},${y(value).toFixed(1)}`);
    }
    parts.push(
      `<polyline fill="none" stroke="${line.colour}" stroke-width="${line.steps ? 2.5 : 1.6}"${line.dash ? ` stroke-dasharray="${line.dash}"` : ''} points="${points.join(' ')}"/>`,
    );
  }
  let legendX = left;
  const legendY = height - 14;
  for (const line of series) {
    parts.push(
      `<line x1="${legendX}" x2="${legendX + 24}" y1="${legendY - 4}" y2="${legendY - 4}" stroke="${line.colour}" stroke-width="2.5"${line.dash ? ` stroke-dasharray="${line.dash}"` : ''}/>`,
      `<text x="${legendX + 30}" y="${legendY}">${escapeXml(line.label)}</text>`,
    );
    legendX += 40 + line.label.length * 7;
  }
  parts.push('</svg>');
  return parts.join('\n') + '\n';
}
