/**
 * `RobotConnection`: the page's end of one robot session, `ws(s)://<this host>/ws/robots/{id}`.
 *
 * - On open it sends `hello`; the session is *ready* once the server's `welcome` arrives.
 * - Text frames are parsed and validated (validate.ts); a frame that is not valid, or of a type
 *   this page does not know, is reported on `protocolError` and otherwise ignored: the
 *   connection carries on. Binary frames are decoded (frames.ts): robot utterances and teacher
 *   prompts go to `audio`.
 * - Sends: rewards and undos (each with a fresh `request_id`, echoed by the server's ack),
 *   control, teacher and pacing messages, and microphone blocks as kind-2 frames. A send
 *   while the session is not ready returns null/false and sends nothing.
 * - A connection that drops is reopened after a backoff: 0.5 s, 1 s, 2 s … at most 8 s, each
 *   ±20 % at random (so a room full of pages does not come back in step); the delay starts
 *   again from 0.5 s after a `welcome`. Close codes 4000–4999 (the server's own: 4404 "no such
 *   robot", also sent when the robot is deleted; 4401 no token, 4403 a token that does not
 *   open this robot), 1002 (protocol version mismatch), 1003 and 1008 (origin refused, no
 *   hello in time, flooding) are final: the state becomes `failed` and nothing is retried.
 *   1001 (the server shutting down), 1006 (dropped), 1011, 1012 (restart) and 1013 (the
 *   server is full: try again later) are retried.
 */
import {
  decodeAudioFrame,
  encodeAudioFrame,
  KIND_MICROPHONE,
  KIND_PROMPT,
  KIND_UTTERANCE,
  type AudioFrame,
  AudioFrameError,
} from './frames';
import {
  PROTOCOL_VERSION,
  type ClientMessage,
  type ErrorMessage,
  type Label,
  type PacingMode,
  type RewardAck,
  type StatusMessage,
  type TeacherMessage,
  type TickState,
  type UndoAck,
  type Welcome,
} from './messages';
import { checkClientMessage, parseServerMessage, ProtocolError } from './validate';

/** The part of the browser's WebSocket that the connection uses (tests pass a fake). */
export interface WebSocketLike {
  binaryType: BinaryType;
  readonly readyState: number;
  readonly bufferedAmount: number;
  onopen: ((event: unknown) => void) | null;
  onmessage: ((event: { data: unknown }) => void) | null;
  onclose: ((event: { code: number; reason: string }) => void) | null;
  onerror: ((event: unknown) => void) | null;
  send(data: string | ArrayBuffer): void;
  close(code?: number, reason?: string): void;
}
export type WebSocketFactory = (url: string) => WebSocketLike;

const OPEN = 1;

export type ConnectionState =
  /** not started yet */
  | 'idle'
  /** socket opening, or open and waiting for `welcome` */
  | 'connecting'
  /** `welcome` received: messages can be sent */
  | 'ready'
  /** dropped; reopening after a backoff */
  | 'waiting'
  /** closed by `close()` */
  | 'closed'
  /** closed by the server for good (see the module comment) */
  | 'failed';

export interface StateChange {
  state: ConnectionState;
  /** Reopening attempts since the last `welcome`. */
  attempt: number;
  /** Why the socket closed (close code and reason), when it did. */
  reason?: string;
  /** The close code, when the socket closed. */
  code?: number;
  /** When `waiting`: the delay before the next attempt (in ms). */
  retryInMs?: number;
}

export interface ConnectionEvents {
  state: (change: StateChange) => void;
  welcome: (message: Welcome) => void;
  tick: (message: TickState) => void;
  ack: (message: RewardAck) => void;
  undoAck: (message: UndoAck) => void;
  serverError: (message: ErrorMessage) => void;
  status: (message: StatusMessage) => void;
  /** A robot utterance (kind 0) or a teacher prompt (kind 1). */
  audio: (frame: AudioFrame) => void;
  /** A frame from the server that was not understood (it is otherwise ignored). */
  protocolError: (error: ProtocolError | AudioFrameError) => void;
}

export interface Backoff {
  initialMs: number;
  maxMs: number;
  factor: number;
  /** Each delay is scaled by a random factor in [1 - jitter, 1 + jitter]. */
  jitter: number;
}

export const DEFAULT_BACKOFF: Backoff = { initialMs: 500, maxMs: 8000, factor: 2, jitter: 0.2 };

export interface RobotConnectionOptions {
  robotId: number;
  /** Default: `wsUrlFor(robotId)`, the page's own host. */
  url?: string;
  /** Default: the browser's WebSocket. */
  createSocket?: WebSocketFactory;
  backoff?: Partial<Backoff>;
  /** Default Math.random (for the jitter). */
  random?: () => number;
  /** Close and retry when no `welcome` came this long after opening (in ms). */
  welcomeTimeoutMs?: number;
  /** Microphone frames are dropped while more than this many bytes wait to be sent. */
  maxBufferedBytes?: number;
  token?: string;
}

/** `ws://host/ws/robots/{id}` on the page's own host (`wss:` on an https page). */
export function wsUrlFor(robotId: number, location: Pick<Location, 'protocol' | 'host'> = window.location): string {
  const scheme = location.protocol === 'https:' ? 'wss:' : 'ws:';
  return `${scheme}//${location.host}/ws/robots/${robotId}`;
}

/** The delay before reopening attempt `attempt` (1, 2, …), without jitter. */
export function backoffDelay(attempt: number, backoff: Backoff = DEFAULT_BACKOFF): number {
  return Math.min(backoff.maxMs, backoff.initialMs * backoff.factor ** Math.max(0, attempt - 1));
}

/** Close codes after which the page does not try again. */
export function isFinalClose(code: number): boolean {
  return code === 1002 || code === 1003 || code === 1008 || (code >= 4000 && code <= 4999);
}

type Handlers = { [E in keyof ConnectionEvents]: Set<ConnectionEvents[E]> };

export class RobotConnection {
  readonly robotId: number;
  readonly url: string;
  private readonly createSocket: WebSocketFactory;
  private readonly backoff: Backoff;
  private readonly random: () => number;
  private readonly welcomeTimeoutMs: number;
  private readonly maxBufferedBytes: number;
  private readonly token: string | undefined;
  private readonly handlers: Handlers = {
    state: new Set(),
    welcome: new Set(),
    tick: new Set(),
    ack: new Set(),
    undoAck: new Set(),
    serverError: new Set(),
    status: new Set(),
    audio: new Set(),
    protocolError: new Set(),
  };

  private socket: WebSocketLike | null = null;
  private currentState: ConnectionState = 'idle';
  private attempt = 0;
  private retryTimer: ReturnType<typeof setTimeout> | undefined;
  private welcomeTimer: ReturnType<typeof setTimeout> | undefined;
  private nextRequestId = 1;
  private lastWelcome: Welcome | null = null;
  /** Microphone frames dropped because the socket was backed up. */
  droppedMicFrames = 0;
  /** Microphone frames sent. */
  sentMicFrames = 0;

  constructor(options: RobotConnectionOptions) {
    this.robotId = options.robotId;
    this.url = options.url ?? wsUrlFor(options.robotId);
    this.createSocket =
      options.createSocket ?? ((url) => new WebSocket(url) as unknown as WebSocketLike);
    this.backoff = { ...DEFAULT_BACKOFF, ...options.backoff };
    this.random = options.random ?? Math.random;
    this.welcomeTimeoutMs = options.welcomeTimeoutMs ?? 5000;
    this.maxBufferedBytes = options.maxBufferedBytes ?? 64 * 1024;
    this.token = options.token;
  }

  get state(): ConnectionState {
    return this.currentState;
  }

  get ready(): boolean {
    return this.currentState === 'ready' && this.socket?.readyState === OPEN;
  }

  /** The last `welcome` (null before the first). */
  get welcome(): Welcome | null {
    return this.lastWelcome;
  }

  /** Subscribe to an event; returns the unsubscribe function. */
  on<E extends keyof ConnectionEvents>(event: E, handler: ConnectionEvents[E]): () => void {
    (this.handlers[event] as Set<ConnectionEvents[E]>).add(handler);
    return () => {
      (this.handlers[event] as Set<ConnectionEvents[E]>).delete(handler);
    };
  }

  /** Open the socket (a no-op unless idle, closed or failed). */
  connect(): void {
    if (this.currentState !== 'idle' && this.currentState !== 'closed' && this.currentState !== 'failed') return;
    this.attempt = 0;
    this.open();
  }

  /** Close for good (no reconnection). Idempotent. */
  close(): void {
    clearTimeout(this.retryTimer);
    clearTimeout(this.welcomeTimer);
    const socket = this.socket;
    this.socket = null;
    if (socket !== null) {
      this.detach(socket);
      try {
        socket.close(1000, 'page closed the session');
      } catch {
        // already closing
      }
    }
    if (this.currentState !== 'closed') this.setState({ state: 'closed', attempt: this.attempt });
  }

  /** Send a reward for an utterance; returns its request id, or null when not ready. */
  sendReward(utteranceId: number, label: Label): number | null {
    const requestId = this.nextRequestId;
    if (!this.sendJson({ type: 'reward', utterance_id: utteranceId, label, request_id: requestId })) return null;
    this.nextRequestId += 1;
    return requestId;
  }

  /** Ask to take back the last reward sent on this connection; request id, or null when not ready. */
  sendUndo(): number | null {
    const requestId = this.nextRequestId;
    if (!this.sendJson({ type: 'undo', request_id: requestId })) return null;
    this.nextRequestId += 1;
    return requestId;
  }

  sendControl(action: 'pause' | 'resume'): boolean {
    return this.sendJson({ type: 'control', action });
  }

  sendTeacher(teacher: Omit<TeacherMessage, 'type'>): boolean {
    return this.sendJson({ type: 'teacher', ...teacher });
  }

  /** `turnTimeout` (s) null leaves the server's wait for a reward as it is. */
  sendPacing(mode: PacingMode, tickSeconds: number, turnTimeout: number | null = null): boolean {
    return this.sendJson({ type: 'pacing', mode, tick_seconds: tickSeconds, ...(turnTimeout === null ? {} : { turn_timeout: turnTimeout }) });
  }

  /**
   * Send one block of microphone PCM (Int16 at `sampleRate`) as a kind-2 frame. Dropped (false)
   * when not ready or when the socket is backed up.
   */
  sendMic(block: Int16Array, sampleRate: number): boolean {
    const socket = this.socket;
    if (!this.ready || socket === null) return false;
    if (socket.bufferedAmount > this.maxBufferedBytes) {
      this.droppedMicFrames += 1;
      return false;
    }
    socket.send(encodeAudioFrame(KIND_MICROPHONE, 0, sampleRate, block));
    this.sentMicFrames += 1;
    return true;
  }

  /** Validate and send a JSON message; false when the session is not ready. */
  sendJson(message: ClientMessage): boolean {
    checkClientMessage(message);
    const socket = this.socket;
    if (!this.ready || socket === null) return false;
    socket.send(JSON.stringify(message));
    return true;
  }

  // ---------------------------------------------------------------- internals
  private emit<E extends keyof ConnectionEvents>(event: E, ...args: Parameters<ConnectionEvents[E]>): void {
    for (const handler of [...this.handlers[event]]) {
      (handler as (...a: Parameters<ConnectionEvents[E]>) => void)(...args);
    }
  }

  private setState(change: StateChange): void {
    this.currentState = change.state;
    this.emit('state', change);
  }

  private open(): void {
    clearTimeout(this.retryTimer);
    this.setState({ state: 'connecting', attempt: this.attempt });
    let socket: WebSocketLike;
    try {
      socket = this.createSocket(this.url);
    } catch (error) {
      this.scheduleRetry(error instanceof Error ? error.message : String(error));
      return;
    }
    this.socket = socket;
    socket.binaryType = 'arraybuffer';
    socket.onopen = () => {
      const hello: ClientMessage = { type: 'hello', protocol: PROTOCOL_VERSION, ...(this.token ? { token: this.token } : {}) };
      socket.send(JSON.stringify(hello));
      this.welcomeTimer = setTimeout(() => {
        if (this.socket === socket && this.currentState === 'connecting') {
          this.dropSocket(socket, `no welcome within ${this.welcomeTimeoutMs} ms`);
        }
      }, this.welcomeTimeoutMs);
    };
    socket.onmessage = (event) => {
      if (this.socket === socket) this.receive(event.data);
    };
    socket.onclose = (event) => {
      if (this.socket !== socket) return;
      const reason = `closed (code ${event.code}${event.reason ? `: ${event.reason}` : ''})`;
      this.socket = null;
      this.detach(socket);
      clearTimeout(this.welcomeTimer);
      if (isFinalClose(event.code)) this.setState({ state: 'failed', attempt: this.attempt, reason, code: event.code });
      else this.scheduleRetry(reason, event.code);
    };
    socket.onerror = () => {
      // a close event follows, which decides what happens next
    };
  }

  private detach(socket: WebSocketLike): void {
    socket.onopen = null;
    socket.onmessage = null;
    socket.onclose = null;
    socket.onerror = null;
  }

  private dropSocket(socket: WebSocketLike, reason: string): void {
    this.socket = null;
    this.detach(socket);
    try {
      socket.close(4000, reason.slice(0, 120));
    } catch {
      // already closing
    }
    this.scheduleRetry(reason);
  }

  private scheduleRetry(reason: string, code?: number): void {
    clearTimeout(this.welcomeTimer);
    this.attempt += 1;
    const jitter = 1 + this.backoff.jitter * (2 * this.random() - 1);
    const retryInMs = Math.round(backoffDelay(this.attempt, this.backoff) * jitter);
    this.setState({ state: 'waiting', attempt: this.attempt, reason, retryInMs, ...(code === undefined ? {} : { code }) });
    this.retryTimer = setTimeout(() => this.open(), retryInMs);
  }

  private receive(data: unknown): void {
    if (data instanceof ArrayBuffer) {
      let frame: AudioFrame;
      try {
        const maxBytes = this.lastWelcome?.max_message_bytes;
        frame = decodeAudioFrame(data, {
          kinds: [KIND_UTTERANCE, KIND_PROMPT],
          maxSamples: maxBytes === undefined ? undefined : Math.max(0, Math.floor((maxBytes - 16) / 2)),
        });
      } catch (error) {
        this.emit('protocolError', error instanceof AudioFrameError ? error : new AudioFrameError(String(error)));
        return;
      }
      this.emit('audio', frame);
      return;
    }
    if (typeof data !== 'string') {
      this.emit('protocolError', new ProtocolError('bad_json', `unexpected frame of type ${typeof data}`));
      return;
    }
    let message;
    try {
      message = parseServerMessage(data);
    } catch (error) {
      this.emit('protocolError', error instanceof ProtocolError ? error : new ProtocolError('bad_json', String(error)));
      return;
    }
    switch (message.type) {
      case 'welcome':
        clearTimeout(this.welcomeTimer);
        this.lastWelcome = message;
        this.attempt = 0;
        this.setState({ state: 'ready', attempt: 0 });
        this.emit('welcome', message);
        break;
      case 'state':
        this.emit('tick', message);
        break;
      case 'ack':
        this.emit('ack', message);
        break;
      case 'undo_ack':
        this.emit('undoAck', message);
        break;
      case 'error':
        this.emit('serverError', message);
        break;
      case 'status':
        this.emit('status', message);
        break;
    }
  }
}
