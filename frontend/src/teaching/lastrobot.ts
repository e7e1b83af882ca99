/**
 * The robot this browser taught last, per server (localStorage), so that a reload or a browser
 * restart comes back to it: the first screen's Start teaches it again (with its kept token).
 */
import { safe, type TokenStore } from '../api/tokens';

export class LastRobot {
  private readonly key: string;
  constructor(
    private readonly store: TokenStore | null,
    host: string,
  ) {
    this.key = `babbler.lastRobot.${host}`;
  }

  /** The robot id kept, or null. */
  recall(): number | null {
    const raw = safe(() => this.store?.getItem(this.key) ?? null) ?? null;
    const id = raw === null ? NaN : Number(raw);
    return Number.isInteger(id) && id > 0 ? id : null;
  }

  remember(robotId: number): void {
    safe(() => this.store?.setItem(this.key, String(robotId)));
  }

  /** Forget it (the robot was deleted, or its token no longer opens it). */
  forget(robotId: number): void {
    if (this.recall() === robotId) safe(() => this.store?.removeItem(this.key));
  }
}

/** The page's (in a browser; tests build their own). */
export const lastRobot: LastRobot =
  typeof window === 'undefined'
    ? new LastRobot(null, 'localhost')
    : new LastRobot(safe(() => window.localStorage) ?? null, window.location.host);
