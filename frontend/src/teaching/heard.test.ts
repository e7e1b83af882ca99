import { describe, expect, it } from 'vitest';
import { describeHeard, distanceTo, VowelProgress, type Heard } from './heard';

const ipa = (v: string) => ({ a: 'ɑ', e: 'ɛ', u: 'ʊ' })[v] ?? v;
const heard = (nearest: string | null, bark: number | null, closeness: Heard['closeness'], all: Record<string, number> | null = null): Heard => ({
  nearest_vowel: nearest as Heard['nearest_vowel'],
  nearest_bark: bark,
  closeness,
  vowel_bark: all,
});

describe('describeHeard', () => {
  it('says in words how close the utterance came to its nearest vowel', () => {
    expect(describeHeard(heard('a', 0.62, 'close'), ipa)).toBe('close to /ɑ/ (0.6 Bark)');
    expect(describeHeard(heard('e', 1.44, 'near'), ipa)).toBe('near /ɛ/ (1.4 Bark)');
    expect(describeHeard(heard('u', 3.2, 'far'), ipa)).toBe('far from every vowel (nearest /ʊ/, 3.2 Bark)');
    expect(describeHeard(heard(null, null, null), ipa)).toBeNull();
    expect(distanceTo(heard('e', 1, 'close', { a: 2.25, e: 1 }), 'a', ipa)).toBe('2.3 Bark from /ɑ/');
  });
});

describe('VowelProgress', () => {
  it('keeps best and current per aimed vowel, and the trend of the last five against the five before', () => {
    const p = new VowelProgress();
    const aimed = [3, 3, 2.9, 3.1, 3, 2, 1.8, 1.5, 1.6, 1.2];
    for (const d of aimed) p.add('a', heard('e', 1, 'close', { a: d, e: 1 }));
    p.add(null, heard('e', 1, 'close', { a: 0.1, e: 1 })); // no aim: not counted
    p.add('e', heard('e', 1, 'close', { a: 2, e: 1 }));
    expect(p.rows(['a', 'e', 'i'])).toEqual([
      { vowel: 'a', count: 10, best: 1.2, current: 1.2, trend: 'better' },
      { vowel: 'e', count: 1, best: 1, current: 1, trend: 'new' },
    ]);
    for (let i = 0; i < 5; i++) p.add('a', heard('a', 3, 'far', { a: 3, e: 1 }));
    expect(p.rows(['a'])[0].trend).toBe('worse');
  });
});
