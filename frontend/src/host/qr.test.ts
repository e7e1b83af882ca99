import { describe, expect, it } from 'vitest';
import { qrMatrix } from './qr';

describe('qrMatrix', () => {
  it('gives a square matrix with the three finder patterns, larger for a longer text', () => {
    const short = qrMatrix('http://192.168.1.20:8000/?robot=3&token=abc');
    const dark = new Set(short.dark.map(([r, c]) => `${r},${c}`));
    expect(short.size % 4).toBe(1); // 21, 25, 29…: 17 + 4 × version
    for (const [r, c] of [[0, 0], [0, short.size - 7], [short.size - 7, 0]]) {
      // a finder pattern: a 7×7 dark ring around a light ring around a 3×3 dark square
      expect(dark.has(`${r},${c}`) && dark.has(`${r + 6},${c + 6}`) && dark.has(`${r + 3},${c + 3}`)).toBe(true);
      expect(dark.has(`${r + 1},${c + 1}`)).toBe(false);
    }
    const long = qrMatrix(`http://192.168.1.20:8000/?robot=3&token=${'x'.repeat(43)}`);
    expect(long.size).toBeGreaterThan(short.size);
  });
});
