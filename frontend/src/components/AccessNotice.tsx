import { useEffect, useState } from 'react';
import { fetchAccess, type AccessInfo } from '../api/host';
import { tokens } from '../api/tokens';
import { robotFromUrl } from '../diagnostics';
import { accessProblem } from '../teaching/access';

/** On a server that requires tokens, says so plainly when this page came without one. */
export function AccessNotice() {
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
