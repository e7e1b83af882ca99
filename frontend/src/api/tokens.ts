/**
 * Access tokens, as the page presents them (the server decides what they open).
 *
 * - The **page token** comes with the page's address, `?token=…` (a join link, or the host's
 *   own token) or its fragment, `#token=…` (which the browser never sends to the server, so no
 *   access log sees it). It is read once, then taken out of the address bar (a projector must not
 *   show it) and kept for the tab in sessionStorage. The host page's token field sets it too
 *   (`usePageToken`), and a page token the server refused can be dropped (`clearPageToken`).
 * - A **robot token** is what creating or importing a robot answers with (`token`, given once).
 *   It is kept in localStorage, per server and robot, so the student can come back to their robot.
 * - `tokenFor(robot)`: that robot's token if known, else the page token, else none. REST calls
 *   send it as `Authorization: Bearer`, download links as `?token=` (a link cannot send headers),
 *   the WebSocket in its `hello` (never in the socket's URL).
 *
 * A server bound to 127.0.0.1 needs no token at all: then there is none, and nothing is sent.
 * A robot token the server refuses (a database that was reset reuses robot ids) is forgotten.
 */

export interface TokenStore {
  getItem(key: string): string | null;
  setItem(key: string, value: string): void;
  removeItem(key: string): void;
}

export interface TokenEnvironment {
  /** The page's address (its `?token=` is read). */
  href: string;
  /** Replace the address shown (without reloading). */
  replaceUrl: (url: string) => void;
  session: TokenStore | null;
  local: TokenStore | null;
}

const PAGE_KEY = 'babbler.pageToken';
const MAX_TOKEN_CHARS = 256;

export class Tokens {
  private readonly env: TokenEnvironment;
  private readonly prefix: string;
  private page: string | null;

  constructor(env: TokenEnvironment) {
    this.env = env;
    const url = new URL(env.href);
    this.prefix = `babbler.robotToken.${url.host}.`;
    const inQuery = url.searchParams.get('token');
    const inFragment = new URLSearchParams(url.hash.slice(1)).get('token');
    const fromUrl = inQuery ?? inFragment;
    this.page = null;
    if (fromUrl === null || !this.usePageToken(fromUrl)) {
      this.page = safe(() => env.session?.getItem(PAGE_KEY) ?? null) ?? null;
    }
    // A join link (`?robot=3&token=…`) names the robot its token opens: keep it as that robot's own
    // token too, so a reload or a browser restart still opens it.
    const joined = Number(url.searchParams.get('robot'));
    if (fromUrl !== null && Number.isInteger(joined) && joined > 0) this.remember(joined, fromUrl.trim());
    if (fromUrl !== null) {
      const search = withoutToken(url.search);
      const hash = withoutToken(url.hash);
      env.replaceUrl(url.pathname + (search === '' ? '' : `?${search}`) + (hash === '' ? '' : `#${hash}`));
    }
  }

  /** Take `token` as the page's token (kept for the tab); false (and no change) if it is not one. */
  usePageToken(token: string): boolean {
    const trimmed = token.trim();
    if (trimmed === '' || trimmed.length > MAX_TOKEN_CHARS || /\s/.test(trimmed)) return false;
    this.page = trimmed;
    safe(() => this.env.session?.setItem(PAGE_KEY, trimmed));
    return true;
  }

  /** Forget the page's token (the server refused it). */
  clearPageToken(): void {
    this.page = null;
    safe(() => this.env.session?.removeItem(PAGE_KEY));
  }

  /** The token of the page's address, if any. */
  get pageToken(): string | null {
    return this.page;
  }

  /** What to present for robot `robotId` (or for no robot in particular). */
  tokenFor(robotId?: number | null): string | null {
    const own = robotId === undefined || robotId === null ? null : this.ownToken(robotId);
    return own ?? this.page;
  }

  /** Robot `robotId`'s own kept token (from its join link, or from creating it here), or null. */
  ownToken(robotId: number): string | null {
    return safe(() => this.env.local?.getItem(this.prefix + robotId) ?? null) || null;
  }

  /** Keep a robot's token (from the answer that created or imported it). */
  remember(robotId: number, token: unknown): void {
    if (typeof token === 'string' && token !== '' && token.length <= MAX_TOKEN_CHARS) {
      safe(() => this.env.local?.setItem(this.prefix + robotId, token));
    }
  }

  /** The server refused robot `robotId`'s kept token: forget it. Returns whether there was one. */
  forget(robotId: number): boolean {
    const had = safe(() => this.env.local?.getItem(this.prefix + robotId) ?? null) ?? null;
    safe(() => this.env.local?.removeItem(this.prefix + robotId));
    return had !== null;
  }

  /** `Authorization` header for robot `robotId` (empty when there is no token). */
  headers(robotId?: number | null): Record<string, string> {
    const token = this.tokenFor(robotId);
    return token ? { Authorization: `Bearer ${token}` } : {};
  }

  /** `path` with `?token=` added, for links (downloads) that cannot send a header. */
  link(path: string, robotId?: number | null): string {
    const token = this.tokenFor(robotId);
    if (!token) return path;
    return `${path}${path.includes('?') ? '&' : '?'}token=${encodeURIComponent(token)}`;
  }
}

/** A query or fragment (with or without its `?`/`#`) without token=…, the other parts exactly as written. */
function withoutToken(part: string): string {
  return part
    .replace(/^[?#]/, '')
    .split('&')
    .filter((p) => p !== '' && !p.startsWith('token='))
    .join('&');
}

/** Storage may be missing or refuse (private windows, quotas): never let that break the page. */
export function safe<T>(f: () => T): T | undefined {
  try {
    return f();
  } catch {
    return undefined;
  }
}

function browserStore(get: () => Storage): TokenStore | null {
  try {
    return get();
  } catch {
    return null;
  }
}

/** The page's tokens (in a browser; tests build their own `Tokens`). */
export const tokens: Tokens =
  typeof window === 'undefined'
    ? new Tokens({ href: 'http://localhost/', replaceUrl: () => {}, session: null, local: null })
    : new Tokens({
        href: window.location.href,
        replaceUrl: (url) => window.history.replaceState(window.history.state, '', url),
        session: browserStore(() => window.sessionStorage),
        local: browserStore(() => window.localStorage),
      });
