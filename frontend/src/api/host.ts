/**
 * The host's REST routes (the host token, or none on a loopback server), and the public
 * `GET /api/access`:
 *
 *   GET  /api/access                what this server requires (tokens, creation)
 *   GET  /api/host/robots           every robot with its curve (a `HostSnapshot`)
 *   POST /api/robots/{id}/token     a new token and join link for a robot (its old token stops working)
 *   POST /api/robots/class          a class in one step: named robots, each with its token and join link
 *
 * Answers are checked before use: the snapshot against the protocol's description (the same
 * one the host socket's messages are checked against), the others field by field.
 */
import { ApiError, parseRobot, requestJson, type ApiOptions, type Robot } from './rest';
import { HOST_SNAPSHOT, type HostSnapshot } from '../protocol/messages';
import { validateModel, ProtocolError } from '../protocol/validate';

export interface AccessInfo {
  tokensRequired: boolean;
  openCreation: boolean;
}

export interface IssuedToken {
  robotId: number;
  token: string;
  /** `/?robot=ID&token=…`: the page's own origin goes in front of it. */
  joinPath: string;
}

function isObject(v: unknown): v is Record<string, unknown> {
  return typeof v === 'object' && v !== null && !Array.isArray(v);
}

export function parseAccess(v: unknown): AccessInfo {
  if (!isObject(v) || typeof v.tokens_required !== 'boolean' || typeof v.open_creation !== 'boolean') {
    throw new ApiError(`not an access answer: ${JSON.stringify(v)?.slice(0, 80)}`);
  }
  return { tokensRequired: v.tokens_required, openCreation: v.open_creation };
}

/** A snapshot (REST answer or socket message), validated; throws `ProtocolError` naming the bad field. */
export function parseHostSnapshot(v: unknown): HostSnapshot {
  if (isObject(v) && v.type !== undefined && v.type !== HOST_SNAPSHOT.tag) {
    throw new ProtocolError('unknown_type', `expected a "host" snapshot, got type ${JSON.stringify(v.type)}`);
  }
  return { type: HOST_SNAPSHOT.tag, ...validateModel(HOST_SNAPSHOT, v, HOST_SNAPSHOT.tag) } as HostSnapshot;
}

export function parseIssuedToken(v: unknown): IssuedToken {
  if (!isObject(v) || !Number.isInteger(v.robot_id) || typeof v.token !== 'string' || v.token === '' || typeof v.join_path !== 'string' || !v.join_path.startsWith('/')) {
    throw new ApiError(`not a new token: ${JSON.stringify(v)?.slice(0, 80)}`);
  }
  return { robotId: v.robot_id as number, token: v.token, joinPath: v.join_path };
}

export async function fetchAccess(options: ApiOptions = {}): Promise<AccessInfo> {
  return parseAccess(await requestJson('/api/access', {}, options));
}

export async function fetchHostSnapshot(options: ApiOptions = {}): Promise<HostSnapshot> {
  const answer = await requestJson('/api/host/robots', {}, options);
  try {
    return parseHostSnapshot(answer);
  } catch (error) {
    throw new ApiError(`the host view's answer is malformed: ${error instanceof Error ? error.message : String(error)}`);
  }
}

/**
 * A new token for robot `robotId`, presented with the page's (host) token: never the robot's own
 * kept token, which cannot issue one.
 */
export async function issueToken(robotId: number, options: ApiOptions = {}): Promise<IssuedToken> {
  return parseIssuedToken(await requestJson(`/api/robots/${robotId}/token`, { method: 'POST' }, options));
}

/** The full join link on this page's origin. */
export function joinUrl(issued: IssuedToken, origin: string): string {
  return `${origin.replace(/\/$/, '')}${issued.joinPath}`;
}

/** A robot of a new class, with its join link (given once). */
export interface ClassRobot {
  robot: Robot;
  issued: IssuedToken;
}

export function parseClass(v: unknown): ClassRobot[] {
  if (!isObject(v) || !Array.isArray(v.robots)) throw new ApiError(`not a class: ${JSON.stringify(v)?.slice(0, 80)}`);
  return v.robots.map((r) => {
    const robot = parseRobot(r);
    return { robot, issued: parseIssuedToken({ ...(isObject(r) ? r : {}), robot_id: robot.id }) };
  });
}

/** Create a class (host token): robots named `names`, then friendly names up to `count`. */
export async function createClass(body: { names: string[]; count: number; voice: string }, options: ApiOptions = {}): Promise<ClassRobot[]> {
  const answer = await requestJson('/api/robots/class', { method: 'POST', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify(body) }, options);
  return parseClass(answer);
}
