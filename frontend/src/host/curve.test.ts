import { describe, expect, it } from 'vitest';
import { curveFigure, curveSeries, curveSummary } from './curve';
import { curve } from './fixtures';

describe('curveSeries', () => {
  it('is the distance over the judged ticks when any tick has one', () => {
    const s = curveSeries(curve(10, [0, 1, 1, 2], [null, 0.5, null, 0.25]));
    expect(s).toEqual({ kind: 'distance', x: [11, 13], y: [0.5, 0.25] });
  });

  it('is the running balance over every tick under a human teacher', () => {
    expect(curveSeries(curve(3, [0, 1, 0, -1]))).toEqual({ kind: 'balance', x: [3, 4, 5, 6], y: [0, 1, 0, -1] });
    expect(curveSeries([])).toEqual({ kind: 'balance', x: [], y: [] });
  });
});

describe('curveSummary', () => {
  it('says what the chart shows', () => {
    expect(curveSummary({ kind: 'distance', x: [11, 13], y: [0.5, 0.25] })).toBe('Distance to the target, ticks 11–13: 0.50 → 0.25.');
    expect(curveSummary({ kind: 'balance', x: [3, 4, 5], y: [0, 2, 3] })).toBe('Reward balance, ticks 3–5: 0 → +3.');
    expect(curveSummary({ kind: 'balance', x: [7], y: [-2] })).toBe('Reward balance, tick 7: -2 → -2.');
    expect(curveSummary({ kind: 'balance', x: [], y: [] })).toBe('No ticks yet.');
  });
});

describe('curveFigure', () => {
  it('draws one trace of the series, a step line for the balance, a zero-based axis for the distance', () => {
    const balance = curveFigure(curveSeries(curve(1, [0, 1, 2])));
    expect(balance.data).toHaveLength(1);
    expect(balance.data[0]).toMatchObject({ uid: 'balance', mode: 'lines', x: [1, 2, 3], y: [0, 1, 2], line: { shape: 'hv' } });
    expect((balance.layout.yaxis as { title: { text: string } }).title.text).toBe('good − bad');
    const distance = curveFigure(curveSeries(curve(1, [0, 0], [0.4, 0.3])));
    expect(distance.data[0]).toMatchObject({ uid: 'distance', y: [0.4, 0.3] });
    expect((distance.layout.yaxis as { rangemode: string }).rangemode).toBe('tozero');
    expect(distance.layout.annotations).toEqual([]);
  });

  it('marks a lone point and says when there is nothing yet', () => {
    expect(curveFigure({ kind: 'balance', x: [5], y: [1] }).data[0]).toMatchObject({ mode: 'markers' });
    const empty = curveFigure({ kind: 'balance', x: [], y: [] });
    expect((empty.layout.annotations as { text: string }[])[0].text).toBe('no ticks yet');
    expect((empty.layout.xaxis as { visible: boolean }).visible).toBe(false);
    expect((curveFigure({ kind: 'balance', x: [5], y: [1] }).layout.yaxis as { visible: boolean }).visible).toBe(true);
  });
});
