import { describe, expect, it } from 'vitest';
import { turnCountdown } from './turn';

const awaiting = { utteranceId: 7, since: 10_000, until: 25_000 };

describe('turnCountdown', () => {
  it('counts down the time in which a reward is learned, then says a later one is only recorded', () => {
    expect(turnCountdown(awaiting, 10_500, 3)).toBe('The robot waits for your reward: 3 s left for it to learn from it (it waits 15 s)');
    expect(turnCountdown(awaiting, 12_900, 3)).toBe('The robot waits for your reward: 1 s left for it to learn from it (it waits 13 s)');
    expect(turnCountdown(awaiting, 13_100, 3)).toBe(
      'Too late for the robot to learn from utterance #7 (it learns from a reward within 3 s): a reward now is only recorded; it waits 12 s more',
    );
    expect(turnCountdown(awaiting, 25_000, 3)).toBeNull();
  });

  it('counts the wait alone when the reward window is unknown', () => {
    expect(turnCountdown(awaiting, 20_000, null)).toBe('The robot waits for your reward: 5 s');
  });
});
