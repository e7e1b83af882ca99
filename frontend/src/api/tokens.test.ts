import { describe, expect, it } from 'vitest';
import { MemoryStore } from './memory-store';
import { Tokens, type TokenStore } from './tokens';


function make(href: string, session = new MemoryStore(), local = new MemoryStore()) {
  const shown: string[] = [];
  const tokens = new Tokens({ href, replaceUrl: (u) => shown.push(u), session, local });
  return { tokens, shown, session, local };
}

describe('Tokens', () => {
  it('has none on a plain address, and sends nothing', () => {
    const { tokens, shown } = make('http://127.0.0.1:8000/?probe&robot=3');
    expect(tokens.pageToken).toBeNull();
    expect(tokens.headers(3)).toEqual({});
    expect(tokens.link('/api/robots/3/brain', 3)).toBe('/api/robots/3/brain');
    expect(shown).toEqual([]); // the address is left alone
  });

  it('takes the page token from ?token= and out of the address bar, and keeps it for the tab', () => {
    const session = new MemoryStore();
    const { tokens, shown } = make('http://school:8000/?robot=3&token=s3cr%2Bt#x', session);
    expect(tokens.pageToken).toBe('s3cr+t');
    expect(shown).toEqual(['/?robot=3#x']);
    expect(tokens.headers()).toEqual({ Authorization: 'Bearer s3cr+t' });
    expect(tokens.link('/api/robots/3/history.csv?session_id=2', 3)).toBe('/api/robots/3/history.csv?session_id=2&token=s3cr%2Bt');
    // reloaded without it: the tab still has it
    expect(make('http://school:8000/?robot=3', session).tokens.pageToken).toBe('s3cr+t');
    expect(make('http://school:8000/?probe&token=t').shown).toEqual(['/?probe']);
    expect(make('http://school:8000/?token=t').shown).toEqual(['/']);
  });

  it('takes it from the fragment too (#token=, never sent to the server), and out of the address bar', () => {
    const session = new MemoryStore();
    const { tokens, shown } = make('http://school:8000/?view=host#token=h0st&x=1', session);
    expect(tokens.pageToken).toBe('h0st');
    expect(shown).toEqual(['/?view=host#x=1']);
    expect(make('http://school:8000/?view=host', session).tokens.pageToken).toBe('h0st');
    expect(make('http://school:8000/#token=t').shown).toEqual(['/']);
  });

  it('takes a typed token, refuses one that cannot be a token, and forgets a refused one', () => {
    const session = new MemoryStore();
    const { tokens } = make('http://school:8000/?view=host', session);
    expect(tokens.usePageToken('  typed-token \n')).toBe(true);
    expect(tokens.pageToken).toBe('typed-token');
    expect(tokens.headers()).toEqual({ Authorization: 'Bearer typed-token' });
    expect(make('http://school:8000/', session).tokens.pageToken).toBe('typed-token'); // kept for the tab
    for (const bad of ['', '   ', 'two words', 'x'.repeat(257)]) expect(tokens.usePageToken(bad)).toBe(false);
    expect(tokens.pageToken).toBe('typed-token');
    tokens.clearPageToken();
    expect(tokens.pageToken).toBeNull();
    expect(tokens.headers()).toEqual({});
    expect(make('http://school:8000/', session).tokens.pageToken).toBeNull();
  });

  it('prefers a robot’s own token, per server, and forgets one that was refused', () => {
    const local = new MemoryStore();
    const { tokens } = make('http://school:8000/?token=host', new MemoryStore(), local);
    tokens.remember(7, 'robot-7');
    tokens.remember(8, 42); // not a token: ignored
    expect(tokens.tokenFor(7)).toBe('robot-7');
    expect(tokens.tokenFor(8)).toBe('host');
    expect(tokens.tokenFor(null)).toBe('host');
    expect(make('http://other:8000/', new MemoryStore(), local).tokens.tokenFor(7)).toBeNull();
    expect(tokens.forget(7)).toBe(true);
    expect(tokens.forget(7)).toBe(false);
    expect(tokens.tokenFor(7)).toBe('host');
  });

  it('survives storage that refuses', () => {
    const broken: TokenStore = {
      getItem: () => {
        throw new Error('SecurityError');
      },
      setItem: () => {
        throw new Error('QuotaExceededError');
      },
      removeItem: () => {
        throw new Error('SecurityError');
      },
    };
    const tokens = new Tokens({ href: 'http://h/?token=t', replaceUrl: () => {}, session: broken, local: broken });
    expect(tokens.pageToken).toBe('t');
    tokens.remember(1, 'r');
    expect(tokens.tokenFor(1)).toBe('t');
  });
});

describe('a join link', () => {
  it('keeps its token as the robot’s own, so a new tab (a browser restart) still opens the robot', () => {
    const local = new MemoryStore();
    make('http://school:8000/?robot=4&token=join-me', new MemoryStore(), local);
    const later = make('http://school:8000/', new MemoryStore(), local).tokens; // sessionStorage is gone
    expect(later.pageToken).toBeNull();
    expect(later.tokenFor(4)).toBe('join-me');
    expect(later.tokenFor(5)).toBeNull();
  });
});
