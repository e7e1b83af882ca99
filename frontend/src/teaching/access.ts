import type { AccessInfo } from '../api/host';

/** What a page without a token can do on a server that requires tokens (pure: for the notice). */
export function accessProblem(access: AccessInfo, pageToken: string | null, robotId: number | null, robotToken: string | null): string | null {
  if (!access.tokensRequired || pageToken !== null) return null;
  if (robotId !== null && robotToken !== null) return null;
  const start = robotId !== null ? `Robot ${robotId} needs its access token, and this page has none.` : 'This server requires an access token, and this page has none.';
  const create = access.openCreation ? ' You can still create a new robot below: this browser keeps its token.' : '';
  return `${start} Open Babbler from the join link your teacher gave you (it looks like /?robot=3&token=…).${create}`;
}

/**
 * Whether the teaching page offers its "Host view" link: where tokens are optional (whoever runs
 * the server is its host), or to a page that came with a token that is not a robot's own (the
 * host's). A student — a join link's token is their robot's own, and after a browser restart the
 * page has no token at all — is not shown it. Unknown until the server says its access mode.
 */
export function offersHostView(access: AccessInfo | null, pageToken: string | null, robotToken: string | null): boolean {
  if (access === null) return false;
  if (!access.tokensRequired) return true;
  return pageToken !== null && pageToken !== robotToken;
}
