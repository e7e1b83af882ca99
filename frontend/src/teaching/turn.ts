/**
 * Turn-taking's countdown in words (pure). The robot waits for the reward of its last utterance
 * up to the turn timeout, but learns from it only within the reward window after it spoke (the
 * server says both in its welcome); past the window a reward still ends the wait and is recorded,
 * not learned. So the countdown says which of the two the teacher is in.
 */

export interface Awaiting {
  utteranceId: number;
  /** `performance.now()` when the utterance started playing here (ms). */
  since: number;
  /** When the robot stops waiting (ms). */
  until: number;
}

/** The countdown's text at `now` (ms), or null once the wait is over; `rewardWindow` in s (null: unknown). */
export function turnCountdown(awaiting: Awaiting, now: number, rewardWindow: number | null): string | null {
  const waits = Math.ceil((awaiting.until - now) / 1000);
  if (waits <= 0) return null;
  if (rewardWindow === null) return `The robot waits for your reward: ${waits} s`;
  const learns = Math.ceil((awaiting.since + rewardWindow * 1000 - now) / 1000);
  if (learns > 0) return `The robot waits for your reward: ${learns} s left for it to learn from it (it waits ${waits} s)`;
  return `Too late for the robot to learn from utterance #${awaiting.utteranceId} (it learns from a reward within ${rewardWindow} s): a reward now is only recorded; it waits ${waits} s more`;
}
