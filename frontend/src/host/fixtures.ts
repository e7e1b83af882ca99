/** Host snapshots for the unit tests (the JSON the server sends, as validated). */
import type { CurvePoint, HostRobot, HostSnapshot } from '../protocol/messages';

export function hostRobot(id: number, extra: Partial<HostRobot> = {}): HostRobot {
  return {
    id,
    name: `Robot ${id}`,
    learner: 'default',
    voice: 'child',
    live: false,
    pages: 0,
    paused: null,
    teacher: null,
    ticks: 0,
    contexts: 0,
    reward_balance: 0,
    rewards: { good: 0, none: 0, bad: 0 },
    last_distance: null,
    curve: [],
    ...extra,
  };
}

/** Curve points for ticks `from`… with these balances (and distances, when given). */
export function curve(from: number, balances: number[], distances: (number | null)[] = []): CurvePoint[] {
  return balances.map((balance, i) => ({ tick: from + i, balance, distance: distances[i] ?? null }));
}

export function hostSnapshot(time: number, data: HostRobot[]): HostSnapshot {
  return { type: 'host', time, count: data.length, live: data.filter((r) => r.live).length, connections: 1, data };
}
