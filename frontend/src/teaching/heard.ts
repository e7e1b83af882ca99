/**
 * What an utterance sounded like, in plain words, and how each vowel is coming along (pure).
 *
 * The server says, per utterance, which of the five vowels it is nearest to and how far (Bark,
 * in the robot's voice: `nearest_vowel`, `nearest_bark`, `closeness`, `vowel_bark` of the tick
 * state). `describeHeard` turns that into "close to /ɑ/ (0.6 Bark)". `VowelProgress` keeps, per
 * vowel, the utterances aimed at it (the synthetic teacher's target, else the vowel the person
 * says they teach): best and current distance and the trend of the last few.
 */
import type { TickState } from '../protocol/messages';

export type Heard = Pick<TickState, 'nearest_vowel' | 'nearest_bark' | 'closeness' | 'vowel_bark'>;

/** "close to /ɑ/ (0.6 Bark)", "near /ɛ/ (1.4 Bark)", "far from every vowel (nearest /ʊ/, 3.2 Bark)"; null when unknown. */
export function describeHeard(heard: Heard, ipa: (vowel: string) => string): string | null {
  if (heard.nearest_vowel === null || heard.nearest_bark === null) return null;
  const v = `/${ipa(heard.nearest_vowel)}/`;
  const d = `${heard.nearest_bark.toFixed(1)} Bark`;
  switch (heard.closeness) {
    case 'close':
      return `close to ${v} (${d})`;
    case 'near':
      return `near ${v} (${d})`;
    default:
      return `far from every vowel (nearest ${v}, ${d})`;
  }
}

/** How far (Bark) an utterance is from `vowel`, in words ("1.8 Bark from /ɑ/"); null when unknown. */
export function distanceTo(heard: Heard, vowel: string, ipa: (vowel: string) => string): string | null {
  const d = heard.vowel_bark?.[vowel];
  return d === undefined ? null : `${d.toFixed(1)} Bark from /${ipa(vowel)}/`;
}

export type Trend = 'better' | 'worse' | 'steady' | 'new';

export interface VowelRow {
  vowel: string;
  /** Utterances aimed at it. */
  count: number;
  best: number;
  current: number;
  trend: Trend;
}

/** Mean of the newest `TREND_WINDOW` against the `TREND_WINDOW` before; a change under `TREND_BARK` is steady. */
export const TREND_WINDOW = 5;
export const TREND_BARK = 0.2;

function mean(xs: number[]): number {
  return xs.reduce((a, b) => a + b, 0) / xs.length;
}

/** Per vowel, the Bark distances of the utterances aimed at it (newest last). */
export class VowelProgress {
  private readonly distances = new Map<string, number[]>();

  clear(): void {
    this.distances.clear();
  }

  /** An utterance aimed at `aim` (null: no aim known, ignored) that the server measured. */
  add(aim: string | null, heard: Heard): void {
    const d = aim === null ? undefined : heard.vowel_bark?.[aim];
    if (aim === null || d === undefined) return;
    const list = this.distances.get(aim) ?? [];
    list.push(d);
    if (list.length > 500) list.shift();
    this.distances.set(aim, list);
  }

  /** One row per vowel of `order` that has been aimed at. */
  rows(order: readonly string[]): VowelRow[] {
    const out: VowelRow[] = [];
    for (const vowel of order) {
      const list = this.distances.get(vowel);
      if (list === undefined || list.length === 0) continue;
      const recent = list.slice(-TREND_WINDOW);
      const before = list.slice(-2 * TREND_WINDOW, -TREND_WINDOW);
      let trend: Trend = 'new';
      if (before.length > 0) {
        const change = mean(recent) - mean(before);
        trend = change < -TREND_BARK ? 'better' : change > TREND_BARK ? 'worse' : 'steady';
      }
      out.push({ vowel, count: list.length, best: Math.min(...list), current: list[list.length - 1], trend });
    }
    return out;
  }
}
