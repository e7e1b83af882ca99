/**
 * The host page's board: what it shows of every robot, from the snapshots of the feed (pure).
 *
 * `mergeSnapshot(board, snapshot)`:
 * - a snapshot older than the board (a poll answered after a newer socket message) is ignored;
 * - robots are listed by id (oldest first, as the server lists them), without those the page has
 *   just deleted (`hidden`: the next snapshots may still carry them for a second);
 * - a robot that did not change keeps the very same entry object, so its card is not redrawn;
 * - each robot's **last reward** (which the snapshot does not name) is the label whose count
 *   went up since the previous snapshot; on first sight, the newest step of its curve's balance
 *   (+1 good, −1 bad); otherwise the one known before.
 */
import type { HostRobot, HostSnapshot, Label } from '../protocol/messages';

export interface BoardRobot {
  robot: HostRobot;
  lastReward: Label | null;
  /** Changes whenever anything shown of the robot changes. */
  version: string;
}

export interface Board {
  time: number;
  live: number;
  connections: number;
  robots: BoardRobot[];
}

const LABELS: readonly Label[] = ['good', 'none', 'bad'];

/** A key that changes whenever anything shown of `robot` changes. */
export function robotVersion(robot: HostRobot): string {
  const last = robot.curve.at(-1);
  return JSON.stringify([
    robot.name,
    robot.learner,
    robot.voice,
    robot.live,
    robot.pages,
    robot.paused,
    robot.teacher,
    robot.ticks,
    robot.contexts,
    robot.reward_balance,
    LABELS.map((l) => robot.rewards[l] ?? 0),
    robot.last_distance,
    robot.curve.length,
    last?.tick ?? null,
    last?.balance ?? null,
    last?.distance ?? null,
  ]);
}

/** The newest step of the curve's balance: +1 good, −1 bad; null when it never moved. */
export function lastRewardFromCurve(robot: HostRobot): Label | null {
  for (let i = robot.curve.length - 1; i > 0; i -= 1) {
    const step = robot.curve[i].balance - robot.curve[i - 1].balance;
    if (step > 0) return 'good';
    if (step < 0) return 'bad';
  }
  return null;
}

/** Which reward came since `before` (null when no count went up). */
export function rewardSince(before: HostRobot, after: HostRobot): Label | null {
  const grown = LABELS.filter((l) => (after.rewards[l] ?? 0) > (before.rewards[l] ?? 0));
  if (grown.length <= 1) return grown[0] ?? null;
  // Several in one second: the curve's newest step decides between good and bad.
  const fromCurve = lastRewardFromCurve(after);
  return fromCurve !== null && grown.includes(fromCurve) ? fromCurve : grown[grown.length - 1];
}

export function mergeSnapshot(board: Board | null, snapshot: HostSnapshot, hidden: ReadonlySet<number> = new Set()): Board {
  if (board !== null && snapshot.time < board.time) return board;
  const previous = new Map((board?.robots ?? []).map((entry) => [entry.robot.id, entry]));
  const robots = snapshot.data
    .filter((robot) => !hidden.has(robot.id))
    .sort((a, b) => a.id - b.id)
    .map((robot): BoardRobot => {
      const version = robotVersion(robot);
      const before = previous.get(robot.id);
      if (before === undefined) return { robot, lastReward: lastRewardFromCurve(robot), version };
      if (before.version === version) return before;
      return { robot, lastReward: rewardSince(before.robot, robot) ?? before.lastReward, version };
    });
  return { time: snapshot.time, live: snapshot.live, connections: snapshot.connections, robots };
}

/** "live", "live, paused" or "idle" (no page connected). */
export function robotStatus(robot: HostRobot): string {
  if (!robot.live) return 'idle';
  return robot.paused ? 'live, paused' : 'live';
}

/** Who teaches a live robot, in words (null when not live: a robot waiting for its page to come back keeps its teacher). */
export function teacherText(robot: HostRobot): string | null {
  if (!robot.live) return null;
  switch (robot.teacher) {
    case null:
      return null;
    case 'human':
      return 'a student';
    default:
      return `synthetic (${robot.teacher})`;
  }
}
