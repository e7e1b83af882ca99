import { describe, expect, it } from 'vitest';
import { lastRewardFromCurve, mergeSnapshot, robotStatus, teacherText } from './board';
import { curve, hostRobot, hostSnapshot } from './fixtures';

describe('mergeSnapshot', () => {
  it('lists the robots by id, with the counts of the snapshot', () => {
    const board = mergeSnapshot(null, hostSnapshot(10, [hostRobot(5), hostRobot(2, { live: true })]));
    expect(board.robots.map((e) => e.robot.id)).toEqual([2, 5]);
    expect(board).toMatchObject({ time: 10, live: 1, connections: 1 });
  });

  it('ignores a snapshot older than the board (a late poll), takes a newer one', () => {
    const newer = mergeSnapshot(null, hostSnapshot(20, [hostRobot(1, { ticks: 40 })]));
    expect(mergeSnapshot(newer, hostSnapshot(19, [hostRobot(1, { ticks: 38 })]))).toBe(newer);
    const next = mergeSnapshot(newer, hostSnapshot(21, [hostRobot(1, { ticks: 41 })]));
    expect(next.robots[0].robot.ticks).toBe(41);
  });

  it('drops robots the snapshot no longer has, and hides the ones the page deleted', () => {
    const board = mergeSnapshot(null, hostSnapshot(1, [hostRobot(1), hostRobot(2), hostRobot(3)]));
    const next = mergeSnapshot(board, hostSnapshot(2, [hostRobot(1), hostRobot(3)]), new Set([3]));
    expect(next.robots.map((e) => e.robot.id)).toEqual([1]);
  });

  it('keeps the same entry for a robot that did not change, a new one when it did', () => {
    const a = hostRobot(1, { curve: curve(1, [0, 1]) });
    const board = mergeSnapshot(null, hostSnapshot(1, [a, hostRobot(2)]));
    const next = mergeSnapshot(board, hostSnapshot(2, [structuredClone(a), hostRobot(2, { ticks: 1, curve: curve(1, [0]) })]));
    expect(next.robots[0]).toBe(board.robots[0]);
    expect(next.robots[1]).not.toBe(board.robots[1]);
    // a new tick at the end of a full curve (same length) is a change too
    const slid = mergeSnapshot(next, hostSnapshot(3, [hostRobot(1, { curve: curve(2, [1, 1]) }), next.robots[1].robot]));
    expect(slid.robots[0]).not.toBe(next.robots[0]);
  });

  it('names the last reward from the counts that went up, and keeps it while nothing new comes', () => {
    const start = hostRobot(1, { rewards: { good: 2, none: 0, bad: 1 }, reward_balance: 1 });
    let board = mergeSnapshot(null, hostSnapshot(1, [start]));
    expect(board.robots[0].lastReward).toBeNull(); // no curve: not known yet
    board = mergeSnapshot(board, hostSnapshot(2, [{ ...start, ticks: 1, rewards: { good: 2, none: 1, bad: 1 } }]));
    expect(board.robots[0].lastReward).toBe('none');
    board = mergeSnapshot(board, hostSnapshot(3, [{ ...start, ticks: 2, rewards: { good: 2, none: 1, bad: 1 } }]));
    expect(board.robots[0].lastReward).toBe('none');
    board = mergeSnapshot(board, hostSnapshot(4, [{ ...start, ticks: 3, rewards: { good: 2, none: 1, bad: 2 }, reward_balance: 0 }]));
    expect(board.robots[0].lastReward).toBe('bad');
  });

  it('with several rewards in one snapshot, the curve’s newest step decides', () => {
    const before = hostRobot(1, { rewards: { good: 0, none: 0, bad: 0 }, curve: curve(1, [0]) });
    const after = hostRobot(1, { rewards: { good: 1, none: 0, bad: 1 }, curve: curve(1, [0, -1, 0]) });
    const board = mergeSnapshot(mergeSnapshot(null, hostSnapshot(1, [before])), hostSnapshot(2, [after]));
    expect(board.robots[0].lastReward).toBe('good');
  });

  it('on first sight takes the last reward from the curve', () => {
    expect(lastRewardFromCurve(hostRobot(1, { curve: curve(1, [0, 1, 1, 0, 0]) }))).toBe('bad');
    expect(lastRewardFromCurve(hostRobot(1, { curve: curve(1, [3, 4]) }))).toBe('good');
    expect(lastRewardFromCurve(hostRobot(1, { curve: curve(1, [2, 2, 2]) }))).toBeNull();
    expect(mergeSnapshot(null, hostSnapshot(1, [hostRobot(1, { curve: curve(1, [0, 1]) })])).robots[0].lastReward).toBe('good');
  });
});

describe('robot status words', () => {
  it('says live, paused or idle, and who teaches', () => {
    expect(robotStatus(hostRobot(1))).toBe('idle');
    expect(robotStatus(hostRobot(1, { live: true, pages: 1, paused: false }))).toBe('live');
    expect(robotStatus(hostRobot(1, { live: true, pages: 1, paused: true }))).toBe('live, paused');
    expect(teacherText(hostRobot(1))).toBeNull();
    expect(teacherText(hostRobot(1, { live: true, teacher: 'human' }))).toBe('a student');
    expect(teacherText(hostRobot(1, { live: true, teacher: 'stage2' }))).toBe('synthetic (stage2)');
    expect(teacherText(hostRobot(1, { live: false, teacher: 'stage2' }))).toBeNull(); // its page left
  });
});
