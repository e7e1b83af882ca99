import { useEffect, useState } from 'react';
import { fetchAccess, type AccessInfo } from '../api/host';
import { tokens } from '../api/tokens';
import { robotFromUrl } from '../diagnostics';
import { accessProblem, offersHostView } from '../teaching/access';
import { HOST_VIEW_PATH } from '../view';

/** The server's access mode (`GET /api/access`), null until it answers. */
export function useAccess(): AccessInfo | null {
  const [access, setAccess] = useState<AccessInfo | null>(null);
  useEffect(() => {
    let live = true;
    fetchAccess().then(
      (info) => live && setAccess(info),
      () => {}, // the status line says when the server is unreachable
    );
    return () => {
      live = false;
    };
  }, []);
  return access;
}

/** On a server that requires tokens, says so plainly when this page came without one. */
export function AccessNotice({ access }: { access: AccessInfo | null }) {
  if (access === null) return null;
  const robotId = robotFromUrl();
  const problem = accessProblem(access, tokens.pageToken, robotId, robotId === null ? null : tokens.tokenFor(robotId));
  if (problem === null) return null;
  return (
    <p className="card access-notice error" role="alert" data-testid="access-notice">
      {problem}
    </p>
  );
}

/** The header's link to the host page, for the host only (`offersHostView`). */
export function HostViewLink({ access, robotId }: { access: AccessInfo | null; robotId: number | null }) {
  if (!offersHostView(access, tokens.pageToken, robotId === null ? null : tokens.ownToken(robotId))) return null;
  return (
    <a className="button-link header-link" href={HOST_VIEW_PATH} data-testid="host-view-link">
      Host view
    </a>
  );
}
