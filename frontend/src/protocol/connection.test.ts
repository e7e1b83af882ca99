import { afterEach, beforeEach, describe, expect, it, vi } from 'vitest';
import {
  backoffDelay,
  RobotConnection,
  wsUrlFor,
  type ConnectionState,
  type StateChange,
} from './connection';
import { FakeSocket } from './fake-socket';
import { decodeAudioFrame, encodeAudioFrame, KIND_MICROPHONE, KIND_PROMPT, KIND_UTTERANCE } from './frames';

const welcome = {
  type: 'welcome',
  protocol: 1,
  robot_id: 7,
  name: 'Ada',
  learner: 'default',
  voice: 'child',
  sample_rate: 11025,
  tick_seconds: 1,
  pacing: 'continuous',
  teacher: 'human',
  paused: false,
  max_message_bytes: 1 << 20,
  turn_timeout: 3,
  reward_window: 3,
};

function setup(options: Partial<ConstructorParameters<typeof RobotConnection>[0]> = {}) {
  const sockets: FakeSocket[] = [];
  const conn = new RobotConnection({
    robotId: 7,
    url: 'ws://test/ws/robots/7',
    createSocket: (url) => {
      const s = new FakeSocket(url);
      sockets.push(s);
      return s;
    },
    random: () => 0.5, // no jitter
    ...options,
  });
  const states: StateChange[] = [];
  conn.on('state', (c) => states.push(c));
  const last = () => sockets[sockets.length - 1];
  const ready = () => {
    last().open();
    last().receive(welcome);
  };
  return { conn, sockets, states, last, ready, seen: () => states.map((s) => s.state) };
}

describe('RobotConnection', () => {
  beforeEach(() => {
    vi.useFakeTimers();
  });
  afterEach(() => {
    vi.useRealTimers();
  });

  it('builds the URL from the page host', () => {
    expect(wsUrlFor(3, { protocol: 'http:', host: '127.0.0.1:8000' })).toBe('ws://127.0.0.1:8000/ws/robots/3');
    expect(wsUrlFor(3, { protocol: 'https:', host: 'babbler.example' })).toBe('wss://babbler.example/ws/robots/3');
  });

  it('says hello on open and is ready after the welcome', () => {
    const t = setup();
    const welcomes: unknown[] = [];
    t.conn.on('welcome', (w) => welcomes.push(w));
    t.conn.connect();
    expect(t.last().url).toBe('ws://test/ws/robots/7');
    expect(t.last().binaryType).toBe('arraybuffer');
    expect(t.conn.state).toBe('connecting');
    t.last().open();
    expect(t.last().json()).toEqual([{ type: 'hello', protocol: 1 }]);
    expect(t.conn.ready).toBe(false);
    expect(t.conn.sendReward(1, 'good')).toBeNull(); // nothing goes out before the welcome
    t.last().receive(welcome);
    expect(t.conn.ready).toBe(true);
    expect(welcomes).toEqual([welcome]);
    expect(t.conn.welcome).toEqual(welcome);
    expect(t.seen()).toEqual(['connecting', 'ready']);
  });

  it('sends rewards and undos with increasing request ids, and the other messages', () => {
    const t = setup();
    t.conn.connect();
    t.ready();
    expect(t.conn.sendReward(17, 'good')).toBe(1);
    expect(t.conn.sendReward(18, 'bad')).toBe(2);
    expect(t.conn.sendUndo()).toBe(3);
    expect(t.conn.sendControl('pause')).toBe(true);
    expect(t.conn.sendTeacher({ mode: 'stage2', vowels: ['a'], error_rate: 0.1 })).toBe(true);
    expect(t.conn.sendPacing('turn-taking', 0.5)).toBe(true);
    expect(t.last().json().slice(1)).toEqual([
      { type: 'reward', utterance_id: 17, label: 'good', request_id: 1 },
      { type: 'reward', utterance_id: 18, label: 'bad', request_id: 2 },
      { type: 'undo', request_id: 3 },
      { type: 'control', action: 'pause' },
      { type: 'teacher', mode: 'stage2', vowels: ['a'], error_rate: 0.1 },
      { type: 'pacing', mode: 'turn-taking', tick_seconds: 0.5 },
    ]);
    expect(() => t.conn.sendPacing('continuous', 9)).toThrow(/tick_seconds/);
  });

  it('routes server messages to their events', () => {
    const t = setup();
    const got: string[] = [];
    t.conn.on('tick', (m) => got.push(`tick ${m.tick}`));
    t.conn.on('ack', (m) => got.push(`ack ${m.utterance_id} ${m.status} #${m.request_id}`));
    t.conn.on('undoAck', (m) => got.push(`undo ${m.undone}`));
    t.conn.on('serverError', (m) => got.push(`error ${m.code}`));
    t.conn.on('status', (m) => got.push(`status ${m.paused}`));
    t.conn.connect();
    t.ready();
    t.last().receive({ type: 'state', tick: 4, time: 4, context_id: 1, is_new_context: false, reason: 'spoke', utterance_id: 9 });
    t.last().receive({ type: 'ack', utterance_id: 9, label: 'good', status: 'applied', request_id: 1 });
    t.last().receive({ type: 'undo_ack', utterance_id: 9, undone: true, reason: 'undone' });
    t.last().receive({ type: 'error', code: 'rate_limited', message: 'slow down' });
    t.last().receive({ type: 'status', paused: true, teacher: 'human', pacing: 'continuous', tick_seconds: 1 });
    expect(got).toEqual(['tick 4', 'ack 9 applied #1', 'undo true', 'error rate_limited', 'status true']);
  });

  it('reports bad frames and unknown types without dropping the connection', () => {
    const t = setup();
    const errors: string[] = [];
    const ticks: number[] = [];
    t.conn.on('protocolError', (e) => errors.push(`${e.name}: ${e.message}`));
    t.conn.on('tick', (m) => ticks.push(m.tick));
    t.conn.connect();
    t.ready();
    t.last().receive('not json');
    t.last().receive({ type: 'surprise', x: 1 });
    t.last().receive({ type: 'state', tick: 'x' });
    t.last().receive(new ArrayBuffer(3));
    t.last().receive(encodeAudioFrame(KIND_MICROPHONE, 0, 11025, new Int16Array(2))); // the server never sends kind 2
    t.last().receive({ type: 'state', tick: 5, time: 5, context_id: 1, is_new_context: false, reason: 'spoke', utterance_id: 10 });
    expect(errors).toHaveLength(5);
    expect(errors[1]).toMatch(/unknown message type "surprise"/);
    expect(errors[3]).toMatch(/AudioFrameError/);
    expect(ticks).toEqual([5]);
    expect(t.conn.state).toBe('ready');
  });

  it('decodes robot utterances and teacher prompts', () => {
    const t = setup();
    const frames: { kind: number; id: number; n: number; first: number }[] = [];
    t.conn.on('audio', (f) => frames.push({ kind: f.kind, id: f.utteranceId, n: f.samples.length, first: f.samples[0] }));
    t.conn.connect();
    t.ready();
    t.last().receive(encodeAudioFrame(KIND_UTTERANCE, 17, 11025, Int16Array.from([16384, 0, 0])));
    t.last().receive(encodeAudioFrame(KIND_PROMPT, 0, 11025, Int16Array.from([-16384])));
    expect(frames).toEqual([
      { kind: 0, id: 17, n: 3, first: 0.5 },
      { kind: 1, id: 0, n: 1, first: -0.5 },
    ]);
  });

  it('sends microphone blocks as kind-2 frames, and drops them when not ready or backed up', () => {
    const t = setup({ maxBufferedBytes: 10_000 });
    t.conn.connect();
    const block = Int16Array.from({ length: 1024 }, (_, i) => i - 512);
    expect(t.conn.sendMic(block, 11025)).toBe(false);
    t.ready();
    expect(t.conn.sendMic(block, 11025)).toBe(true);
    const frame = decodeAudioFrame(t.last().sent[1] as ArrayBuffer);
    expect(frame).toMatchObject({ kind: KIND_MICROPHONE, utteranceId: 0, sampleRate: 11025 });
    expect(frame.samples[0]).toBe(-512 / 32768);
    t.last().bufferedAmount = 20_000;
    expect(t.conn.sendMic(block, 11025)).toBe(false);
    expect(t.conn.droppedMicFrames).toBe(1);
    expect(t.conn.sentMicFrames).toBe(1);
  });

  it('reconnects after a drop with a growing backoff, reset by a welcome', async () => {
    const t = setup();
    t.conn.connect();
    t.ready();
    t.last().drop(1013, 'the server is full');
    expect(t.states.at(-1)).toMatchObject({ state: 'waiting', attempt: 1, retryInMs: 500, code: 1013 });
    expect(t.conn.sendReward(1, 'good')).toBeNull();
    await vi.advanceTimersByTimeAsync(499);
    expect(t.sockets).toHaveLength(1);
    await vi.advanceTimersByTimeAsync(1);
    expect(t.sockets).toHaveLength(2);
    t.last().drop(1006); // refused before it opened
    expect(t.states.at(-1)).toMatchObject({ state: 'waiting', attempt: 2, retryInMs: 1000 });
    await vi.advanceTimersByTimeAsync(1000);
    t.last().drop(1011);
    expect(t.states.at(-1)).toMatchObject({ attempt: 3, retryInMs: 2000 });
    await vi.advanceTimersByTimeAsync(2000);
    expect(t.sockets).toHaveLength(4);
    t.ready(); // back: the count starts again
    expect(t.conn.ready).toBe(true);
    t.last().drop(1006);
    expect(t.states.at(-1)).toMatchObject({ state: 'waiting', attempt: 1, retryInMs: 500 });
    expect(t.states.at(-1)?.reason).toMatch(/code 1006/);
  });

  it('caps the backoff and spreads it with jitter', () => {
    expect([1, 2, 3, 4, 5, 6, 10].map((a) => backoffDelay(a))).toEqual([500, 1000, 2000, 4000, 8000, 8000, 8000]);
    const low = setup({ random: () => 0 });
    low.conn.connect();
    low.last().drop();
    expect(low.states.at(-1)?.retryInMs).toBe(400);
    const high = setup({ random: () => 0.999999 });
    high.conn.connect();
    high.last().drop();
    expect(high.states.at(-1)?.retryInMs).toBe(600);
  });

  it('gives up on a connection that opens but never welcomes, and tries again', async () => {
    const t = setup({ welcomeTimeoutMs: 2000 });
    t.conn.connect();
    t.last().open();
    await vi.advanceTimersByTimeAsync(2000);
    expect(t.sockets[0].closedWith).toBe(4000);
    expect(t.states.at(-1)).toMatchObject({ state: 'waiting', attempt: 1 });
    expect(t.states.at(-1)?.reason).toMatch(/no welcome/);
    await vi.advanceTimersByTimeAsync(500);
    expect(t.sockets).toHaveLength(2);
  });

  it('does not retry after a final close code, nor after close()', async () => {
    const t = setup();
    t.conn.connect();
    t.ready();
    t.last().drop(4404, 'no robot 7');
    expect(t.states.at(-1)).toMatchObject({ state: 'failed', reason: 'closed (code 4404: no robot 7)', code: 4404 });
    await vi.advanceTimersByTimeAsync(60_000);
    expect(t.sockets).toHaveLength(1);

    const u = setup();
    u.conn.connect();
    u.ready();
    u.last().drop(1006);
    u.conn.close(); // while waiting: the pending retry is cancelled
    await vi.advanceTimersByTimeAsync(60_000);
    expect(u.sockets).toHaveLength(1);
    expect(u.conn.state).toBe<ConnectionState>('closed');

    const v = setup();
    v.conn.connect();
    v.ready();
    v.conn.close();
    expect(v.sockets[0].closedWith).toBe(1000);
    v.sockets[0].drop(1000); // a late close event from the old socket changes nothing
    await vi.advanceTimersByTimeAsync(60_000);
    expect(v.sockets).toHaveLength(1);
    expect(v.seen()).toEqual(['connecting', 'ready', 'closed']);
  });

  it('retries when the socket cannot even be created', async () => {
    let calls = 0;
    const t = setup({
      createSocket: () => {
        calls += 1;
        throw new Error('SyntaxError: bad URL');
      },
    });
    t.conn.connect();
    expect(t.states.at(-1)).toMatchObject({ state: 'waiting', reason: 'SyntaxError: bad URL' });
    await vi.advanceTimersByTimeAsync(500);
    expect(calls).toBe(2);
    t.conn.close();
  });

  it('ignores messages from a socket it has left behind', async () => {
    const t = setup();
    const ticks: number[] = [];
    t.conn.on('tick', (m) => ticks.push(m.tick));
    t.conn.connect();
    t.ready();
    const old = t.last();
    const onmessage = old.onmessage;
    old.drop(1006);
    await vi.advanceTimersByTimeAsync(500);
    t.ready();
    onmessage?.({ data: JSON.stringify({ type: 'state', tick: 1, time: 1, context_id: null, is_new_context: false, reason: 'x', utterance_id: null }) });
    expect(ticks).toEqual([]);
  });
});
