import { describe, expect, it } from 'vitest';
import { isTextEntry, keyAction, type KeyEventLike, type KeyTarget } from './keyboard';

const body: KeyTarget = { tagName: 'BODY' };

function key(k: string, more: Partial<KeyEventLike> = {}): KeyEventLike {
  return {
    type: 'keydown',
    key: k,
    code: k === ' ' ? 'Space' : `Key${k.toUpperCase()}`,
    repeat: false,
    ctrlKey: false,
    metaKey: false,
    altKey: false,
    shiftKey: false,
    target: body,
    ...more,
  };
}

describe('keyAction', () => {
  it('maps G / N / B to rewards, U and Ctrl/⌘+Z to undo, P to pause, in either case', () => {
    expect(keyAction(key('g')).action).toEqual({ kind: 'reward', label: 'good' });
    expect(keyAction(key('N', { shiftKey: true })).action).toEqual({ kind: 'reward', label: 'none' });
    expect(keyAction(key('b')).action).toEqual({ kind: 'reward', label: 'bad' });
    expect(keyAction(key('u')).action).toEqual({ kind: 'undo' });
    expect(keyAction(key('z', { ctrlKey: true }))).toEqual({ action: { kind: 'undo' }, preventDefault: true });
    expect(keyAction(key('z', { metaKey: true })).action).toEqual({ kind: 'undo' });
    expect(keyAction(key('p')).action).toEqual({ kind: 'pause' });
    expect(keyAction(key('r')).action).toEqual({ kind: 'replay' });
    expect(keyAction(key('r', { ctrlKey: true })).action).toBeNull(); // Ctrl+R stays the browser's reload
    expect(keyAction(key('g')).preventDefault).toBe(true);
  });

  it('leaves other keys, keyups of letters and browser shortcuts alone', () => {
    expect(keyAction(key('x'))).toEqual({ action: null, preventDefault: false });
    expect(keyAction(key('Enter'))).toEqual({ action: null, preventDefault: false });
    expect(keyAction(key('g', { type: 'keyup' })).action).toBeNull();
    expect(keyAction(key('b', { ctrlKey: true })).action).toBeNull(); // Ctrl+B is the browser's
    expect(keyAction(key('n', { metaKey: true })).action).toBeNull();
    expect(keyAction(key('g', { altKey: true })).action).toBeNull();
    expect(keyAction(key('z', { ctrlKey: true, shiftKey: true })).action).toBeNull(); // redo
    expect(keyAction(key('z')).action).toBeNull();
  });

  it('never repeats: a held key gives one action', () => {
    expect(keyAction(key('g', { repeat: true }))).toEqual({ action: null, preventDefault: true });
    expect(keyAction(key('z', { ctrlKey: true, repeat: true })).action).toBeNull();
    expect(keyAction(key(' ', { repeat: true }))).toEqual({ action: null, preventDefault: true });
  });

  it('makes Space push-to-talk: down on keydown, up on keyup, even on a focused button', () => {
    expect(keyAction(key(' '))).toEqual({ action: { kind: 'talk', down: true }, preventDefault: true });
    expect(keyAction(key(' ', { type: 'keyup' }))).toEqual({ action: { kind: 'talk', down: false }, preventDefault: true });
    const button = { tagName: 'BUTTON' };
    expect(keyAction(key(' ', { target: button }))).toEqual({ action: { kind: 'talk', down: true }, preventDefault: true });
    expect(keyAction(key('g', { target: button })).action).toEqual({ kind: 'reward', label: 'good' });
  });

  it('is silent while typing in a field, but a Space release still ends the talk', () => {
    for (const target of [
      { tagName: 'INPUT', type: 'text' },
      { tagName: 'INPUT' },
      { tagName: 'input', type: 'number' },
      { tagName: 'TEXTAREA' },
      { tagName: 'SELECT' },
      { tagName: 'DIV', isContentEditable: true },
    ]) {
      expect(keyAction(key('g', { target })).action).toBeNull();
      expect(keyAction(key('u', { target })).action).toBeNull();
      expect(keyAction(key('z', { target, ctrlKey: true })).action).toBeNull(); // the field's own undo
      expect(keyAction(key(' ', { target }))).toEqual({ action: null, preventDefault: false });
      expect(keyAction(key(' ', { target, type: 'keyup' }))).toEqual({ action: { kind: 'talk', down: false }, preventDefault: false });
    }
  });

  it('leaves Space to checkboxes and radio buttons, but keeps the letters', () => {
    const box = { tagName: 'INPUT', type: 'checkbox' };
    expect(keyAction(key(' ', { target: box }))).toEqual({ action: null, preventDefault: false });
    expect(keyAction(key(' ', { target: { tagName: 'INPUT', type: 'radio' } })).action).toBeNull();
    expect(keyAction(key('b', { target: box })).action).toEqual({ kind: 'reward', label: 'bad' });
  });

  it('ignores keys during IME composition and Space with modifiers', () => {
    expect(keyAction(key('g', { isComposing: true })).action).toBeNull();
    expect(keyAction(key(' ', { ctrlKey: true })).action).toBeNull();
  });
});

describe('isTextEntry', () => {
  it('tells text fields from other controls', () => {
    expect(isTextEntry({ tagName: 'INPUT', type: 'search' } as KeyTarget)).toBe(true);
    expect(isTextEntry({ tagName: 'INPUT', type: 'file' } as KeyTarget)).toBe(false);
    expect(isTextEntry({ tagName: 'INPUT', type: 'range' } as KeyTarget)).toBe(false);
    expect(isTextEntry({ tagName: 'BUTTON' } as KeyTarget)).toBe(false);
    expect(isTextEntry(null)).toBe(false);
  });
});
