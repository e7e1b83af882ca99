import type { TeachingSnapshot } from '../teaching/controller';

const CONNECTION_TEXT: Record<string, string> = {
  idle: 'not started',
  connecting: 'connecting…',
  ready: 'connected',
  waiting: 'reconnecting',
  closed: 'stopped',
  failed: 'disconnected',
};

/** What the robot is doing, in plain words (the server's tick `reason`), with a longer tooltip. */
const REASON_TEXT: Record<string, [string, string]> = {
  spoke: ['babbling', 'The robot said something: reward it.'],
  'new context': ['heard something new', 'The robot met a sound it did not know and made a new context (a new situation to learn in).'],
  'own voice': ['listening to itself', 'The robot is quiet while it hears its own last utterance.'],
  'awaiting reward': ['waiting for your reward', 'Turn-taking: the robot waits for your Good, None or Bad.'],
  paused: ['paused', 'The robot is paused: press Resume (P).'],
};

const TEACHER_TEXT: Record<string, string> = { human: 'you', stage2: 'synthetic', listening: 'synthetic (listening)' };

/** The live status line: connection, tick, contexts, paused, teacher, pacing, last error. */
export function SessionStatus({ snap }: { snap: TeachingSnapshot }) {
  const c = snap.connection;
  const s = snap.session;
  const t = snap.lastState;
  const conn =
    c.state === 'waiting' && c.retryInMs !== undefined
      ? `reconnecting in ${(c.retryInMs / 1000).toFixed(1)} s (attempt ${c.attempt})`
      : (CONNECTION_TEXT[c.state] ?? c.state);
  return (
    <dl className="session-status" data-testid="session-status" aria-label="Session status">
      <div className={`conn conn-${c.state}`}>
        <dt>Robot</dt>
        <dd data-testid="conn-state">{conn}</dd>
      </div>
      <div>
        <dt>Tick</dt>
        <dd data-testid="tick">{t?.tick ?? '–'}</dd>
      </div>
      <div>
        <dt title="Situations the robot tells apart by what it hears; each learns its own vowel">Contexts</dt>
        <dd data-testid="contexts">{t?.contexts ?? '–'}</dd>
      </div>
      <div>
        <dt>Robot is</dt>
        <dd data-testid="paused" title={s === null || s.paused ? undefined : REASON_TEXT[t?.reason ?? '']?.[1]}>
          {s === null ? '–' : s.paused ? 'paused' : t === null ? 'starting' : (REASON_TEXT[t.reason]?.[0] ?? t.reason)}
        </dd>
      </div>
      <div>
        <dt>Teacher</dt>
        <dd data-testid="teacher">{s ? (TEACHER_TEXT[s.teacher] ?? s.teacher) : '–'}</dd>
      </div>
      <div>
        <dt>Pacing</dt>
        <dd data-testid="pacing">{s ? `${s.pacing}, ${s.tickSeconds} s` : '–'}</dd>
      </div>
      {snap.lastError && (
        <div className="last-error">
          <dt>Last error</dt>
          <dd data-testid="last-error">{snap.lastError}</dd>
        </div>
      )}
    </dl>
  );
}
