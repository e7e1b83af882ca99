import type { VowelTable } from '../api/rest';
import type { TeachingController } from '../teaching/controller';
import type { Trend } from '../teaching/heard';
import { ipaOf } from './useVowels';

const TREND_TEXT: Record<Trend, string> = { better: '▼ getting closer', worse: '▲ drifting away', steady: '● steady', new: '…' };

/**
 * One tile per vowel being taught, in large type for the back of a room: the best and the
 * current distance (Bark) of the utterances aimed at it, and their trend.
 */
export function ProgressStrip({ controller, vowels, version }: { controller: TeachingController; vowels: VowelTable | null; version: number }) {
  const rows = controller.progress.rows(vowels?.core ?? []);
  const ipa = ipaOf(vowels);
  void version; // redrawn with the series
  return (
    <section className="progress-strip" aria-label="Progress per vowel" data-testid="progress-strip">
      {rows.length === 0 ? (
        <p className="hint">Progress per vowel shows here once the robot aims at a vowel (say which one you teach, or let the synthetic teacher choose).</p>
      ) : (
        rows.map((r) => (
          <div key={r.vowel} className={`progress-tile trend-${r.trend}`} data-testid={`progress-${r.vowel}`}>
            <span className="progress-vowel">/{ipa(r.vowel)}/</span>
            <span className="progress-now" title="Bark distance of the latest utterance aimed at this vowel (under 1: it sounds like it)">
              now {r.current.toFixed(1)}
            </span>
            <span className="progress-best" title="the closest any utterance came (Bark)">best {r.best.toFixed(1)}</span>
            <span className="progress-trend">{TREND_TEXT[r.trend]}</span>
          </div>
        ))
      )}
    </section>
  );
}
