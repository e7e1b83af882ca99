/**
 * Keyboard shortcuts of the teaching screen, as a pure function of a key event.
 *
 *   G / N / B      reward the utterance just heard: Good / None / Bad
 *   U, Ctrl+Z      undo the last reward (⌘Z on a Mac)
 *   P              pause / resume the robot
 *   R              replay the robot's last utterance (a reward then names it)
 *   Space (hold)   push-to-talk: the microphone is sent while Space is held
 *
 * Rules:
 * - Nothing happens while the focus is in a text field, a number field or a list box
 *   (input, textarea, select, contenteditable): typing a robot's name never rewards it. The one
 *   exception is releasing Space, which always ends push-to-talk (a talk must never get stuck).
 * - Held keys repeat: a repeated keydown is never a second reward or a second talk.
 * - Letters go by the character (`key`), so the shortcuts follow the keyboard layout; with
 *   Ctrl, Alt or ⌘ (other than Ctrl/⌘+Z) they are the browser's, not ours.
 * - Space is push-to-talk everywhere else, focused buttons included (its default is
 *   prevented, so it neither scrolls nor presses the focused button): press Enter to activate a
 *   focused button. On a checkbox or a radio button Space keeps its usual meaning.
 * - IME composition is left alone.
 */
import type { Label } from '../protocol/messages';

export type KeyAction =
  | { kind: 'reward'; label: Label }
  | { kind: 'undo' }
  | { kind: 'pause' }
  | { kind: 'replay' }
  | { kind: 'talk'; down: boolean };

export interface KeyTarget {
  tagName?: string;
  type?: string;
  isContentEditable?: boolean;
}

export interface KeyEventLike {
  type: string;
  key: string;
  code?: string;
  repeat: boolean;
  ctrlKey: boolean;
  metaKey: boolean;
  altKey: boolean;
  shiftKey?: boolean;
  isComposing?: boolean;
  target: KeyTarget | EventTarget | null;
}

export interface KeyDecision {
  action: KeyAction | null;
  /** Call `preventDefault()` on the event. */
  preventDefault: boolean;
}

/** What each shortcut is shown as, on its button. */
export const SHORTCUT_LABELS = { good: 'G', none: 'N', bad: 'B', undo: 'U', pause: 'P', replay: 'R', talk: 'Space' } as const;

const LETTERS: Record<string, KeyAction> = {
  g: { kind: 'reward', label: 'good' },
  n: { kind: 'reward', label: 'none' },
  b: { kind: 'reward', label: 'bad' },
  u: { kind: 'undo' },
  p: { kind: 'pause' },
  r: { kind: 'replay' },
};

/** Input types that take a typed value (everything but buttons, checkboxes, radios, range, colour, file). */
const NON_TEXT_INPUTS = new Set(['button', 'submit', 'reset', 'checkbox', 'radio', 'range', 'color', 'file', 'image']);

function asTarget(target: KeyEventLike['target']): KeyTarget {
  return (target ?? {}) as KeyTarget;
}

/** True when keys typed at `target` are text (or a choice in a list), not shortcuts. */
export function isTextEntry(target: KeyEventLike['target']): boolean {
  const t = asTarget(target);
  if (t.isContentEditable === true) return true;
  const tag = (t.tagName ?? '').toUpperCase();
  if (tag === 'TEXTAREA' || tag === 'SELECT') return true;
  if (tag === 'INPUT') return !NON_TEXT_INPUTS.has((t.type ?? 'text').toLowerCase());
  return false;
}

function isToggle(target: KeyEventLike['target']): boolean {
  const t = asTarget(target);
  return (t.tagName ?? '').toUpperCase() === 'INPUT' && ['checkbox', 'radio'].includes((t.type ?? '').toLowerCase());
}

const NOTHING: KeyDecision = { action: null, preventDefault: false };

export function isSpace(e: Pick<KeyEventLike, 'key' | 'code'>): boolean {
  return e.code === 'Space' || e.key === ' ' || e.key === 'Spacebar';
}

/** The shortcut a keydown or keyup stands for, if any. */
export function keyAction(e: KeyEventLike): KeyDecision {
  if (e.isComposing === true) return NOTHING;
  const typing = isTextEntry(e.target);
  if (isSpace(e)) {
    if (e.type === 'keyup') return { action: { kind: 'talk', down: false }, preventDefault: !typing && !isToggle(e.target) };
    if (e.type !== 'keydown' || typing || isToggle(e.target) || e.ctrlKey || e.metaKey || e.altKey) return NOTHING;
    return { action: e.repeat ? null : { kind: 'talk', down: true }, preventDefault: true };
  }
  if (e.type !== 'keydown' || typing) return NOTHING;
  const key = e.key.toLowerCase();
  if ((e.ctrlKey || e.metaKey) && !e.altKey && key === 'z' && e.shiftKey !== true) {
    return { action: e.repeat ? null : { kind: 'undo' }, preventDefault: true };
  }
  if (e.ctrlKey || e.metaKey || e.altKey) return NOTHING;
  const action = LETTERS[key];
  if (action === undefined) return NOTHING;
  return { action: e.repeat ? null : action, preventDefault: true };
}
