import { describe, expect, it } from 'vitest';
import { hostRobot, hostSnapshot } from '../host/fixtures';
import { fetchAccess, fetchHostSnapshot, issueToken, joinUrl, parseHostSnapshot, parseIssuedToken } from './host';
import { ApiError } from './rest';
import { fakeFetch } from './fake-fetch';
import { Tokens } from './tokens';

const hostTokens = () => new Tokens({ href: 'http://school:8000/?view=host#token=the-host', replaceUrl: () => {}, session: null, local: null });

describe('host API', () => {
  it('validates a snapshot: defaults, the tag, each field by its path', () => {
    const wire = { ...hostSnapshot(5, [hostRobot(1, { curve: [{ tick: 1, balance: 0, distance: 0.5 }] })]), extra: 1 };
    const parsed = parseHostSnapshot(wire);
    expect(parsed.data[0].curve[0]).toEqual({ tick: 1, balance: 0, distance: 0.5 });
    expect('extra' in parsed).toBe(false);
    const { type: _type, ...untagged } = hostSnapshot(5, []);
    expect(parseHostSnapshot(untagged).type).toBe('host');
    expect(() => parseHostSnapshot({ ...wire, type: 'state' })).toThrow(/expected a "host" snapshot/);
    const bad = structuredClone(wire);
    (bad.data[0].curve[0] as { balance: unknown }).balance = 'x';
    expect(() => parseHostSnapshot(bad)).toThrow('host.data[0].curve[0].balance: expected an integer');
  });

  it('fetches the snapshot with the host token; a malformed one is an ApiError', async () => {
    const f = fakeFetch(200, hostSnapshot(1, [hostRobot(2)]));
    const snap = await fetchHostSnapshot({ fetch: f.fetch, tokens: hostTokens() });
    expect(snap.data[0].id).toBe(2);
    expect(f.calls[0].url).toBe('/api/host/robots');
    expect((f.calls[0].init.headers as Record<string, string>).Authorization).toBe('Bearer the-host');
    await expect(fetchHostSnapshot({ fetch: fakeFetch(200, { data: 1 }).fetch })).rejects.toThrow(/malformed/);
    const refused = fetchHostSnapshot({ fetch: fakeFetch(403, { detail: 'this token is not the host token' }).fetch });
    await expect(refused).rejects.toMatchObject({ status: 403, message: 'this token is not the host token' });
  });

  it('issues a new token with the page’s (host) token, not the robot’s kept one', async () => {
    const store = new Map<string, string>();
    const local = { getItem: (k: string) => store.get(k) ?? null, setItem: (k: string, v: string) => void store.set(k, v), removeItem: (k: string) => void store.delete(k) };
    const tokens = new Tokens({ href: 'http://school:8000/?token=the-host', replaceUrl: () => {}, session: null, local });
    tokens.remember(4, 'robot-4');
    const f = fakeFetch(201, { robot_id: 4, token: 'new-4', join_path: '/?robot=4&token=new-4' });
    const issued = await issueToken(4, { fetch: f.fetch, tokens });
    expect(issued).toEqual({ robotId: 4, token: 'new-4', joinPath: '/?robot=4&token=new-4' });
    expect(f.calls[0]).toMatchObject({ url: '/api/robots/4/token', init: { method: 'POST' } });
    expect((f.calls[0].init.headers as Record<string, string>).Authorization).toBe('Bearer the-host');
    expect(joinUrl(issued, 'http://10.0.0.2:8000/')).toBe('http://10.0.0.2:8000/?robot=4&token=new-4');
    expect(() => parseIssuedToken({ robot_id: 4, token: 'x', join_path: 'http://evil/' })).toThrow(ApiError);
  });

  it('reads what the server requires', async () => {
    const f = fakeFetch(200, { tokens_required: true, open_creation: false, robots: 3, limits: {} });
    expect(await fetchAccess({ fetch: f.fetch })).toEqual({ tokensRequired: true, openCreation: false });
    await expect(fetchAccess({ fetch: fakeFetch(200, { tokens_required: 'yes' }).fetch })).rejects.toThrow(ApiError);
  });
});
