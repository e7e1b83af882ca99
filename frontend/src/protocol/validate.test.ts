import { describe, expect, it } from 'vitest';
import type { ClientMessage } from './messages';
import { checkClientMessage, parseServerMessage, ProtocolError } from './validate';

const state = {
  type: 'state',
  tick: 3,
  time: 3.0,
  context_id: 2,
  is_new_context: false,
  reason: 'spoke',
  utterance_id: 17,
  action: [0.1, 0.2],
  hl: { f1: 730 },
  pca: [0.5, -0.25],
  target_pca: null,
  vowel_pca: { a: [0.4, 0.1], i: [-0.3, 0.2] },
  target: 'a',
  distance: 0.31,
  estimate_distance: 0.12,
  formants: [730, null, 2440],
  spectrum_db: [-20, -30],
  rewards: [{ utterance_id: 16, label: 'good', status: 'applied' }],
  reward_balance: 4,
  contexts: 2,
  nearest_vowel: 'a',
  nearest_bark: 0.8,
  closeness: 'close',
  vowel_bark: { a: 0.8, e: 3.1 },
};

function errorOf(text: string): ProtocolError {
  try {
    parseServerMessage(text);
  } catch (error) {
    expect(error).toBeInstanceOf(ProtocolError);
    return error as ProtocolError;
  }
  throw new Error(`accepted ${text}`);
}

describe('parseServerMessage', () => {
  it('accepts a full tick state as it is', () => {
    expect(parseServerMessage(JSON.stringify(state))).toEqual(state);
  });

  it('fills in the defaults of absent optional fields', () => {
    const minimal = { type: 'state', tick: 1, time: 1, context_id: null, is_new_context: true, reason: 'new context', utterance_id: null };
    expect(parseServerMessage(JSON.stringify(minimal))).toEqual({
      ...minimal,
      action: null,
      hl: null,
      pca: null,
      target_pca: null,
      vowel_pca: null,
      target: null,
      distance: null,
      estimate_distance: null,
      formants: null,
      spectrum_db: null,
      rewards: [],
      reward_balance: 0,
      contexts: 0,
      nearest_vowel: null,
      nearest_bark: null,
      closeness: null,
      vowel_bark: null,
    });
    const ack = parseServerMessage('{"type":"ack","utterance_id":5,"label":"bad","status":"late"}');
    expect(ack).toEqual({ type: 'ack', utterance_id: 5, label: 'bad', status: 'late', request_id: null, context_id: null });
  });

  it('drops unknown extra fields rather than refusing the message', () => {
    const msg = parseServerMessage(JSON.stringify({ type: 'error', code: 'refused', message: 'no', since: 2 }));
    expect(msg).toEqual({ type: 'error', code: 'refused', message: 'no' });
  });

  it('refuses what is not JSON, not an object, or has no type', () => {
    expect(errorOf('{nope').code).toBe('bad_json');
    expect(errorOf('[1,2]').code).toBe('bad_json');
    expect(errorOf('{"tick": 1}').code).toBe('bad_json');
    expect(errorOf('{"type": 7}').code).toBe('bad_json');
  });

  it('refuses an unknown type, gracefully (a code the caller can ignore)', () => {
    const e = errorOf('{"type": "hello_there"}');
    expect(e.code).toBe('unknown_type');
    expect(e.message).toContain('hello_there');
    // a client message type coming from the server is just as unknown
    expect(errorOf('{"type": "reward", "utterance_id": 1, "label": "good"}').code).toBe('unknown_type');
  });

  it.each([
    ['a missing required field', { ...state, tick: undefined }, /state\.tick: is missing/],
    ['a float where an integer goes', { ...state, tick: 1.5 }, /state\.tick: expected an integer/],
    ['a string where a number goes', { ...state, distance: '0.3' }, /state\.distance: expected a number/],
    ['null in a non-nullable field', { ...state, is_new_context: null }, /must not be null/],
    ['an unknown enum value', { ...state, target: 'o' }, /state\.target: expected one of/],
    ['a bad item deep inside', { ...state, rewards: [{ utterance_id: 1, label: 'great', status: 'applied' }] }, /state\.rewards\[0\]\.label/],
    ['a non-number in a map', { ...state, hl: { f1: 'x' } }, /state\.hl\.f1/],
    ['an array of the wrong things', { ...state, pca: [1, 'two'] }, /state\.pca\[1\]/],
  ])('refuses %s, naming the path', (_name, body, message) => {
    const e = errorOf(JSON.stringify(body));
    expect(e.code).toBe('bad_message');
    expect(e.message).toMatch(message);
  });
});

describe('checkClientMessage', () => {
  it('passes what the server accepts', () => {
    const ok: ClientMessage[] = [
      { type: 'hello', protocol: 1 },
      { type: 'reward', utterance_id: 1, label: 'good', request_id: 3 },
      { type: 'undo' },
      { type: 'control', action: 'pause' },
      { type: 'teacher', mode: 'stage2', vowels: ['a', 'iy'], error_rate: 0.25 },
      { type: 'pacing', mode: 'turn-taking', tick_seconds: 0.1 },
    ];
    for (const m of ok) expect(() => checkClientMessage(m)).not.toThrow();
  });

  it.each([
    ['utterance id 0', { type: 'reward', utterance_id: 0, label: 'good' }, /utterance_id/],
    ['a tick longer than 5 s', { type: 'pacing', tick_seconds: 6 }, /tick_seconds/],
    ['an empty vowel set', { type: 'teacher', mode: 'stage2', vowels: [] }, /vowels/],
    ['an error rate over 1', { type: 'teacher', mode: 'stage2', error_rate: 1.5 }, /error_rate/],
    ['an extra field', { type: 'control', action: 'pause', now: true }, /control\.now/],
    ['an unknown type', { type: 'shout' }, /unknown message type/],
  ])('refuses %s', (_name, message, error) => {
    expect(() => checkClientMessage(message as unknown as ClientMessage)).toThrow(error);
  });
});
