import type { AccessInfo } from '../api/host';

/** What a page without a token can do on a server that requires tokens (pure: for the notice). */
export function accessProblem(access: AccessInfo, pageToken: string | null, robotId: number | null, robotToken: string | null): string | null {
  if (!access.tokensRequired || pageToken !== null) return null;
  if (robotId !== null && robotToken !== null) return null;
  const start = robotId !== null ? `Robot ${robotId} needs its access token, and this page has none.` : 'This server requires an access token, and this page has none.';
  const create = access.openCreation ? ' You can still create a new robot below: this browser keeps its token.' : '';
  return `${start} Open Babbler from the join link your teacher gave you (it looks like /?robot=3&token=…).${create}`;
}
