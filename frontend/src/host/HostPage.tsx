import { useCallback, useEffect, useRef, useState } from 'react';
import { fetchAccess, fetchHostSnapshot, issueToken, joinUrl, type AccessInfo } from '../api/host';
import { deleteRobot } from '../api/rest';
import { tokens } from '../api/tokens';
import { StatusLine } from '../components/StatusLine';
import { TEACHING_PATH } from '../view';
import { mergeSnapshot, type Board } from './board';
import { HostFeed, type FeedStatus } from './feed';
import { HostRobotCard } from './HostRobotCard';
import { ClassSheet } from './ClassSheet';
import { HostTokenForm } from './HostTokenForm';

const FEED_TEXT: Record<FeedStatus['mode'], string> = {
  idle: 'not connected',
  connecting: 'connecting…',
  live: 'live',
  polling: 'polling',
  refused: 'refused',
  stopped: 'stopped',
};

/**
 * The host view (`/?view=host`): every robot of the server as a card, live from `/ws/host`
 * (polling `GET /api/host/robots` while the socket is down), for the teacher's projector.
 */
export function HostPage() {
  const [access, setAccess] = useState<AccessInfo | null>(null);
  const [accessError, setAccessError] = useState<string | null>(null);
  const [token, setToken] = useState<string | null>(tokens.pageToken);
  const [refusal, setRefusal] = useState<string | null>(null);
  const [status, setStatus] = useState<FeedStatus>({ mode: 'idle', detail: '' });
  const [board, setBoard] = useState<Board | null>(null);
  const hidden = useRef(new Set<number>());

  useEffect(() => {
    let live = true;
    let retry: ReturnType<typeof setTimeout> | undefined;
    const load = () =>
      fetchAccess().then(
        (info) => live && (setAccess(info), setAccessError(null)),
        (error: unknown) => {
          if (!live) return;
          setAccessError(error instanceof Error ? error.message : String(error));
          retry = setTimeout(load, 3000);
        },
      );
    void load();
    return () => {
      live = false;
      clearTimeout(retry);
    };
  }, []);

  const needsToken = access !== null && access.tokensRequired && token === null;

  useEffect(() => {
    if (access === null || needsToken || refusal !== null) return;
    const feed = new HostFeed({ token, fetchSnapshot: () => fetchHostSnapshot() });
    const offSnapshot = feed.onSnapshot((snapshot) => setBoard((b) => mergeSnapshot(b, snapshot, hidden.current)));
    const offStatus = feed.onStatus((s) => {
      setStatus(s);
      if (s.mode === 'refused') {
        tokens.clearPageToken();
        setRefusal(`The server refused: ${s.detail}`);
        setBoard(null);
      }
    });
    feed.start();
    return () => {
      offSnapshot();
      offStatus();
      feed.stop();
    };
  }, [access, token, needsToken, refusal]);

  const takeToken = useCallback((typed: string) => {
    if (!tokens.usePageToken(typed)) return false;
    setRefusal(null);
    setToken(tokens.pageToken);
    return true;
  }, []);

  const issue = useCallback(async (robotId: number) => joinUrl(await issueToken(robotId), window.location.origin), []);

  const remove = useCallback(async (robotId: number) => {
    await deleteRobot(robotId);
    hidden.current.add(robotId);
    setBoard((b) => (b === null ? b : { ...b, robots: b.robots.filter((e) => e.robot.id !== robotId) }));
  }, []);

  const asking = needsToken || refusal !== null;
  const explained = status.detail !== '' && status.mode !== 'live';
  const robots = board?.robots ?? [];

  return (
    <>
      <header className="header">
        <h1>Babbler — host view</h1>
        <StatusLine />
        {board !== null && !asking && (
          <p className="status" data-testid="host-counts">
            {robots.length} robot{robots.length === 1 ? '' : 's'} · {board.live} live · {board.connections} connection{board.connections === 1 ? '' : 's'}
          </p>
        )}
        <a className="button-link header-link end" href={TEACHING_PATH} data-testid="teaching-link">
          Teaching page
        </a>
        <p className={`status feed-${status.mode}${explained ? ' feed-explained' : ''}`} role="status" data-testid="host-feed">
          <span className="feed-mode" data-testid="host-feed-mode">
            {FEED_TEXT[status.mode]}
          </span>
          {explained && <> — {status.detail}</>}
        </p>
      </header>
      <main className="main host-main">
        {accessError !== null && access === null && (
          <p className="error" role="alert">
            Cannot reach the server ({accessError}); retrying…
          </p>
        )}
        {asking && <HostTokenForm reason={refusal ?? 'This server requires the host token.'} onToken={takeToken} />}
        {!asking && board === null && access !== null && <p className="hint">Waiting for the first snapshot…</p>}
        {!asking && board !== null && robots.length === 0 && (
          <p className="hint no-print" data-testid="host-empty">
            No robots yet: students create theirs on the teaching page.
          </p>
        )}
        {!asking && access !== null && <ClassSheet />}
        {!asking && robots.length > 0 && (
          <section className="host-grid" aria-label="Robots" data-testid="host-grid">
            {robots.map((entry) => (
              <HostRobotCard key={entry.robot.id} entry={entry} drawCurve onIssue={issue} onDelete={remove} />
            ))}
          </section>
        )}
      </main>
    </>
  );
}
