/**
 * What the live plots show, accumulated from the robot's tick states (pure data, no plotly).
 *
 * - PCA trajectory (thesis Fig. 6.6, right): per context, the positions `TickState.pca` of the
 *   actions uttered in it, in order; the current action; the vowel each context is learning (the
 *   synthetic teacher's target, or the vowel the person says they teach) and where each vowel's
 *   target lies (`vowel_pca`, else the synthetic teacher's `target_pca`). The robot refits its PCA
 *   as it goes, aligned so that the points already drawn stay where they are (views.ActionPCA).
 * - Convergence (Fig. 6.3 / 6.4): per target vowel, how far (Bark) what the robot *said* was from
 *   it (`vowel_bark[target]`), and `TickState.distance` (unit HL box) with the learner's estimate
 *   (synthetic teacher); the running reward balance (good − bad) over ticks (any teacher).
 * - The last utterance: its spectrum (`spectrum_db`) and formants, and the F1/F2 of the last
 *   few utterances for the vowel chart.
 *
 * Each trajectory keeps at most `maxPoints` points (the oldest go first).
 */
import type { TickState } from '../protocol/messages';

export interface XY {
  x: number[];
  y: number[];
}

export interface Series2 {
  ticks: number[];
  values: number[];
}

export interface Utterance {
  tick: number;
  utteranceId: number;
  contextId: number | null;
  formants: (number | null)[];
  spectrumDb: number[] | null;
}

export class TeachingSeries {
  readonly maxPoints: number;
  /** Bumped on every change, so a view can tell whether to redraw. */
  version = 0;
  ticks = 0;
  lastTick: number | null = null;
  pca = new Map<number, XY>();
  current: { contextId: number; x: number; y: number } | null = null;
  targets = new Map<number, { x: number; y: number; vowel: string | null }>();
  /** Per context, the vowel its latest utterance was aimed at. */
  contextVowel = new Map<number, string>();
  /** Every core vowel's target in the latest PCA coordinates (null until the server sends them). */
  vowelTargets: Record<string, number[]> | null = null;
  distance = new Map<string, Series2>();
  /** Per key as `distance`: the learner's best action's distance after each judged tick. */
  estimate = new Map<string, Series2>();
  /** Per target vowel: how far (Bark) what the robot said was from it (`vowel_bark[target]`). */
  bark = new Map<string, Series2>();
  balance: Series2 = { ticks: [], values: [] };
  last: Utterance | null = null;
  recentFormants: { f1: number; f2: number; tick: number }[] = [];

  constructor(maxPoints = 600) {
    this.maxPoints = maxPoints;
  }

  private push2(s: { ticks: number[]; values: number[] } | XY, a: number, b: number): void {
    if ('ticks' in s) {
      s.ticks.push(a);
      s.values.push(b);
      if (s.ticks.length > this.maxPoints) {
        s.ticks.shift();
        s.values.shift();
      }
    } else {
      s.x.push(a);
      s.y.push(b);
      if (s.x.length > this.maxPoints) {
        s.x.shift();
        s.y.shift();
      }
    }
  }

  /** The series under `key` in `map`, made empty on first use. */
  private static entry<K, V>(map: Map<K, V>, key: K, empty: () => V): V {
    let value = map.get(key);
    if (value === undefined) {
      value = empty();
      map.set(key, value);
    }
    return value;
  }

  /** Forget everything (another robot, or a reconnection that restarted the session). */
  clear(): void {
    this.ticks = 0;
    this.lastTick = null;
    this.pca.clear();
    this.current = null;
    this.targets.clear();
    this.contextVowel.clear();
    this.vowelTargets = null;
    this.distance.clear();
    this.estimate.clear();
    this.bark.clear();
    this.balance = { ticks: [], values: [] };
    this.last = null;
    this.recentFormants = [];
    this.version += 1;
  }

  /** Where `vowel`'s target is drawn (the latest coordinates), or null when unknown. */
  targetOf(vowel: string): { x: number; y: number } | null {
    const xy = this.vowelTargets?.[vowel];
    if (xy !== undefined && xy.length >= 2) return { x: xy[0], y: xy[1] };
    const synthetic = [...this.targets.values()].find((t) => t.vowel === vowel);
    return synthetic === undefined ? null : { x: synthetic.x, y: synthetic.y };
  }

  /** One tick's state; `aim` is the vowel its utterance was aimed at (default: the synthetic teacher's target). */
  push(s: TickState, aim: string | null = s.target): void {
    if (this.lastTick !== null && s.tick <= this.lastTick) {
      // the same tick again (a resend after reconnecting) or an older one: keep the log in order
      if (s.tick === this.lastTick) return;
      this.clear();
    }
    this.ticks += 1;
    this.lastTick = s.tick;
    this.version += 1;
    this.push2(this.balance, s.tick, s.reward_balance);
    const cid = s.context_id;
    if (s.utterance_id !== null) {
      if (s.pca !== null && s.pca.length >= 2 && cid !== null) {
        this.push2(TeachingSeries.entry(this.pca, cid, () => ({ x: [], y: [] })), s.pca[0], s.pca[1]);
        this.current = { contextId: cid, x: s.pca[0], y: s.pca[1] };
      }
      if (cid !== null && aim !== null) this.contextVowel.set(cid, aim);
      this.last = {
        tick: s.tick,
        utteranceId: s.utterance_id,
        contextId: cid,
        formants: s.formants ?? [],
        spectrumDb: s.spectrum_db,
      };
      const [f1, f2] = s.formants ?? [];
      if (typeof f1 === 'number' && typeof f2 === 'number') {
        this.recentFormants.push({ f1, f2, tick: s.tick });
        if (this.recentFormants.length > 12) this.recentFormants.shift();
      }
    }
    if (s.vowel_pca !== null) this.vowelTargets = s.vowel_pca;
    if (cid !== null && s.target_pca !== null && s.target_pca.length >= 2) {
      this.targets.set(cid, { x: s.target_pca[0], y: s.target_pca[1], vowel: s.target });
    }
    const said = s.target === null ? undefined : s.vowel_bark?.[s.target];
    if (s.target !== null && said !== undefined) {
      this.push2(TeachingSeries.entry(this.bark, s.target, () => ({ ticks: [], values: [] })), s.tick, said);
    }
    if (s.distance !== null) {
      const key = s.target ?? (cid === null ? '?' : `context ${cid}`);
      const empty = () => ({ ticks: [], values: [] });
      this.push2(TeachingSeries.entry(this.distance, key, empty), s.tick, s.distance);
      if (s.estimate_distance !== null) {
        this.push2(TeachingSeries.entry(this.estimate, key, empty), s.tick, s.estimate_distance);
      }
    }
  }

  /** Total points in the PCA trajectories (for tests and the probe). */
  get pcaPoints(): number {
    let n = 0;
    for (const xy of this.pca.values()) n += xy.x.length;
    return n;
  }
}
