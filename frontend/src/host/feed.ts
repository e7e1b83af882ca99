/**
 * `HostFeed`: the host page's live feed of every robot.
 *
 * - The socket `/ws/host`: `hello` with the host token, then a `HostSnapshot` every second
 *   (validated; a bad frame is reported on `status` and skipped). While it delivers, the feed is
 *   `live`.
 * - When the socket is not live (opening, dropped, or silent for `staleMs`: a dead connection
 *   that never closed) the feed polls `GET /api/host/robots` every `pollMs` and is `polling`;
 *   the socket is reopened after the same backoff as a robot's connection (connection.ts).
 *   Once the socket delivers again, polling stops.
 * - Refusals are final: close code 4401 (no token) or 4403 (not the host token), or a 401/403
 *   answer to a poll, make the feed `refused`, with the server's reason, and it stops. The
 *   other final close codes (1002, 1003, 1008) stop the socket only: the feed keeps polling.
 *
 * Snapshots from the socket and from polls may arrive out of order: board.ts keeps the newest.
 */
import { ApiError } from '../api/rest';
import { parseHostSnapshot } from '../api/host';
import { backoffDelay, DEFAULT_BACKOFF, isFinalClose, type Backoff, type WebSocketFactory, type WebSocketLike } from '../protocol/connection';
import { PROTOCOL_VERSION, type ClientMessage, type HostSnapshot } from '../protocol/messages';
import { checkClientMessage } from '../protocol/validate';

export type FeedMode = 'idle' | 'connecting' | 'live' | 'polling' | 'refused' | 'stopped';

export interface FeedStatus {
  mode: FeedMode;
  /** What a person should know (why the socket is down, the server's refusal…). */
  detail: string;
}

export interface HostFeedOptions {
  /** The host token to present (none on a loopback server). */
  token: string | null;
  /** `GET /api/host/robots`, validated (api/host.ts). */
  fetchSnapshot: () => Promise<HostSnapshot>;
  /** Default: `ws(s)://<this host>/ws/host`. */
  url?: string;
  createSocket?: WebSocketFactory;
  /** Poll period while the socket is not live (ms). */
  pollMs?: number;
  /** A live socket silent this long is taken for dead (ms). */
  staleMs?: number;
  backoff?: Partial<Backoff>;
  random?: () => number;
}

const REFUSED_CODES = new Set([4401, 4403]);

/** `ws://host/ws/host` on the page's own host (`wss:` on an https page). */
export function hostWsUrl(location: Pick<Location, 'protocol' | 'host'> = window.location): string {
  return `${location.protocol === 'https:' ? 'wss:' : 'ws:'}//${location.host}/ws/host`;
}

type Listener<T> = (value: T) => void;

export class HostFeed {
  private readonly options: Required<Omit<HostFeedOptions, 'token' | 'backoff' | 'url'>> & { token: string | null; url: string | null };
  private readonly backoff: Backoff;
  private readonly snapshotListeners = new Set<Listener<HostSnapshot>>();
  private readonly statusListeners = new Set<Listener<FeedStatus>>();
  private socket: WebSocketLike | null = null;
  private current: FeedStatus = { mode: 'idle', detail: '' };
  private attempt = 0;
  private refusal = '';
  private retryTimer: ReturnType<typeof setTimeout> | undefined;
  private pollTimer: ReturnType<typeof setTimeout> | undefined;
  private staleTimer: ReturnType<typeof setTimeout> | undefined;
  private polling = false;

  constructor(options: HostFeedOptions) {
    this.options = {
      token: options.token,
      fetchSnapshot: options.fetchSnapshot,
      url: options.url ?? null,
      createSocket: options.createSocket ?? ((url) => new WebSocket(url) as unknown as WebSocketLike),
      pollMs: options.pollMs ?? 2000,
      staleMs: options.staleMs ?? 5000,
      random: options.random ?? Math.random,
    };
    this.backoff = { ...DEFAULT_BACKOFF, ...options.backoff };
  }

  get status(): FeedStatus {
    return this.current;
  }

  onSnapshot(listener: Listener<HostSnapshot>): () => void {
    this.snapshotListeners.add(listener);
    return () => this.snapshotListeners.delete(listener);
  }

  onStatus(listener: Listener<FeedStatus>): () => void {
    this.statusListeners.add(listener);
    return () => this.statusListeners.delete(listener);
  }

  /** Open the socket and poll until it delivers (a no-op unless idle). */
  start(): void {
    if (this.current.mode !== 'idle') return;
    this.setStatus('connecting', 'opening the live connection…');
    this.openSocket();
    this.schedulePoll(0);
  }

  /** Stop everything for good. Idempotent. */
  stop(): void {
    this.halt();
    if (this.current.mode !== 'refused') this.setStatus('stopped', '');
  }

  // ---------------------------------------------------------------- internals
  private halt(): void {
    clearTimeout(this.retryTimer);
    clearTimeout(this.pollTimer);
    clearTimeout(this.staleTimer);
    this.polling = false;
    const socket = this.socket;
    this.socket = null;
    if (socket !== null) {
      detach(socket);
      try {
        socket.close(1000, 'host page closed');
      } catch {
        // already closing
      }
    }
  }

  private get finished(): boolean {
    return this.current.mode === 'refused' || this.current.mode === 'stopped';
  }

  private setStatus(mode: FeedMode, detail: string): void {
    if (this.current.mode === mode && this.current.detail === detail) return;
    this.current = { mode, detail };
    for (const listener of [...this.statusListeners]) listener(this.current);
  }

  private deliver(snapshot: HostSnapshot): void {
    for (const listener of [...this.snapshotListeners]) listener(snapshot);
  }

  private refuse(reason: string): void {
    this.halt();
    this.setStatus('refused', reason);
  }

  private openSocket(): void {
    if (this.finished) return;
    let socket: WebSocketLike;
    try {
      socket = this.options.createSocket(this.options.url ?? hostWsUrl());
    } catch (error) {
      this.socketDown(error instanceof Error ? error.message : String(error), undefined);
      return;
    }
    this.socket = socket;
    this.refusal = '';
    socket.onopen = () => {
      const hello: ClientMessage = { type: 'hello', protocol: PROTOCOL_VERSION, ...(this.options.token ? { token: this.options.token } : {}) };
      checkClientMessage(hello);
      socket.send(JSON.stringify(hello));
      this.armStaleTimer(socket);
    };
    socket.onmessage = (event) => {
      if (this.socket === socket) this.receive(socket, event.data);
    };
    socket.onclose = (event) => {
      if (this.socket !== socket) return;
      this.socket = null;
      detach(socket);
      const reason = this.refusal || event.reason || `code ${event.code}`;
      if (REFUSED_CODES.has(event.code)) this.refuse(reason);
      else this.socketDown(`live connection closed (${reason})`, event.code);
    };
    socket.onerror = () => {
      // a close event follows
    };
  }

  private receive(socket: WebSocketLike, data: unknown): void {
    this.armStaleTimer(socket);
    let message: unknown;
    try {
      message = JSON.parse(String(data));
    } catch {
      this.setStatus(this.current.mode, 'the server sent a frame that is not JSON (skipped)');
      return;
    }
    if (typeof message === 'object' && message !== null && (message as { type?: unknown }).type === 'error') {
      const text = (message as { message?: unknown }).message;
      if (typeof text === 'string') this.refusal = text;
      return;
    }
    let snapshot: HostSnapshot;
    try {
      snapshot = parseHostSnapshot(message);
    } catch (error) {
      this.setStatus(this.current.mode, `a snapshot was malformed and skipped: ${error instanceof Error ? error.message : String(error)}`);
      return;
    }
    this.attempt = 0;
    this.stopPolling();
    this.setStatus('live', 'live: updated every second');
    this.deliver(snapshot);
  }

  private armStaleTimer(socket: WebSocketLike): void {
    clearTimeout(this.staleTimer);
    this.staleTimer = setTimeout(() => {
      if (this.socket !== socket) return;
      this.socket = null;
      detach(socket);
      try {
        socket.close(4000, 'no snapshot in time');
      } catch {
        // already closing
      }
      this.socketDown(`the live connection went silent for ${Math.round(this.options.staleMs / 1000)} s`, undefined);
    }, this.options.staleMs);
  }

  private socketDown(reason: string, code: number | undefined): void {
    clearTimeout(this.staleTimer);
    if (this.finished) return;
    if (code !== undefined && isFinalClose(code)) {
      this.setStatus('polling', `${reason}; polling every ${this.options.pollMs / 1000} s`);
    } else {
      this.attempt += 1;
      const jitter = 1 + this.backoff.jitter * (2 * this.options.random() - 1);
      const delay = Math.round(backoffDelay(this.attempt, this.backoff) * jitter);
      this.setStatus('polling', `${reason}; polling every ${this.options.pollMs / 1000} s, reconnecting in ${(delay / 1000).toFixed(1)} s`);
      this.retryTimer = setTimeout(() => this.openSocket(), delay);
    }
    this.schedulePoll(0);
  }

  private stopPolling(): void {
    clearTimeout(this.pollTimer);
    this.polling = false;
  }

  private schedulePoll(delay: number): void {
    if (this.polling || this.finished) return;
    this.polling = true;
    this.pollTimer = setTimeout(() => void this.poll(), delay);
  }

  private async poll(): Promise<void> {
    if (!this.polling || this.finished) return;
    try {
      const snapshot = await this.options.fetchSnapshot();
      if (!this.polling || this.finished) return;
      if (this.current.mode === 'connecting' && this.socket !== null) {
        // The socket is still opening: the first poll fills the screen meanwhile.
      } else if (this.current.mode !== 'polling') {
        this.setStatus('polling', `the live connection is down; polling every ${this.options.pollMs / 1000} s`);
      }
      this.deliver(snapshot);
    } catch (error) {
      if (error instanceof ApiError && (error.status === 401 || error.status === 403)) {
        this.refuse(error.message);
        return;
      }
      if (!this.polling || this.finished) return;
      this.setStatus('polling', `the server does not answer (${error instanceof Error ? error.message : String(error)}); retrying`);
    }
    if (!this.polling || this.finished) return;
    this.pollTimer = setTimeout(() => void this.poll(), this.options.pollMs);
  }
}

function detach(socket: WebSocketLike): void {
  socket.onopen = null;
  socket.onmessage = null;
  socket.onclose = null;
  socket.onerror = null;
}
