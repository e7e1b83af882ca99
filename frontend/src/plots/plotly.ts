/**
 * plotly.js, loaded on first use: a dynamic import of `plotly.js/lib/core`, plotly's core with
 * the one trace type it registers by default, `scatter` — the only one the charts draw (every
 * figure of figures.ts and host/curve.ts is a scatter trace). Vite puts it in a chunk of its own,
 * about a quarter of the full bundle, so the page paints and the first babble plays before it
 * is fetched. Bundled from npm, served by the app's own server: no CDN.
 */
import type * as PlotlyModule from 'plotly.js';
import { probe } from '../diagnostics';

/** The API object (newPlot, react, extendTraces, purge…). */
export type Plotly = typeof PlotlyModule;

let loading: Promise<Plotly> | null = null;

export function loadPlotly(): Promise<Plotly> {
  if (loading === null) {
    const t0 = performance.now();
    loading = import('plotly.js/lib/core').then((m) => {
      if (probe !== null) probe.plotlyLoadMs = performance.now() - t0;
      return ((m as { default?: Plotly }).default ?? m) as Plotly;
    });
    loading.catch(() => {
      loading = null;
    });
  }
  return loading;
}
