/**
 * The four live figures as plain plotly data + layout (pure functions: vitest checks them, the
 * components hand them to Plotly.react / extendTraces).
 *
 *   pcaFigure          the robot's actions per context in its 2-D PCA, current utterance and targets (Fig. 6.6)
 *   convergenceFigure  distance to the target per vowel over ticks (Fig. 6.3/6.4), or the reward balance
 *   spectrumFigure     the last utterance's log spectrum, 0–5512 Hz, with F1–F3 marked
 *   vowelChartFigure   F1–F2 chart, phonetic orientation (F2 → left, F1 ↓), Peterson & Barney
 *                      tokens, the targets and the robot's latest utterances (Fig. 6.1)
 *
 * Every trace has a `uid`, so Plotly.react matches traces across updates, and a `uirevision`
 * keeps the viewer's zoom. Titles are `{text}` objects (plotly ≥ 3 ignores plain strings).
 */
import type { Config, Data, Layout } from 'plotly.js';
import type { FormantTarget, PbToken, VowelTable } from '../api/rest';
import type { TeachingSeries } from './series';

export interface Figure {
  data: Data[];
  layout: Partial<Layout>;
}

/** High contrast on the dark page (see styles.css). */
export const COLORS = {
  paper: '#161a20',
  plot: '#0b0d10',
  text: '#f4f6f8',
  grid: '#3a4350',
  zero: '#6b7684',
  robot: '#ffd24a',
  prompt: '#4de8e0',
  current: '#ffffff',
} as const;

/** One colour per vowel, distinct on black (and not by hue alone: the chart also labels them). */
export const VOWEL_COLORS: Record<string, string> = {
  a: '#ffd24a',
  e: '#5ee08a',
  i: '#7cc4ff',
  ae: '#ff7a6b',
  u: '#d69bff',
  iy: '#ffa64d',
  uw: '#4de8e0',
};

const CONTEXT_COLORS = ['#7cc4ff', '#5ee08a', '#ff7a6b', '#d69bff', '#ffa64d', '#4de8e0', '#ff8fd0', '#c8e06b'];

export function contextColor(contextId: number): string {
  return CONTEXT_COLORS[((contextId % CONTEXT_COLORS.length) + CONTEXT_COLORS.length) % CONTEXT_COLORS.length];
}

export function vowelColor(vowel: string): string {
  return VOWEL_COLORS[vowel] ?? COLORS.text;
}

export const PLOT_CONFIG: Partial<Config> = { displayModeBar: false, responsive: true, displaylogo: false };

export function axis(title: string, extra: Record<string, unknown> = {}): Record<string, unknown> {
  return {
    title: { text: title, font: { size: 16 } },
    gridcolor: COLORS.grid,
    zerolinecolor: COLORS.zero,
    linecolor: COLORS.grid,
    tickfont: { size: 14 },
    automargin: true,
    ...extra,
  };
}

function layout(title: string, x: Record<string, unknown>, y: Record<string, unknown>, revision: string, extra: Partial<Layout> = {}): Partial<Layout> {
  return {
    title: { text: title, font: { size: 20 }, x: 0.02, xanchor: 'left' },
    paper_bgcolor: COLORS.paper,
    plot_bgcolor: COLORS.plot,
    font: { family: 'DejaVu Sans, Liberation Sans, sans-serif', size: 15, color: COLORS.text },
    margin: { l: 70, r: 20, t: 48, b: 58 },
    xaxis: x,
    yaxis: y,
    showlegend: true,
    legend: { bgcolor: 'rgba(11,13,16,0.7)', font: { size: 14 }, orientation: 'h', y: -0.22 },
    uirevision: revision,
    ...extra,
  } as Partial<Layout>;
}

// ------------------------------------------------------------------ PCA trajectory
/** Marker opacities of `n` points, oldest first: from 0.15 up to 1 for the newest. */
export function fading(n: number): number[] {
  return Array.from({ length: n }, (_, i) => (n <= 1 ? 1 : 0.15 + (0.85 * i) / (n - 1)));
}

/** The vowel context `cid` is learning: its utterances' aim, else the synthetic teacher's target; null if none said. */
function vowelOf(series: TeachingSeries, cid: number): string | null {
  return series.contextVowel.get(cid) ?? series.targets.get(cid)?.vowel ?? null;
}

/** The contexts the PCA chart can show alone, in order, with the vowel each is learning. */
export function pcaContexts(series: TeachingSeries): { contextId: number; vowel: string | null }[] {
  return [...series.pca.keys()].sort((a, b) => a - b).map((contextId) => ({ contextId, vowel: vowelOf(series, contextId) }));
}

/**
 * The PCA chart a classroom watches: one trajectory per context (or `only` that one), coloured by
 * the vowel it is learning, older points fading; each of those vowels' targets marked; the
 * current utterance ringed.
 */
export function pcaFigure(series: TeachingSeries, only: number | null = null): Figure {
  const data: Data[] = [];
  const shown = pcaContexts(series).filter((c) => only === null || c.contextId === only);
  const cur = series.current !== null && shown.some((c) => c.contextId === series.current?.contextId) ? series.current : null;
  for (const { contextId: cid, vowel } of shown) {
    const xy = series.pca.get(cid)!;
    const color = vowel === null ? contextColor(cid) : vowelColor(vowel);
    const now = cur?.contextId === cid;
    data.push({
      type: 'scatter',
      mode: 'lines+markers',
      uid: `ctx-${cid}`,
      name: `context ${cid}${vowel === null ? '' : ` (/${vowel}/)`}`,
      x: [...xy.x],
      y: [...xy.y],
      line: { color, width: now ? 3 : 2 },
      marker: { color, size: 8, opacity: fading(xy.x.length) },
      opacity: now || only !== null ? 1 : 0.6,
    } as Data);
  }
  const vowels = [...new Set(shown.map((c) => c.vowel).filter((v): v is string => v !== null))].sort();
  for (const vowel of vowels) {
    const t = series.targetOf(vowel);
    if (t === null) continue;
    const color = vowelColor(vowel);
    data.push({
      type: 'scatter',
      mode: 'text+markers',
      uid: `target-${vowel}`,
      name: `/${vowel}/ target`,
      x: [t.x],
      y: [t.y],
      text: [`/${vowel}/`],
      textposition: 'top center',
      textfont: { size: 20, color },
      cliponaxis: false, // the label of a target at the plot's edge stays whole
      marker: { symbol: 'x-thin-open', size: 26, color, line: { width: 4, color } },
      showlegend: false,
    } as Data);
  }
  data.push({
    type: 'scatter',
    mode: 'markers',
    uid: 'current',
    name: 'current utterance',
    x: cur ? [cur.x] : [],
    y: cur ? [cur.y] : [],
    marker: { symbol: 'circle-open', size: 26, color: COLORS.current, line: { width: 4, color: COLORS.current } },
  } as Data);
  const empty = only === null ? 'waiting for the robot’s first actions…' : `context ${only} has said nothing yet`;
  return {
    data,
    layout: layout(only === null ? 'Actions in PCA space (per context)' : `Context ${only} in PCA space`, axis('PC 1'), axis('PC 2'), `pca-${only ?? 'all'}`, {
      annotations:
        shown.length === 0 ? [{ text: empty, showarrow: false, xref: 'paper', yref: 'paper', x: 0.5, y: 0.5, font: { size: 18 } }] : [],
    } as Partial<Layout>),
  };
}

// ------------------------------------------------------------------ convergence
/**
 * Distance per target vowel when a synthetic teacher gives them (each utterance's, thin, and the
 * learner's estimate's, thick: the utterances zigzag across the target while the estimate closes
 * in), else the reward balance.
 */
export function convergenceFigure(series: TeachingSeries): Figure {
  const heard = [...series.bark.keys()].sort();
  if (heard.length > 0) return barkFigure(series, heard);
  const keys = [...series.distance.keys()].sort();
  if (keys.length > 0) {
    const trace = (uid: string, k: string, what: string, s: { ticks: number[]; values: number[] }, line: object) =>
      ({
        type: 'scatter',
        mode: 'lines',
        uid,
        name: `${k.startsWith('context') ? k : `/${k}/`} ${what}`,
        x: [...s.ticks],
        y: [...s.values],
        line: { color: vowelColor(k), ...line },
      }) as Data;
    return {
      data: keys.flatMap((k) => {
        const estimate = series.estimate.get(k);
        return [
          trace(`dist-${k}`, k, 'utterance', series.distance.get(k)!, { width: 1.5 }),
          ...(estimate === undefined ? [] : [trace(`est-${k}`, k, 'estimate', estimate, { width: 4, dash: 'dot' })]),
        ];
      }),
      layout: layout('Distance to target', axis('tick'), axis('distance (unit HL box)', { rangemode: 'tozero' }), 'convergence-distance'),
    };
  }
  return {
    data: [
      {
        type: 'scatter',
        mode: 'lines',
        uid: 'balance',
        name: 'good − bad',
        x: [...series.balance.ticks],
        y: [...series.balance.values],
        line: { color: COLORS.robot, width: 3, shape: 'hv' },
      } as Data,
    ],
    layout: layout('Reward balance', axis('tick'), axis('good − bad'), 'convergence-balance'),
  };
}

/** Median of the `window` values ending at each index (the trend line under the points). */
export function runningMedian(values: readonly number[], window = 5): number[] {
  return values.map((_, i) => {
    const part = values.slice(Math.max(0, i - window + 1), i + 1).sort((a, b) => a - b);
    const mid = part.length >> 1;
    return part.length % 2 === 1 ? part[mid] : (part[mid - 1] + part[mid]) / 2;
  });
}

/** The Bark under which an utterance sounds like its vowel (babbler.perceived_vowel's "close"). */
export const CLOSE_BARK = 1;

/**
 * What the robot said, per target vowel: each utterance's distance (Bark) to it, thin, and the
 * median of the last five, thick: the line a class watches fall below "sounds like it".
 */
function barkFigure(series: TeachingSeries, keys: string[]): Figure {
  const data = keys.flatMap((k) => {
    const s = series.bark.get(k)!;
    return [
      {
        type: 'scatter',
        mode: 'lines+markers',
        uid: `dist-${k}`,
        name: `/${k}/ each utterance`,
        x: [...s.ticks],
        y: [...s.values],
        line: { color: vowelColor(k), width: 1 },
        marker: { color: vowelColor(k), size: 5 },
      } as Data,
      {
        type: 'scatter',
        mode: 'lines',
        uid: `est-${k}`,
        name: `/${k}/ median of 5`,
        x: [...s.ticks],
        y: runningMedian(s.values),
        line: { color: vowelColor(k), width: 5 },
      } as Data,
    ];
  });
  return {
    data,
    layout: layout('What the robot said: distance to the target', axis('tick'), axis('distance (Bark)', { rangemode: 'tozero' }), 'convergence-bark', {
      shapes: [{ type: 'line', xref: 'paper', x0: 0, x1: 1, y0: CLOSE_BARK, y1: CLOSE_BARK, line: { color: COLORS.text, width: 2, dash: 'dash' } }],
      annotations: [{ text: 'sounds like it', xref: 'paper', x: 1, xanchor: 'right', y: CLOSE_BARK, yanchor: 'bottom', showarrow: false, font: { size: 14 } }],
    } as Partial<Layout>),
  };
}

/**
 * How to bring a drawn convergence figure up to date: `extend` (Plotly.extendTraces with the
 * new points) when the same traces only grew, else `react` (redraw from the figure).
 */
export type ConvergenceUpdate = { kind: 'react' } | { kind: 'extend'; x: number[][]; y: number[][]; indices: number[] };

export function planConvergenceUpdate(drawn: { uids: string[]; lengths: number[] } | null, next: Figure): ConvergenceUpdate {
  if (drawn === null) return { kind: 'react' };
  const uids = next.data.map((d) => (d as { uid?: string }).uid ?? '');
  if (uids.length !== drawn.uids.length || uids.some((u, i) => u !== drawn.uids[i])) return { kind: 'react' };
  const x: number[][] = [];
  const y: number[][] = [];
  const indices: number[] = [];
  for (let i = 0; i < next.data.length; i++) {
    const d = next.data[i] as { x: number[]; y: number[] };
    const have = drawn.lengths[i];
    // a trim (maxPoints reached) shifts the arrays: then only a redraw is right
    if (d.x.length < have) return { kind: 'react' };
    if (d.x.length > have) {
      x.push(d.x.slice(have));
      y.push(d.y.slice(have));
      indices.push(i);
    }
  }
  return { kind: 'extend', x, y, indices };
}

// ------------------------------------------------------------------ spectrum
export const SPECTRUM_MAX_HZ = 5512.5;

/** Bin frequencies: `n` bins spread evenly over 0–5512.5 Hz (bin centres). */
export function spectrumFrequencies(n: number): number[] {
  return Array.from({ length: n }, (_, i) => ((i + 0.5) * SPECTRUM_MAX_HZ) / n);
}

export function spectrumFigure(series: TeachingSeries): Figure {
  const last = series.last;
  const db = last?.spectrumDb ?? [];
  const formants = (last?.formants ?? []).map((f, i) => ({ f, i })).filter((p): p is { f: number; i: number } => typeof p.f === 'number');
  const top = db.length > 0 ? Math.max(...db) : 0;
  return {
    data: [
      {
        type: 'scatter',
        mode: 'lines',
        uid: 'spectrum',
        name: last ? `utterance #${last.utteranceId}` : 'spectrum',
        x: spectrumFrequencies(db.length),
        y: [...db],
        line: { color: COLORS.robot, width: 2.5 },
        fill: 'tozeroy',
        fillcolor: 'rgba(255,210,74,0.15)',
      } as Data,
      {
        type: 'scatter',
        mode: 'text+markers',
        uid: 'formants',
        name: 'formants',
        x: formants.map((p) => p.f),
        // staggered, so that the labels of close formants (F1 and F2 of /a/) do not overlap
        y: formants.map((p) => top - 9 * (p.i % 2)),
        text: formants.map((p) => `F${p.i + 1} ${Math.round(p.f)}`),
        textposition: 'top center',
        textfont: { size: 15, color: COLORS.prompt },
        marker: { symbol: 'triangle-down', size: 14, color: COLORS.prompt },
        showlegend: false,
      } as Data,
    ],
    layout: layout(
      last ? `Spectrum of utterance #${last.utteranceId}` : 'Spectrum of the last utterance',
      axis('frequency (Hz)', { range: [0, SPECTRUM_MAX_HZ] }),
      axis('level (dB)'),
      'spectrum',
      {
        showlegend: false,
        shapes: formants.map((p) => ({
          type: 'line',
          xref: 'x',
          yref: 'paper',
          x0: p.f,
          x1: p.f,
          y0: 0,
          y1: 1,
          line: { color: COLORS.prompt, width: 2, dash: 'dash' },
        })),
      } as Partial<Layout>,
    ),
  };
}

// ------------------------------------------------------------------ vowel chart
export interface VowelChartInput {
  tokens: PbToken[];
  vowels: VowelTable | null;
  /** The robot's voice: its Peterson & Barney speakers and its targets are shown. */
  voice: string;
  series: TeachingSeries;
}

export function vowelChartFigure({ tokens, vowels, voice, series }: VowelChartInput): Figure {
  const data: Data[] = [];
  // The five vowels a robot learns (the table's core ones), not the extras.
  const order = vowels?.core ?? [...new Set(tokens.map((t) => t.vowel))];
  const mine = tokens.filter((t) => t.speaker === voice);
  const shown = mine.length > 0 ? mine : tokens;
  for (const v of order) {
    const group = shown.filter((t) => t.vowel === v);
    if (group.length === 0) continue;
    data.push({
      type: 'scatter',
      mode: 'markers',
      uid: `pb-${v}`,
      name: `/${group[0].ipa}/ (${v})`,
      x: group.map((t) => t.f2),
      y: group.map((t) => t.f1),
      marker: { color: vowelColor(v), size: 6, opacity: 0.45 },
      hovertemplate: `/${group[0].ipa}/ F1 %{y} Hz, F2 %{x} Hz<extra>PB ${voice}</extra>`,
    } as Data);
  }
  const targets: { v: string; ipa: string; t: FormantTarget }[] = [];
  for (const v of order) {
    const info = vowels?.vowels[v];
    const t = info?.targets[voice];
    if (info && t) targets.push({ v, ipa: info.ipa, t });
  }
  data.push({
    type: 'scatter',
    mode: 'text+markers',
    uid: 'targets',
    name: 'targets',
    x: targets.map((p) => p.t.f2),
    y: targets.map((p) => p.t.f1),
    text: targets.map((p) => `/${p.ipa}/`),
    textposition: 'middle right',
    textfont: { size: 20, color: COLORS.text },
    marker: { symbol: 'square-open', size: 16, color: targets.map((p) => vowelColor(p.v)), line: { width: 3 } },
    showlegend: false,
  } as Data);
  const recent = series.recentFormants;
  data.push({
    type: 'scatter',
    mode: 'lines+markers',
    uid: 'robot-recent',
    name: 'robot (recent)',
    x: recent.map((p) => p.f2),
    y: recent.map((p) => p.f1),
    line: { color: 'rgba(255,255,255,0.35)', width: 1.5 },
    marker: { color: 'rgba(255,255,255,0.6)', size: 8 },
    showlegend: false,
  } as Data);
  const latest = recent[recent.length - 1];
  data.push({
    type: 'scatter',
    mode: 'markers',
    uid: 'robot-latest',
    name: 'robot (latest)',
    x: latest ? [latest.f2] : [],
    y: latest ? [latest.f1] : [],
    marker: { symbol: 'star', size: 24, color: COLORS.robot, line: { width: 2, color: COLORS.plot } },
  } as Data);
  // Phonetic orientation: F2 grows to the left, F1 grows downwards (both axes reversed).
  const f1s = [...shown.map((t) => t.f1), ...targets.map((p) => p.t.f1), ...recent.map((p) => p.f1)];
  const f2s = [...shown.map((t) => t.f2), ...targets.map((p) => p.t.f2), ...recent.map((p) => p.f2)];
  const span = (xs: number[], lo: number, hi: number, pad: number): [number, number] =>
    xs.length === 0 ? [lo, hi] : [Math.max(0, Math.min(...xs) - pad), Math.max(...xs) + pad];
  const [f1lo, f1hi] = span(f1s, 200, 1200, 60);
  const [f2lo, f2hi] = span(f2s, 600, 3500, 150);
  return {
    data,
    layout: layout(
      `Vowel chart (F1–F2, ${voice})`,
      axis('F2 (Hz)', { range: [f2hi, f2lo] }),
      axis('F1 (Hz)', { range: [f1hi, f1lo] }),
      `vowels-${voice}`,
    ),
  };
}
