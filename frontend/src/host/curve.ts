/**
 * A robot's small curve on the host page (pure): its distance to the synthetic teacher's target
 * over its newest ticks when that is known, else its running reward balance (good − bad).
 */
import type { Data, Layout } from 'plotly.js';
import { axis, COLORS, type Figure } from '../plots/figures';
import type { CurvePoint } from '../protocol/messages';

export interface CurveSeries {
  kind: 'distance' | 'balance';
  x: number[];
  y: number[];
}

/** Distance over the ticks that have one (when any has), else the balance over every tick. */
export function curveSeries(curve: readonly CurvePoint[]): CurveSeries {
  const judged = curve.filter((p): p is CurvePoint & { distance: number } => p.distance !== null);
  if (judged.length > 0) return { kind: 'distance', x: judged.map((p) => p.tick), y: judged.map((p) => p.distance) };
  return { kind: 'balance', x: curve.map((p) => p.tick), y: curve.map((p) => p.balance) };
}

function signed(n: number): string {
  return n > 0 ? `+${n}` : String(n);
}

/** What the curve shows, in words (the chart's accessible name). */
export function curveSummary(series: CurveSeries): string {
  const n = series.x.length;
  if (n === 0) return 'No ticks yet.';
  const span = n === 1 ? `tick ${series.x[0]}` : `ticks ${series.x[0]}–${series.x[n - 1]}`;
  const first = series.y[0];
  const last = series.y[n - 1];
  if (series.kind === 'distance') return `Distance to the target, ${span}: ${first.toFixed(2)} → ${last.toFixed(2)}.`;
  return `Reward balance, ${span}: ${signed(first)} → ${signed(last)}.`;
}

export const CURVE_HEIGHT = 150;

export function curveFigure(series: CurveSeries): Figure {
  const distance = series.kind === 'distance';
  const empty = series.x.length === 0;
  const trace = {
    type: 'scatter',
    mode: series.x.length === 1 ? 'markers' : 'lines',
    uid: series.kind,
    name: distance ? 'distance' : 'good − bad',
    x: series.x,
    y: series.y,
    line: { color: distance ? COLORS.robot : COLORS.prompt, width: 3, ...(distance ? {} : { shape: 'hv' }) },
    marker: { color: distance ? COLORS.robot : COLORS.prompt, size: 8 },
    hoverinfo: 'x+y',
  } as Data;
  const layout = {
    height: CURVE_HEIGHT,
    paper_bgcolor: COLORS.paper,
    plot_bgcolor: COLORS.plot,
    font: { family: 'DejaVu Sans, Liberation Sans, sans-serif', size: 13, color: COLORS.text },
    margin: { l: 52, r: 10, t: 8, b: 34 },
    showlegend: false,
    xaxis: axis('', { tickfont: { size: 13 }, nticks: 5, visible: !empty }),
    yaxis: axis(distance ? 'distance' : 'good − bad', {
      tickfont: { size: 13 },
      nticks: 4,
      visible: !empty,
      title: { text: distance ? 'distance' : 'good − bad', font: { size: 13 } },
      ...(distance ? { rangemode: 'tozero' } : { zeroline: true }),
    }),
    annotations:
      empty
        ? [{ text: 'no ticks yet', showarrow: false, xref: 'paper', yref: 'paper', x: 0.5, y: 0.5, font: { size: 15, color: COLORS.text } }]
        : [],
    uirevision: series.kind,
  } as Partial<Layout>;
  return { data: [trace], layout };
}
