import { useEffect, useState } from 'react';
import { fetchPbTokens, vowelTable, type PbToken, type VowelTable } from '../api/rest';
import { convergenceFigure, pcaFigure, spectrumFigure, vowelChartFigure } from '../plots/figures';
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
      <LivePlot id="plot-pca" label="The robot's actions per context in PCA space" version={version} load={load} build={() => pcaFigure(series)} />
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
