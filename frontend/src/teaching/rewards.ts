/**
 * The teacher's rewards, as a pure state machine (no DOM, no socket: the caller sends).
 *
 * - A click names **the utterance playing, or the one that last finished** on this page (not the
 *   latest one announced by the server: the teacher rewards what they heard); a replay counts as
 *   hearing it again. A click within `onsetGraceMs` of a new utterance's start is a reaction to
 *   the one before (a person needs a quarter of a second to press after deciding), so it names
 *   that one. Before any has played, or after a gallery clip (`forgetPlayed`), a click is
 *   ignored ("nothing to reward yet").
 * - **Debounce**: a click less than `debounceMs` after the last accepted one is ignored as a
 *   double click, whatever its label: in continuous pacing a new utterance may start between
 *   the two clicks of a double click, which must not reward two utterances.
 * - **One reward per utterance**: once an utterance has a pending or acknowledged reward, more
 *   clicks for it are ignored; undo first to change your mind.
 * - Each accepted click becomes an entry: `pending` until the server's ack (matched by its
 *   request id), then the ack's status (`applied`, `late`, `duplicate`, `unknown`); `failed`
 *   when it could not be sent, when no ack came within `ackTimeoutMs`, or when the connection
 *   dropped before the ack.
 * - **Undo** takes back the newest reward sent on the current connection that is not undone yet
 *   (the server undoes "the newest applied reward this page gave"), once it is acknowledged as
 *   applied, and not while another undo is on its way; pressed again, the one before, and so on. (`late`, `duplicate` and `unknown` rewards were only
 *   recorded, never applied: there is nothing to undo.) A new connection starts a new epoch: rewards of the
 *   old one can no longer be undone.
 */
import type { Label, RewardAck, UndoAck } from '../protocol/messages';

export type RewardStatus = 'pending' | 'applied' | 'late' | 'duplicate' | 'unknown' | 'failed' | 'undone';

export interface RewardEntry {
  /** Local sequence number (unique on this page). */
  key: number;
  /** The request id sent with it (null until sent, or when sending failed). */
  requestId: number | null;
  utteranceId: number;
  label: Label;
  status: RewardStatus;
  /** When it was clicked (ms, the caller's clock). */
  clickedAt: number;
  /** Connection epoch it was sent on. */
  epoch: number;
  /** Why it failed or what the server said. */
  note: string | null;
}

export interface UndoState {
  entryKey: number;
  requestId: number | null;
  sentAt: number;
}

export interface RewardState {
  lastPlayed: { utteranceId: number; at: number } | null;
  /** The utterance heard before `lastPlayed` (for a click right after a new one starts). */
  previousPlayed: { utteranceId: number; at: number } | null;
  /** Newest last, at most `keep`. */
  entries: RewardEntry[];
  lastClickAt: number | null;
  undo: UndoState | null;
  /** The outcome of the last undo, for the page to show. */
  lastUndo: { utteranceId: number | null; undone: boolean; reason: string } | null;
  epoch: number;
  nextKey: number;
}

export interface RewardOptions {
  debounceMs: number;
  /** A click this soon after a new utterance started names the one before (ms). */
  onsetGraceMs: number;
  ackTimeoutMs: number;
  keep: number;
}

export const DEFAULT_REWARD_OPTIONS: RewardOptions = { debounceMs: 350, onsetGraceMs: 250, ackTimeoutMs: 5000, keep: 20 };

export const initialRewardState: RewardState = {
  lastPlayed: null,
  previousPlayed: null,
  entries: [],
  lastClickAt: null,
  undo: null,
  lastUndo: null,
  epoch: 0,
  nextKey: 1,
};

export type ClickOutcome =
  | { kind: 'send'; key: number; utteranceId: number; label: Label }
  | { kind: 'ignored'; reason: 'nothing to reward yet' | 'double click' | 'already rewarded' };

export type UndoOutcome = { kind: 'send'; entryKey: number; utteranceId: number } | { kind: 'ignored'; reason: string };

const LIVE: ReadonlySet<RewardStatus> = new Set(['pending', 'applied', 'late', 'duplicate']);

function update(state: RewardState, key: number, change: Partial<RewardEntry>): RewardState {
  return { ...state, entries: state.entries.map((e) => (e.key === key ? { ...e, ...change } : e)) };
}

/** An utterance started playing, or was replayed (robot utterances only: prompts cannot be rewarded). */
export function notePlayed(state: RewardState, utteranceId: number, now: number): RewardState {
  const previous = state.lastPlayed !== null && state.lastPlayed.utteranceId !== utteranceId ? state.lastPlayed : state.previousPlayed;
  return { ...state, lastPlayed: { utteranceId, at: now }, previousPlayed: previous };
}

/** Something else was heard since (a gallery clip): no utterance is the one just heard. */
export function forgetPlayed(state: RewardState): RewardState {
  return state.lastPlayed === null ? state : { ...state, lastPlayed: null, previousPlayed: null };
}

/** The utterance a click at `now` names (see the module comment), or null. */
export function heardAt(state: RewardState, now: number, options: RewardOptions = DEFAULT_REWARD_OPTIONS): number | null {
  const last = state.lastPlayed;
  if (last === null) return null;
  if (now - last.at < options.onsetGraceMs && state.previousPlayed !== null) return state.previousPlayed.utteranceId;
  return last.utteranceId;
}

/** A Good / None / Bad click (or key) at time `now`. */
export function click(
  state: RewardState,
  label: Label,
  now: number,
  options: RewardOptions = DEFAULT_REWARD_OPTIONS,
): { state: RewardState; outcome: ClickOutcome } {
  const heard = heardAt(state, now, options);
  if (heard === null) return { state, outcome: { kind: 'ignored', reason: 'nothing to reward yet' } };
  if (state.lastClickAt !== null && now - state.lastClickAt < options.debounceMs) {
    return { state, outcome: { kind: 'ignored', reason: 'double click' } };
  }
  if (state.entries.some((e) => e.utteranceId === heard && LIVE.has(e.status))) {
    return { state, outcome: { kind: 'ignored', reason: 'already rewarded' } };
  }
  const entry: RewardEntry = {
    key: state.nextKey,
    requestId: null,
    utteranceId: heard,
    label,
    status: 'pending',
    clickedAt: now,
    epoch: state.epoch,
    note: null,
  };
  return {
    state: {
      ...state,
      entries: [...state.entries, entry].slice(-options.keep),
      lastClickAt: now,
      nextKey: state.nextKey + 1,
    },
    outcome: { kind: 'send', key: entry.key, utteranceId: entry.utteranceId, label },
  };
}

/** The reward of entry `key` was handed to the socket (`requestId`), or could not be (null). */
export function sent(state: RewardState, key: number, requestId: number | null): RewardState {
  if (requestId === null) return update(state, key, { status: 'failed', note: 'not connected' });
  return update(state, key, { requestId });
}

/** The server acknowledged a reward. An ack that matches no pending entry changes nothing. */
export function acknowledge(state: RewardState, ack: RewardAck): RewardState {
  const match =
    ack.request_id !== null
      ? state.entries.find((e) => e.requestId === ack.request_id && e.epoch === state.epoch && e.utteranceId === ack.utterance_id)
      : state.entries.find((e) => e.status === 'pending' && e.utteranceId === ack.utterance_id && e.label === ack.label);
  if (match === undefined || match.status !== 'pending') return state;
  return update(state, match.key, { status: ack.status, note: null });
}

/** The server refused a reward (an `error` "refused", which names no request): the newest pending one fails. */
export function refused(state: RewardState, message: string): RewardState {
  const pending = state.entries.filter((e) => e.status === 'pending' && e.epoch === state.epoch);
  const newest = pending[pending.length - 1];
  return newest === undefined ? state : update(state, newest.key, { status: 'failed', note: message });
}

/** Pending rewards older than `ackTimeoutMs` (and an undo as old) fail. */
export function expire(state: RewardState, now: number, options: RewardOptions = DEFAULT_REWARD_OPTIONS): RewardState {
  let next = state;
  for (const e of state.entries) {
    if (e.status === 'pending' && now - e.clickedAt >= options.ackTimeoutMs) {
      next = update(next, e.key, { status: 'failed', note: 'no answer from the server' });
    }
  }
  if (next.undo !== null && now - next.undo.sentAt >= options.ackTimeoutMs) {
    next = { ...next, undo: null, lastUndo: { utteranceId: null, undone: false, reason: 'no answer from the server' } };
  }
  return next;
}

/** The connection dropped or was replaced: pending rewards fail, a new epoch starts. */
export function connectionLost(state: RewardState): RewardState {
  let next: RewardState = { ...state, epoch: state.epoch + 1, undo: null };
  for (const e of state.entries) {
    if (e.status === 'pending') next = update(next, e.key, { status: 'failed', note: 'connection lost before the answer' });
  }
  return next;
}

/** The entry an undo would take back, or why there is none. */
export function undoTarget(state: RewardState): RewardEntry | string {
  if (state.undo !== null) return 'an undo is already on its way';
  const sentHere = state.entries.filter((e) => e.epoch === state.epoch && e.requestId !== null && e.status !== 'undone');
  const newest = sentHere[sentHere.length - 1];
  if (newest === undefined) return 'no reward left to undo';
  if (newest.status === 'pending') return 'wait for the answer to the last reward';
  if (newest.status !== 'applied') return 'the last reward was not applied';
  return newest;
}

export function canUndo(state: RewardState): boolean {
  return typeof undoTarget(state) !== 'string';
}

/** Undo (button, U or Ctrl+Z) at time `now`. */
export function requestUndo(state: RewardState, now: number): { state: RewardState; outcome: UndoOutcome } {
  const target = undoTarget(state);
  if (typeof target === 'string') return { state, outcome: { kind: 'ignored', reason: target } };
  return {
    state: { ...state, undo: { entryKey: target.key, requestId: null, sentAt: now } },
    outcome: { kind: 'send', entryKey: target.key, utteranceId: target.utteranceId },
  };
}

/** The undo was handed to the socket (`requestId`), or could not be (null). */
export function undoSent(state: RewardState, requestId: number | null): RewardState {
  if (state.undo === null) return state;
  if (requestId === null) return { ...state, undo: null, lastUndo: { utteranceId: null, undone: false, reason: 'not connected' } };
  return { ...state, undo: { ...state.undo, requestId } };
}

/** The server's answer to an undo. */
export function undoAcknowledged(state: RewardState, ack: UndoAck): RewardState {
  const pending = state.undo;
  if (pending === null || (ack.request_id !== null && ack.request_id !== pending.requestId)) return state;
  let next: RewardState = { ...state, undo: null, lastUndo: { utteranceId: ack.utterance_id, undone: ack.undone, reason: ack.reason } };
  if (ack.undone) {
    const entry =
      state.entries.find((e) => e.key === pending.entryKey && (ack.utterance_id === null || e.utteranceId === ack.utterance_id)) ??
      [...state.entries].reverse().find((e) => e.utteranceId === ack.utterance_id && e.status === 'applied');
    if (entry !== undefined) next = update(next, entry.key, { status: 'undone', note: ack.reason || null });
  }
  return next;
}

const LABEL_TEXT: Record<Label, string> = { good: 'Good', none: 'None', bad: 'Bad' };

/** "Good → utterance #17 ✓ applied", for the feedback line and the live region. */
export function describeEntry(entry: RewardEntry): string {
  const head = `${LABEL_TEXT[entry.label]} → utterance #${entry.utteranceId}`;
  switch (entry.status) {
    case 'pending':
      return `${head} … pending`;
    case 'applied':
      return `${head} ✓ applied`;
    case 'late':
      return `${head} — too late: recorded, not learned`;
    case 'duplicate':
      return `${head} — already rewarded`;
    case 'unknown':
      return `${head} ✗ the robot does not know this utterance`;
    case 'undone':
      return `${head} ↶ undone (struck from the history and the balance; the robot keeps what it learned)`;
    case 'failed':
      return `${head} ✗ failed${entry.note ? `: ${entry.note}` : ''}`;
  }
}
