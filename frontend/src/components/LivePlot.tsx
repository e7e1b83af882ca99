import { useEffect, useRef, useState } from 'react';
import type { PlotlyHTMLElement } from 'plotly.js';
import { planConvergenceUpdate, PLOT_CONFIG, type Figure } from '../plots/figures';
import { probe } from '../diagnostics';
import { loadPlotly, type Plotly } from '../plots/plotly';

/** Redraw at most this often (ms): ticks can come ten times a second. */
const MIN_INTERVAL_MS = 250;

interface LivePlotProps {
  id: string;
  /** Builds the figure from the current data (called when `version` changes). */
  build: () => Figure;
  /** Changes whenever the data changes. */
  version: string | number;
  /** Append new points with Plotly.extendTraces when only the traces' lengths grew. */
  extend?: boolean;
  label: string;
  /** Load plotly (and draw) once this is true. */
  load: boolean;
}

/**
 * One plotly chart, drawn with Plotly.react (or extended with Plotly.extendTraces), throttled
 * to a few redraws a second; plotly itself is loaded lazily by the first chart on the page.
 */
export function LivePlot({ id, build, version, extend = false, label, load }: LivePlotProps) {
  const ref = useRef<HTMLDivElement>(null);
  const [plotly, setPlotly] = useState<Plotly | null>(null);
  const [error, setError] = useState<string | null>(null);
  const lastDraw = useRef(0);
  const busy = useRef<Promise<unknown>>(Promise.resolve());
  const drawn = useRef<{ uids: string[]; lengths: number[] } | null>(null);
  const buildRef = useRef(build);
  buildRef.current = build;

  useEffect(() => {
    if (!load) return;
    let live = true;
    loadPlotly().then(
      (p) => live && setPlotly(p),
      (e: unknown) => live && setError(`the charts could not be loaded: ${e instanceof Error ? e.message : String(e)}`),
    );
    return () => {
      live = false;
    };
  }, [load]);

  useEffect(() => {
    const el = ref.current;
    if (plotly === null || el === null) return;
    return () => {
      plotly.purge(el);
      drawn.current = null;
    };
  }, [plotly]);

  useEffect(() => {
    const el = ref.current;
    if (plotly === null || el === null) return;
    let frame = 0;
    const draw = () => {
      busy.current = busy.current.then(async () => {
        lastDraw.current = performance.now();
        const fig = buildRef.current();
        const plan = extend ? planConvergenceUpdate(drawn.current, fig) : ({ kind: 'react' } as const);
        const counts = probe === null ? null : (probe.plotDraws[id] ??= { react: 0, extend: 0 });
        if (plan.kind === 'extend') {
          if (plan.indices.length > 0) {
            await plotly.extendTraces(el, { x: plan.x, y: plan.y } as never, plan.indices);
            if (counts) counts.extend += 1;
          }
        } else {
          await plotly.react(el, fig.data, fig.layout, PLOT_CONFIG);
          if (counts) counts.react += 1;
        }
        const data = (el as unknown as PlotlyHTMLElement).data as unknown as { uid?: string; x?: ArrayLike<unknown> }[];
        drawn.current = { uids: data.map((d) => d.uid ?? ''), lengths: data.map((d) => d.x?.length ?? 0) };
      }).catch((e: unknown) => setError(e instanceof Error ? e.message : String(e)));
    };
    const wait = Math.max(0, lastDraw.current + MIN_INTERVAL_MS - performance.now());
    const timer = setTimeout(() => {
      frame = requestAnimationFrame(draw);
    }, wait);
    return () => {
      clearTimeout(timer);
      cancelAnimationFrame(frame);
    };
  }, [plotly, version, extend, id]);

  return (
    <figure className="plot" aria-label={label}>
      <div id={id} ref={ref} className="plot-area" data-testid={id} role="img" aria-label={label} />
      {plotly === null && error === null && <p className="plot-note">{load ? 'Loading the chart…' : 'The chart appears in a moment.'}</p>}
      {error !== null && <p className="plot-note error">{error}</p>}
    </figure>
  );
}
