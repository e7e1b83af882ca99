import { describe, expect, it } from 'vitest';
import type { PbToken, VowelTable } from '../api/rest';
import type { TickState } from '../protocol/messages';
import { convergenceFigure, fading, pcaContexts, pcaFigure, planConvergenceUpdate, spectrumFigure, spectrumFrequencies, vowelChartFigure, vowelColor } from './figures';
import { TeachingSeries } from './series';

function tick(n: number, more: Partial<TickState> = {}): TickState {
  return {
    type: 'state',
    tick: n,
    time: n,
    context_id: 1,
    is_new_context: false,
    reason: 'spoke',
    utterance_id: 100 + n,
    action: null,
    hl: null,
    pca: [n, -n],
    target_pca: null,
    vowel_pca: null,
    target: null,
    distance: null,
    estimate_distance: null,
    formants: [700, 1100, 2400],
    spectrum_db: [-10, -20, -30, -40],
    rewards: [],
    reward_balance: n,
    contexts: 1,
    nearest_vowel: null,
    nearest_bark: null,
    closeness: null,
    vowel_bark: null,
    ...more,
  };
}

type Trace = { uid: string; x: number[]; y: number[]; text?: string[]; name?: string };
const traces = (f: { data: unknown[] }) => f.data as Trace[];
const byUid = (f: { data: unknown[] }, uid: string) => traces(f).find((t) => t.uid === uid)!;

describe('TeachingSeries', () => {
  it('collects PCA points per context, the current action, targets and distances', () => {
    const s = new TeachingSeries();
    s.push(tick(1, { target: 'a', distance: 0.5, target_pca: [3, 3] }));
    s.push(tick(2, { context_id: 2, target: 'i', distance: 0.4 }));
    s.push(tick(3, { target: 'a', distance: 0.3 }));
    s.push(tick(4, { utterance_id: null, pca: null, reason: 'own voice' })); // a silent tick
    expect(s.pca.get(1)).toEqual({ x: [1, 3], y: [-1, -3] });
    expect(s.pca.get(2)).toEqual({ x: [2], y: [-2] });
    expect(s.current).toEqual({ contextId: 1, x: 3, y: -3 });
    expect(s.targets.get(1)).toEqual({ x: 3, y: 3, vowel: 'a' });
    expect(s.distance.get('a')).toEqual({ ticks: [1, 3], values: [0.5, 0.3] });
    expect(s.balance.values).toEqual([1, 2, 3, 4]);
    expect(s.last?.utteranceId).toBe(103);
    expect(s.pcaPoints).toBe(3);
  });

  it('ignores a repeated tick, restarts on an older one, and caps its trajectories', () => {
    const s = new TeachingSeries(5);
    for (let i = 1; i <= 8; i++) s.push(tick(i));
    s.push(tick(8));
    expect(s.pca.get(1)?.x).toEqual([4, 5, 6, 7, 8]);
    expect(s.balance.ticks).toHaveLength(5);
    s.push(tick(2));
    expect(s.ticks).toBe(1);
    expect(s.pca.get(1)?.x).toEqual([2]);
  });
});

describe('figures', () => {
  it('PCA: one trajectory per context, the current action highlighted, the target marked', () => {
    const s = new TeachingSeries();
    s.push(tick(1, { target_pca: [5, 5], target: 'e' }));
    s.push(tick(2));
    s.push(tick(3, { context_id: 4 }));
    const f = pcaFigure(s);
    expect(byUid(f, 'ctx-1').x).toEqual([1, 2]);
    expect(byUid(f, 'ctx-4').x).toEqual([3]);
    expect(byUid(f, 'current')).toMatchObject({ x: [3], y: [-3] });
    expect(byUid(f, 'target-e')).toMatchObject({ x: [5], y: [5], text: ['/e/'] });
    expect(f.layout.title).toEqual(expect.objectContaining({ text: expect.any(String) }));
  });

  it("PCA: coloured by the vowel each context learns (the person's too), its target from vowel_pca, older points fading", () => {
    const s = new TeachingSeries();
    const vowels = { a: [4, 0], i: [-4, 1], e: [0, 0], ae: [1, 1], u: [2, -3] };
    s.push(tick(1, { vowel_pca: vowels }), 'i'); // the person teaches /i/
    s.push(tick(2, { context_id: 2, vowel_pca: vowels }), null); // nothing said: no vowel, no target
    s.push(tick(3, { vowel_pca: { ...vowels, i: [-5, 1] } }), 'i');
    const f = pcaFigure(s);
    const ctx = byUid(f, 'ctx-1') as Trace & { line: { color: string }; marker: { opacity: number[] } };
    expect(ctx.name).toBe('context 1 (/i/)');
    expect(ctx.line.color).toBe(vowelColor('i'));
    expect(ctx.marker.opacity[0]).toBeLessThan(ctx.marker.opacity[1]);
    expect(byUid(f, 'target-i')).toMatchObject({ x: [-5], y: [1] }); // the latest coordinates
    expect(traces(f).filter((t) => t.uid.startsWith('target-')).map((t) => t.uid)).toEqual(['target-i']);
    expect(byUid(f, 'ctx-2').name).toBe('context 2');
  });

  it('PCA: one context shown alone, with its target; the current utterance only when it is in it', () => {
    const s = new TeachingSeries();
    s.push(tick(1, { target: 'a', target_pca: [3, 3] }));
    s.push(tick(2, { context_id: 2, target: 'u', target_pca: [1, 1] }));
    expect(pcaContexts(s)).toEqual([{ contextId: 1, vowel: 'a' }, { contextId: 2, vowel: 'u' }]);
    const alone = pcaFigure(s, 1);
    expect(traces(alone).map((t) => t.uid)).toEqual(['ctx-1', 'target-a', 'current']);
    expect(byUid(alone, 'current').x).toEqual([]); // the current utterance is context 2's
    expect((alone.layout.title as { text: string }).text).toBe('Context 1 in PCA space');
    expect(byUid(pcaFigure(s, 2), 'current')).toMatchObject({ x: [2], y: [-2] });
    expect((pcaFigure(s, 9).layout.annotations as { text: string }[])[0].text).toBe('context 9 has said nothing yet');
  });

  it('convergence: distance per vowel under a synthetic teacher, else the reward balance', () => {
    const s = new TeachingSeries();
    s.push(tick(1));
    s.push(tick(2));
    expect(traces(convergenceFigure(s)).map((t) => t.uid)).toEqual(['balance']);
    expect((convergenceFigure(s).layout.title as { text: string }).text).toBe('Reward balance');
    s.push(tick(3, { target: 'u', distance: 0.2 }));
    s.push(tick(4, { target: 'a', distance: 0.3 }));
    const f = convergenceFigure(s);
    expect(traces(f).map((t) => [t.uid, t.name, t.y])).toEqual([
      ['dist-a', '/a/ utterance', [0.3]],
      ['dist-u', '/u/ utterance', [0.2]],
    ]);
  });

  it("convergence: the learner's estimate beside each vowel's utterances, when the server sends it", () => {
    const s = new TeachingSeries();
    s.push(tick(1, { target: 'a', distance: 0.5, estimate_distance: 0.4 }));
    s.push(tick(2, { target: 'a', distance: 0.6, estimate_distance: 0.3 }));
    s.push(tick(3, { target: 'u', distance: 0.2 }));
    expect(traces(convergenceFigure(s)).map((t) => [t.uid, t.name, t.x, t.y])).toEqual([
      ['dist-a', '/a/ utterance', [1, 2], [0.5, 0.6]],
      ['est-a', '/a/ estimate', [1, 2], [0.4, 0.3]],
      ['dist-u', '/u/ utterance', [3], [0.2]],
    ]);
  });

  it('plans extendTraces for grown traces and a redraw for new or trimmed ones', () => {
    const s = new TeachingSeries(4);
    s.push(tick(1, { target: 'a', distance: 0.5 }));
    const first = convergenceFigure(s);
    expect(planConvergenceUpdate(null, first)).toEqual({ kind: 'react' });
    const drawn = { uids: ['dist-a'], lengths: [1] };
    s.push(tick(2, { target: 'a', distance: 0.4 }));
    s.push(tick(3, { target: 'a', distance: 0.3 }));
    expect(planConvergenceUpdate(drawn, convergenceFigure(s))).toEqual({ kind: 'extend', x: [[2, 3]], y: [[0.4, 0.3]], indices: [0] });
    expect(planConvergenceUpdate({ uids: ['dist-a'], lengths: [3] }, convergenceFigure(s))).toEqual({ kind: 'extend', x: [], y: [], indices: [] });
    s.push(tick(4, { target: 'e', distance: 0.3 }));
    expect(planConvergenceUpdate({ uids: ['dist-a'], lengths: [3] }, convergenceFigure(s))).toEqual({ kind: 'react' });
    expect(planConvergenceUpdate({ uids: ['dist-a', 'dist-e'], lengths: [9, 1] }, convergenceFigure(s))).toEqual({ kind: 'react' });
  });

  it('spectrum: 0–5512 Hz with the formants marked', () => {
    expect(spectrumFrequencies(128)[0]).toBeCloseTo(21.5, 1);
    expect(spectrumFrequencies(128)[127]).toBeCloseTo(5491, 0);
    const s = new TeachingSeries();
    s.push(tick(1, { formants: [730, null, 2440] }));
    const f = spectrumFigure(s);
    expect(byUid(f, 'spectrum').y).toEqual([-10, -20, -30, -40]);
    expect(byUid(f, 'formants')).toMatchObject({ x: [730, 2440], text: ['F1 730', 'F3 2440'] });
    expect((f.layout.shapes as unknown[]).length).toBe(2);
    expect((f.layout.title as { text: string }).text).toBe('Spectrum of utterance #101');
  });

  it('vowel chart: the voice’s PB tokens, targets and the robot, both axes reversed', () => {
    const tokens: PbToken[] = [
      { speaker: 'man', vowel: 'a', ipa: 'ɑ', f1: 740, f2: 1070 },
      { speaker: 'man', vowel: 'iy', ipa: 'i', f1: 240, f2: 2280 },
      { speaker: 'child', vowel: 'a', ipa: 'ɑ', f1: 1030, f2: 1370 },
    ];
    const vowels: VowelTable = {
      order: ['a', 'iy'],
      core: ['a'],
      vowels: {
        a: { key: 'a', ipa: 'ɑ', keyword: 'car', core: true, targets: { man: { f1: 730, f2: 1090 } } },
        iy: { key: 'iy', ipa: 'i', keyword: 'heed', core: false, targets: { man: { f1: 270, f2: 2290 } } },
      },
    };
    const s = new TeachingSeries();
    s.push(tick(1, { formants: [600, 1500, 2500] }));
    const f = vowelChartFigure({ tokens, vowels, voice: 'man', series: s });
    expect(byUid(f, 'pb-a').x).toEqual([1070]); // the child's token is not shown for a man's voice
    expect(byUid(f, 'targets')).toMatchObject({ x: [1090], y: [730], text: ['/ɑ/'] }); // core vowels only
    expect(byUid(f, 'robot-latest')).toMatchObject({ x: [1500], y: [600] });
    const xr = (f.layout.xaxis as { range: number[] }).range;
    const yr = (f.layout.yaxis as { range: number[] }).range;
    expect(xr[0]).toBeGreaterThan(xr[1]); // F2 decreases to the right
    expect(yr[0]).toBeGreaterThan(yr[1]); // F1 increases downwards
  });
});

describe('the PCA trajectory for a projector', () => {
  it('colours a context by the vowel it learns, and fades its older points', () => {
    const s = new TeachingSeries();
    for (let n = 1; n <= 4; n++) s.push(tick(n, { target: 'a', target_pca: [0, 0] }));
    const f = pcaFigure(s);
    const ctx = byUid(f, 'ctx-1') as unknown as { name: string; line: { color: string }; marker: { opacity: number[] } };
    expect(ctx.name).toBe('context 1 (/a/)');
    expect(ctx.line.color).toBe(vowelColor('a'));
    expect(ctx.marker.opacity[0]).toBeCloseTo(0.15);
    expect(ctx.marker.opacity[3]).toBe(1);
    expect(fading(1)).toEqual([1]);
  });
});
