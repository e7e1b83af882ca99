import { describe, expect, it } from 'vitest';
import type { RewardAck, UndoAck } from '../protocol/messages';
import {
  forgetPlayed,
  heardAt,
  acknowledge,
  canUndo,
  click,
  connectionLost,
  describeEntry,
  expire,
  initialRewardState,
  notePlayed,
  refused,
  requestUndo,
  sent,
  undoAcknowledged,
  undoSent,
  undoTarget,
  type RewardState,
} from './rewards';

const ack = (utterance_id: number, request_id: number | null, status: RewardAck['status'] = 'applied', label: RewardAck['label'] = 'good'): RewardAck => ({
  type: 'ack',
  utterance_id,
  label,
  status,
  request_id,
  context_id: 1,
});
const undoAck = (utterance_id: number | null, undone: boolean, request_id: number | null, reason = 'undone'): UndoAck => ({
  type: 'undo_ack',
  utterance_id,
  undone,
  reason,
  request_id,
  learner_affected: null,
});

/** Play utterance `id` at `t`, click `label` at `t + 500`, hand it to the socket as request `rid`. */
function rewarded(state: RewardState, id: number, t: number, rid: number, label: 'good' | 'none' | 'bad' = 'good'): RewardState {
  const r = click(notePlayed(state, id, t), label, t + 500);
  expect(r.outcome.kind).toBe('send');
  return sent(r.state, (r.outcome as { key: number }).key, rid);
}

describe('reward clicks', () => {
  it('name the latest played utterance', () => {
    let s = notePlayed(initialRewardState, 16, 0);
    s = notePlayed(s, 17, 1000);
    const r = click(s, 'good', 1300);
    expect(r.outcome).toEqual({ kind: 'send', key: 1, utteranceId: 17, label: 'good' });
    expect(r.state.entries).toMatchObject([{ utteranceId: 17, label: 'good', status: 'pending', requestId: null }]);
  });

  it('are ignored before anything has played', () => {
    expect(click(initialRewardState, 'bad', 0).outcome).toEqual({ kind: 'ignored', reason: 'nothing to reward yet' });
  });

  it('ignore the second click of a double click, even across a new utterance', () => {
    let s = notePlayed(initialRewardState, 17, 0);
    const first = click(s, 'good', 900);
    s = notePlayed(first.state, 18, 950); // the next utterance starts between the two clicks
    expect(click(s, 'good', 1100).outcome).toEqual({ kind: 'ignored', reason: 'double click' });
    expect(click(s, 'bad', 1249).outcome).toEqual({ kind: 'ignored', reason: 'double click' });
    expect(click(s, 'good', 1250).outcome).toMatchObject({ kind: 'send', utteranceId: 18 });
  });

  it('give one reward per utterance, until it is undone or failed', () => {
    let s = rewarded(initialRewardState, 17, 0, 1);
    expect(click(s, 'bad', 2000).outcome).toEqual({ kind: 'ignored', reason: 'already rewarded' });
    s = acknowledge(s, ack(17, 1));
    expect(click(s, 'bad', 2000).outcome).toEqual({ kind: 'ignored', reason: 'already rewarded' });
    // a failed send does not block a new try
    let f = notePlayed(initialRewardState, 5, 0);
    const r = click(f, 'good', 100);
    f = sent(r.state, 1, null);
    expect(f.entries[0]).toMatchObject({ status: 'failed', note: 'not connected' });
    expect(click(f, 'good', 1000).outcome).toMatchObject({ kind: 'send', utteranceId: 5 });
  });
});

describe('reward states', () => {
  it('go pending → the ack status, matched by request id', () => {
    let s = rewarded(initialRewardState, 17, 0, 1);
    s = rewarded(s, 18, 1000, 2, 'bad');
    s = acknowledge(s, ack(18, 2, 'late', 'bad'));
    expect(s.entries.map((e) => e.status)).toEqual(['pending', 'late']);
    s = acknowledge(s, ack(17, 1));
    expect(s.entries.map((e) => e.status)).toEqual(['applied', 'late']);
    expect(describeEntry(s.entries[0])).toBe('Good → utterance #17 ✓ applied');
    expect(describeEntry(s.entries[1])).toBe('Bad → utterance #18 — too late: recorded, not learned');
  });

  it('ignore acks for nothing pending, and a second ack for the same request', () => {
    let s = rewarded(initialRewardState, 17, 0, 1);
    expect(acknowledge(s, ack(99, 42))).toBe(s);
    s = acknowledge(s, ack(17, 1, 'duplicate'));
    expect(acknowledge(s, ack(17, 1, 'applied')).entries[0].status).toBe('duplicate');
  });

  it('match an ack without a request id by utterance and label', () => {
    let s = rewarded(initialRewardState, 17, 0, 1, 'none');
    s = acknowledge(s, ack(17, null, 'unknown', 'none'));
    expect(s.entries[0].status).toBe('unknown');
    expect(describeEntry(s.entries[0])).toMatch(/does not know/);
  });

  it('fail when no answer comes in time, or when the connection drops', () => {
    let s = rewarded(initialRewardState, 17, 0, 1); // clicked at 500
    expect(expire(s, 5499).entries[0].status).toBe('pending');
    expect(describeEntry(s.entries[0])).toBe('Good → utterance #17 … pending');
    s = expire(s, 5500);
    expect(s.entries[0]).toMatchObject({ status: 'failed', note: 'no answer from the server' });
    let t = rewarded(initialRewardState, 17, 0, 1);
    t = connectionLost(t);
    expect(t.entries[0].status).toBe('failed');
    expect(describeEntry(t.entries[0])).toBe('Good → utterance #17 ✗ failed: connection lost before the answer');
    // an ack must name the entry's utterance too
    t = rewarded(t, 18, 2000, 1);
    expect(acknowledge(t, ack(17, 1)).entries[1].status).toBe('pending');
  });

  it('fail the newest pending one when the server refuses a reward', () => {
    let s = rewarded(initialRewardState, 17, 0, 1);
    s = refused(s, 'the stage2 teacher is rewarding this robot');
    expect(s.entries[0]).toMatchObject({ status: 'failed', note: 'the stage2 teacher is rewarding this robot' });
    expect(refused(s, 'again')).toBe(s);
  });

  it('keep only the newest entries', () => {
    let s = initialRewardState;
    for (let i = 1; i <= 30; i++) s = rewarded(s, i, i * 1000, i);
    expect(s.entries).toHaveLength(20);
    expect(s.entries[0].utteranceId).toBe(11);
  });
});

describe('undo', () => {
  it('is available for the newest acknowledged reward of this connection only', () => {
    let s = initialRewardState;
    expect(undoTarget(s)).toBe('no reward left to undo');
    s = rewarded(s, 17, 0, 1);
    expect(undoTarget(s)).toBe('wait for the answer to the last reward');
    s = acknowledge(s, ack(17, 1));
    expect(canUndo(s)).toBe(true);
    s = rewarded(s, 18, 1000, 2);
    s = acknowledge(s, ack(18, 2, 'duplicate'));
    expect(undoTarget(s)).toBe('the last reward was not applied');
    s = rewarded(s, 19, 2000, 3);
    s = acknowledge(s, ack(19, 3, 'late'));
    expect(undoTarget(s)).toBe('the last reward was not applied');
    s = rewarded(s, 20, 3000, 4);
    s = acknowledge(s, ack(20, 4));
    expect((undoTarget(s) as { utteranceId: number }).utteranceId).toBe(20);
    expect(canUndo(connectionLost(s))).toBe(false);
  });

  it('goes requested → sent → undone, and then allows a new reward for that utterance', () => {
    let s = acknowledge(rewarded(initialRewardState, 17, 0, 1), ack(17, 1));
    const r = requestUndo(s, 3000);
    expect(r.outcome).toEqual({ kind: 'send', entryKey: 1, utteranceId: 17 });
    s = undoSent(r.state, 2);
    expect(canUndo(s)).toBe(false);
    expect(requestUndo(s, 3100).outcome).toEqual({ kind: 'ignored', reason: 'an undo is already on its way' });
    expect(undoAcknowledged(s, undoAck(17, true, 99))).toBe(s); // someone else's request
    s = undoAcknowledged(s, undoAck(17, true, 2));
    expect(s.entries[0].status).toBe('undone');
    expect(s.lastUndo).toEqual({ utteranceId: 17, undone: true, reason: 'undone' });
    expect(describeEntry(s.entries[0])).toBe('Good → utterance #17 ↶ undone (struck from the history and the balance; the robot keeps what it learned)');
    expect(click(s, 'bad', 4000).outcome).toMatchObject({ kind: 'send', utteranceId: 17, label: 'bad' });
  });

  it('reports a refused undo and keeps the reward', () => {
    let s = acknowledge(rewarded(initialRewardState, 17, 0, 1), ack(17, 1));
    s = undoSent(requestUndo(s, 3000).state, 2);
    s = undoAcknowledged(s, undoAck(null, false, 2, 'the learner has moved on'));
    expect(s.entries[0].status).toBe('applied');
    expect(s.lastUndo).toEqual({ utteranceId: null, undone: false, reason: 'the learner has moved on' });
    expect(canUndo(s)).toBe(true);
  });

  it('fails an undo that could not be sent or got no answer', () => {
    const s = acknowledge(rewarded(initialRewardState, 17, 0, 1), ack(17, 1));
    expect(undoSent(requestUndo(s, 3000).state, null).lastUndo?.reason).toBe('not connected');
    const waiting = undoSent(requestUndo(s, 3000).state, 2);
    expect(expire(waiting, 7999).undo).not.toBeNull();
    const expired = expire(waiting, 8000);
    expect(expired.undo).toBeNull();
    expect(expired.lastUndo?.reason).toBe('no answer from the server');
  });
});

describe('what a click names', () => {
  it('a click right after a new utterance starts is for the one before; a replay makes it current again', () => {
    let s = notePlayed(initialRewardState, 9, 0);
    s = notePlayed(s, 10, 3500);
    expect(heardAt(s, 3600)).toBe(9); // 100 ms into #10: a reaction to #9
    expect(heardAt(s, 3750)).toBe(10);
    s = notePlayed(s, 9, 5000); // Replay of #9
    expect(heardAt(s, 5600)).toBe(9);
    expect(click(s, 'good', 5600).outcome).toMatchObject({ kind: 'send', utteranceId: 9 });
  });

  it('nothing is the utterance just heard after a gallery clip', () => {
    const s = forgetPlayed(notePlayed(initialRewardState, 4, 0));
    expect(heardAt(s, 2000)).toBeNull();
    expect(click(s, 'good', 2000).outcome).toEqual({ kind: 'ignored', reason: 'nothing to reward yet' });
  });
});

describe('multi-level undo', () => {
  it('takes back the rewards newest first, one per press', () => {
    let s = acknowledge(rewarded(initialRewardState, 17, 0, 1), ack(17, 1));
    s = acknowledge(rewarded(s, 18, 2000, 2), ack(18, 2));
    let r = requestUndo(s, 3000);
    expect(r.outcome).toMatchObject({ kind: 'send', utteranceId: 18 });
    s = undoAcknowledged(undoSent(r.state, 3), undoAck(18, true, 3));
    r = requestUndo(s, 3100);
    expect(r.outcome).toMatchObject({ kind: 'send', utteranceId: 17 });
    s = undoAcknowledged(undoSent(r.state, 4), undoAck(17, true, 4));
    expect(s.entries.map((e) => e.status)).toEqual(['undone', 'undone']);
    expect(undoTarget(s)).toBe('no reward left to undo');
  });
});
