import { useEffect, useId, useState } from 'react';
import { fetchPbTokens, vowelTable, type PbToken, type VowelTable } from '../api/rest';
import { convergenceFigure, pcaContexts, pcaFigure, spectrumFigure, vowelChartFigure } from '../plots/figures';
import type { TeachingSeries } from '../plots/series';
import { LivePlot } from './LivePlot';

interface Props {
  series: TeachingSeries;
  version: number;
  voice: string;
  /** The first tick of a session is in (its sound already plays): the charts are needed now. */
  active: boolean;
}

/** How long after the page opens the charts load on their own (ms). */
const IDLE_LOAD_MS = 2500;

/** The four live charts (plotly, loaded lazily). */
/**
 * plotly.js is 4.6 MB of script: parsing it holds the page's main thread for the best part of a
 * second. So it is not loaded with the page but when a session starts, or a few seconds after
 * the page opened when the browser is idle, whichever comes first; the first paint (and a sound
 * check made at once) never waits for it.
 */
export function Plots({ series, version, voice, active }: Props) {
  const [idle, setIdle] = useState(false);
  useEffect(() => {
    const timer = setTimeout(() => {
      if (typeof requestIdleCallback === 'function') requestIdleCallback(() => setIdle(true), { timeout: 2000 });
      else setIdle(true);
    }, IDLE_LOAD_MS);
    return () => clearTimeout(timer);
  }, []);
  const load = active || idle;
  const [tokens, setTokens] = useState<PbToken[]>([]);
  const [vowels, setVowels] = useState<VowelTable | null>(null);
  const [error, setError] = useState<string | null>(null);

  useEffect(() => {
    let live = true;
    Promise.all([fetchPbTokens(), vowelTable()]).then(
      ([t, v]) => {
        if (!live) return;
        setTokens(t);
        setVowels(v);
      },
      (e: unknown) => live && setError(`vowel data: ${e instanceof Error ? e.message : String(e)}`),
    );
    return () => {
      live = false;
    };
  }, []);

  return (
    <section className="plots" aria-label="Live charts">
      <PcaPlot series={series} version={version} load={load} />
      <LivePlot id="plot-convergence" label="What the robot said: distance to the target in Bark, or the reward balance" version={version} load={load} extend build={() => convergenceFigure(series)} />
      <LivePlot id="plot-spectrum" label="Spectrum of the last utterance with its formants" version={version} load={load} build={() => spectrumFigure(series)} />
      <LivePlot
        id="plot-vowels"
        label="F1-F2 vowel chart with Peterson and Barney speakers, targets and the robot"
        version={`${version}-${tokens.length}-${vowels ? 1 : 0}-${voice}`}
        load={load}
        build={() => vowelChartFigure({ tokens, vowels, voice, series })}
      />
      {error && (
        <p className="error" role="alert">
          {error}
        </p>
      )}
    </section>
  );
}

/**
 * The PCA trajectories with a "Show" choice: every context, or one alone (a context the robot
 * forgot stays chosen and says so). A native select: labelled, and keyboard-operable as it is.
 */
function PcaPlot({ series, version, load }: { series: TeachingSeries; version: number; load: boolean }) {
  const id = useId();
  const [only, setOnly] = useState<number | null>(null);
  const contexts = pcaContexts(series);
  void version; // the choices follow the series
  return (
    <div className="pca-plot">
      <div className="field plot-control">
        <label htmlFor={`${id}-show`}>Show</label>
        <select
          id={`${id}-show`}
          value={only ?? ''}
          onChange={(e) => setOnly(e.target.value === '' ? null : Number(e.target.value))}
          data-testid="pca-context"
        >
          <option value="">every context</option>
          {contexts.map((c) => (
            <option key={c.contextId} value={c.contextId}>
              context {c.contextId} alone{c.vowel === null ? '' : ` (/${c.vowel}/)`}
            </option>
          ))}
        </select>
      </div>
      <LivePlot
        id="plot-pca"
        label={only === null ? "The robot's actions per context in PCA space" : `The robot's actions in context ${only}, in PCA space`}
        version={`${version}-${only ?? 'all'}`}
        load={load}
        build={() => pcaFigure(series, only)}
      />
    </div>
  );
}
