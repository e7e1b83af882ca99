import { afterEach, beforeEach, describe, expect, it, vi } from 'vitest';
import { ApiError } from '../api/rest';
import { FakeSocket } from '../protocol/fake-socket';
import type { HostSnapshot } from '../protocol/messages';
import { HostFeed, hostWsUrl, type FeedMode } from './feed';
import { hostRobot, hostSnapshot } from './fixtures';

function setup(token: string | null = 'host-token', polls: (() => Promise<HostSnapshot>)[] = []) {
  const sockets: FakeSocket[] = [];
  let pollCount = 0;
  const feed = new HostFeed({
    token,
    url: 'ws://test/ws/host',
    createSocket: (url) => {
      const s = new FakeSocket(url);
      sockets.push(s);
      return s;
    },
    fetchSnapshot: () => {
      pollCount += 1;
      const next = polls.shift();
      return next ? next() : Promise.resolve(hostSnapshot(pollCount, [hostRobot(1, { ticks: pollCount })]));
    },
    pollMs: 2000,
    staleMs: 5000,
    random: () => 0.5, // no jitter
  });
  const snapshots: HostSnapshot[] = [];
  const modes: FeedMode[] = [];
  feed.onSnapshot((s) => snapshots.push(s));
  feed.onStatus((s) => modes.push(s.mode));
  return { feed, sockets, snapshots, modes, last: () => sockets[sockets.length - 1], polls: () => pollCount };
}

describe('HostFeed', () => {
  beforeEach(() => {
    vi.useFakeTimers();
  });
  afterEach(() => {
    vi.useRealTimers();
  });

  it('builds the socket URL from the page host', () => {
    expect(hostWsUrl({ protocol: 'http:', host: '10.0.0.2:8000' })).toBe('ws://10.0.0.2:8000/ws/host');
    expect(hostWsUrl({ protocol: 'https:', host: 'school.example' })).toBe('wss://school.example/ws/host');
  });

  it('says hello with the host token, and is live once snapshots arrive; polling stops', async () => {
    const t = setup();
    t.feed.start();
    expect(t.feed.status.mode).toBe('connecting');
    t.last().open();
    expect(t.last().json()).toEqual([{ type: 'hello', protocol: 1, token: 'host-token' }]);
    await vi.advanceTimersByTimeAsync(0); // the first poll fills the screen while the socket opens
    expect(t.polls()).toBe(1);
    t.last().receive(hostSnapshot(100, [hostRobot(1, { ticks: 7 })]));
    expect(t.feed.status.mode).toBe('live');
    expect(t.snapshots.at(-1)?.data[0].ticks).toBe(7);
    for (let second = 1; second <= 10; second += 1) {
      await vi.advanceTimersByTimeAsync(1000);
      t.last().receive(hostSnapshot(100 + second, [hostRobot(1, { ticks: 7 + second })]));
    }
    expect(t.polls()).toBe(1); // no polling while live
    expect(t.feed.status.mode).toBe('live');
    expect(t.snapshots).toHaveLength(12);
  });

  it('sends no token where there is none (a loopback server)', () => {
    const t = setup(null);
    t.feed.start();
    t.last().open();
    expect(t.last().json()).toEqual([{ type: 'hello', protocol: 1 }]);
  });

  it('falls back to polling when the socket drops, and goes back to live when it returns', async () => {
    const t = setup();
    t.feed.start();
    t.last().open();
    t.last().receive(hostSnapshot(1, []));
    await vi.advanceTimersByTimeAsync(0);
    const before = t.polls();
    t.last().drop(1006);
    expect(t.feed.status.mode).toBe('polling');
    expect(t.feed.status.detail).toMatch(/live connection closed \(code 1006\); polling every 2 s, reconnecting in 0.5 s/);
    await vi.advanceTimersByTimeAsync(0);
    expect(t.polls()).toBe(before + 1);
    expect(t.snapshots.at(-1)?.data[0].ticks).toBe(before + 1);
    await vi.advanceTimersByTimeAsync(2000);
    expect(t.polls()).toBe(before + 2);
    // reopened after the backoff (0.5 s, already passed): live again, polling stops
    expect(t.sockets).toHaveLength(2);
    t.last().open();
    t.last().receive(hostSnapshot(50, []));
    expect(t.feed.status.mode).toBe('live');
    const after = t.polls();
    await vi.advanceTimersByTimeAsync(4000);
    expect(t.polls()).toBe(after);
  });

  it('takes a socket silent for too long for dead', async () => {
    const t = setup();
    t.feed.start();
    t.last().open();
    t.last().receive(hostSnapshot(1, []));
    await vi.advanceTimersByTimeAsync(5001);
    expect(t.feed.status.mode).toBe('polling');
    expect(t.feed.status.detail).toMatch(/went silent for 5 s/);
    expect(t.sockets[0].closedWith).toBe(4000);
  });

  it('is refused, with the server’s reason, on close 4403 after an error frame, and stops', async () => {
    const t = setup('wrong');
    t.feed.start();
    t.last().open();
    t.last().receive({ type: 'error', code: 'refused', message: 'this token is not the host token' });
    t.last().drop(4403, 'refused');
    expect(t.feed.status).toEqual({ mode: 'refused', detail: 'this token is not the host token' });
    const polls = t.polls();
    await vi.advanceTimersByTimeAsync(60_000);
    expect(t.sockets).toHaveLength(1);
    expect(t.polls()).toBe(polls);
  });

  it('is refused when a poll answers 401 or 403', async () => {
    const t = setup(null, [() => Promise.reject(new ApiError('the host token is required', 401))]);
    t.feed.start();
    await vi.advanceTimersByTimeAsync(0);
    expect(t.feed.status).toEqual({ mode: 'refused', detail: 'the host token is required' });
    expect(t.sockets[0].closedWith).toBe(1000);
  });

  it('keeps polling through other errors, and skips a malformed snapshot without stopping', async () => {
    const t = setup('host-token', [() => Promise.reject(new TypeError('Failed to fetch'))]);
    t.feed.start();
    await vi.advanceTimersByTimeAsync(0);
    expect(t.feed.status.detail).toMatch(/does not answer \(Failed to fetch\)/);
    await vi.advanceTimersByTimeAsync(2000);
    expect(t.snapshots).toHaveLength(1);
    t.last().open();
    t.last().receive({ type: 'host', time: 1, count: 1, live: 0, connections: 1, data: [{ id: 'x' }] });
    expect(t.feed.status.detail).toMatch(/malformed and skipped: host.data\[0\]/);
    expect(t.snapshots).toHaveLength(1);
    t.last().receive(hostSnapshot(3, []));
    expect(t.feed.status.mode).toBe('live');
  });

  it('stops for good: no socket, no poll', async () => {
    const t = setup();
    t.feed.start();
    t.feed.stop();
    expect(t.feed.status.mode).toBe('stopped');
    expect(t.sockets[0].closedWith).toBe(1000);
    await vi.advanceTimersByTimeAsync(10_000);
    expect(t.polls()).toBe(0);
    expect(t.modes).toEqual(['connecting', 'stopped']);
  });
});
