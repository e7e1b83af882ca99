/**
 * The server's REST routes, as the page uses them. Every answer is checked before use
 * (a malformed one is an `ApiError`, never a crash further on); every URL is on the page's own
 * origin.
 *
 *   GET/POST /api/robots                 list / create ({name, learner, voice})
 *   GET/DELETE /api/robots/{id}
 *   GET  /api/robots/{id}/brain          the brain file (a download link, not fetched here)
 *   POST /api/robots/import              upload a brain file (application/octet-stream)
 *   GET  /api/robots/{id}/gallery        what each context has learned
 *   GET  /api/robots/{id}/contexts/{cid}/audio.wav
 *   GET  /api/vowels, /api/vowels/pb     vowel targets (shared/vowels.json), Peterson & Barney tokens
 *   GET  /api/catalog                    the names the page offers: learners, teachers, voices, vowels, limits
 *
 * The fields each parser reads are listed in `RESPONSE_FIELDS` by the OpenAPI schema that defines
 * them; openapi.test.ts checks them against shared/openapi.json (generated from the server), so a
 * renamed or removed field fails the tests, not the page.
 *
 * Each call presents the access token that applies (tokens.ts): the robot's own, else the
 * page's, as `Authorization: Bearer`; links get it as `?token=`. A robot token the server refuses
 * (401/403) is forgotten, so the next try goes with the page's token.
 */
import { tokens as pageTokens, type Tokens } from './tokens';

/** The fields each parser below reads, by the name of their schema in the OpenAPI document. */
export const RESPONSE_FIELDS = {
  RobotPublic: ['id', 'name', 'learner', 'voice', 'ticks', 'contexts', 'created_at'],
  Catalog: ['learners', 'teachers', 'voices', 'vowels', 'limits'],
  VowelPublic: ['key', 'ipa', 'keyword', 'core'],
} as const;

export class ApiError extends Error {
  readonly status: number | null;
  constructor(message: string, status: number | null = null) {
    super(message);
    this.name = 'ApiError';
    this.status = status;
  }
}

export interface ApiOptions {
  baseUrl?: string;
  fetch?: typeof fetch;
  timeoutMs?: number;
  /** Default: the page's tokens. */
  tokens?: Tokens;
}

type Obj = Record<string, unknown>;

function isObject(v: unknown): v is Obj {
  return typeof v === 'object' && v !== null && !Array.isArray(v);
}

/** FastAPI's `{"detail": "..."}` or `{"detail": [{"msg": ...}]}`, else the status line. */
function errorText(status: number, statusText: string, body: unknown): string {
  if (isObject(body)) {
    const d = body.detail ?? body.error ?? body.message;
    if (typeof d === 'string') return d;
    if (Array.isArray(d)) {
      const msgs = d.map((x) => (isObject(x) && typeof x.msg === 'string' ? `${Array.isArray(x.loc) ? `${x.loc.join('.')}: ` : ''}${x.msg}` : JSON.stringify(x)));
      if (msgs.length > 0) return msgs.join('; ');
    }
  }
  return `HTTP ${status}${statusText ? ` ${statusText}` : ''}`;
}

async function call(
  path: string,
  init: RequestInit,
  { baseUrl = '', fetch: f = fetch, timeoutMs = 15000, tokens = pageTokens }: ApiOptions,
  robotId: number | null = null,
): Promise<Response> {
  const headers = { ...tokens.headers(robotId), ...(init.headers as Record<string, string> | undefined) };
  const response = await f(`${baseUrl}${path}`, { ...init, headers, signal: AbortSignal.timeout(timeoutMs) });
  if ((response.status === 401 || response.status === 403) && robotId !== null) tokens.forget(robotId);
  if (!response.ok) {
    let body: unknown = null;
    try {
      body = await response.json();
    } catch {
      // not JSON
    }
    throw new ApiError(errorText(response.status, response.statusText, body), response.status);
  }
  return response;
}

async function json(path: string, init: RequestInit, options: ApiOptions, robotId: number | null = null): Promise<unknown> {
  const response = await call(path, { ...init, headers: { Accept: 'application/json', ...(init.headers as Record<string, string>) } }, options, robotId);
  try {
    return await response.json();
  } catch {
    throw new ApiError(`${path}: the answer is not JSON`, response.status);
  }
}

/** A JSON answer of `path` (for the other API modules: host.ts), presenting the page's token. */
export { json as requestJson };

// ------------------------------------------------------------------ robots
export interface Robot {
  id: number;
  name: string;
  learner: string;
  voice: string;
  ticks: number;
  contexts: number;
  createdAt: number | null;
}

/** True for the server's "that name is taken" (or "too many robots") answer. */
export function isConflict(error: unknown): boolean {
  return error instanceof ApiError && error.status === 409;
}

export function parseRobot(v: unknown): Robot {
  const r = isObject(v) && isObject(v.robot) ? v.robot : v;
  if (!isObject(r) || !Number.isInteger(r.id) || typeof r.name !== 'string' || typeof r.learner !== 'string' || typeof r.voice !== 'string') {
    throw new ApiError(`not a robot: ${JSON.stringify(v)?.slice(0, 80)}`);
  }
  const num = (x: unknown) => (typeof x === 'number' && Number.isFinite(x) ? x : 0);
  return {
    id: r.id as number,
    name: r.name,
    learner: r.learner,
    voice: r.voice,
    ticks: num(r.ticks),
    contexts: num(r.contexts),
    createdAt: typeof r.created_at === 'number' ? r.created_at : null,
  };
}

/** A list, bare or wrapped as `{"data": [...]}` or `{"<key>": [...]}`. */
function listOf(v: unknown, key: string): unknown[] {
  if (Array.isArray(v)) return v;
  if (isObject(v) && Array.isArray(v[key])) return v[key] as unknown[];
  if (isObject(v) && Array.isArray(v.data)) return v.data as unknown[];
  throw new ApiError(`expected a list of ${key}, got ${JSON.stringify(v)?.slice(0, 80)}`);
}

/**
 * What the page says when the robot list cannot be had, or null when there is nothing to say: on a
 * classroom server the list is the host's (401/403 without the host token), and a student's page
 * knows its own robot by its token, so that refusal is expected, not an error.
 */
export function robotListError(error: unknown): string | null {
  if (error instanceof ApiError && (error.status === 401 || error.status === 403)) return null;
  return error instanceof Error ? error.message : String(error);
}

export async function listRobots(options: ApiOptions = {}): Promise<Robot[]> {
  return listOf(await json('/api/robots', {}, options), 'robots').map(parseRobot);
}

/** One robot (with its own token, when the page keeps one: a student's view, without the list). */
export async function getRobot(id: number, options: ApiOptions = {}): Promise<Robot> {
  return parseRobot(await json(`/api/robots/${id}`, {}, options, id));
}

/** A robot from an answer that created it, keeping the token it came with (if any). */
function adopt(body: unknown, tokens: Tokens): Robot {
  const robot = parseRobot(body);
  if (isObject(body)) tokens.remember(robot.id, body.token ?? (isObject(body.robot) ? body.robot.token : undefined));
  return robot;
}

/** Create a robot; without a name the server picks a friendly free one (names are unique: 409 when taken). */
export async function createRobot(body: { name?: string; learner?: string; voice?: string }, options: ApiOptions = {}): Promise<Robot> {
  const answer = await json('/api/robots', { method: 'POST', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify(body) }, options);
  return adopt(answer, options.tokens ?? pageTokens);
}

export async function deleteRobot(id: number, options: ApiOptions = {}): Promise<void> {
  await call(`/api/robots/${id}`, { method: 'DELETE' }, options, id);
}

/** Upload a brain file; the server makes a new robot of it (named `name`, else as in the file: 409 when taken). */
export async function importBrain(file: Blob, name: string | null = null, options: ApiOptions = {}): Promise<Robot> {
  const query = name === null ? '' : `?name=${encodeURIComponent(name)}`;
  const answer = await json(`/api/robots/import${query}`, { method: 'POST', headers: { 'Content-Type': 'application/octet-stream' }, body: file }, options);
  return adopt(answer, options.tokens ?? pageTokens);
}

/** The brain file's download link (with `?token=` when there is one). */
export function brainUrl(id: number, tokens: Tokens = pageTokens): string {
  return tokens.link(`/api/robots/${id}/brain`, id);
}

export function historyCsvUrl(id: number, tokens: Tokens = pageTokens): string {
  return tokens.link(`/api/robots/${id}/history.csv`, id);
}

export function contextAudioUrl(robotId: number, contextId: number): string {
  return `/api/robots/${robotId}/contexts/${contextId}/audio.wav`;
}

// ------------------------------------------------------------------ gallery
export interface GalleryItem {
  contextId: number;
  /** What the gallery says about it (the target vowel, its reward tally…), for the label. */
  details: string;
  audioUrl: string;
}

/** "12 rounds of rewards, F1 730 Hz, F2 1090 Hz" from a gallery entry (steps, formants). */
function detailsOf(item: Obj): string {
  const parts: string[] = [];
  if (typeof item.steps === 'number') parts.push(`${item.steps} round${item.steps === 1 ? '' : 's'} of rewards`);
  if (Array.isArray(item.formants)) {
    item.formants.slice(0, 2).forEach((f, i) => {
      if (typeof f === 'number') parts.push(`F${i + 1} ${Math.round(f)} Hz`);
    });
  }
  return parts.join(', ');
}

export function parseGallery(robotId: number, v: unknown): GalleryItem[] {
  return listOf(v, 'contexts').map((item) => {
    if (!isObject(item)) throw new ApiError(`not a gallery item: ${JSON.stringify(item)}`);
    const cid = item.context_id ?? item.id;
    if (!Number.isInteger(cid)) throw new ApiError(`gallery item without a context id: ${JSON.stringify(item).slice(0, 80)}`);
    const url = typeof item.audio_url === 'string' && item.audio_url.startsWith('/') ? item.audio_url : contextAudioUrl(robotId, cid as number);
    return { contextId: cid as number, details: detailsOf(item), audioUrl: url };
  });
}

export async function fetchGallery(robotId: number, options: ApiOptions = {}): Promise<GalleryItem[]> {
  return parseGallery(robotId, await json(`/api/robots/${robotId}/gallery`, {}, options, robotId));
}

/** The bytes of a same-origin audio file of robot `robotId` (for decodeAudioData). */
export async function fetchAudio(url: string, robotId: number | null, options: ApiOptions = {}): Promise<ArrayBuffer> {
  return (await call(url, {}, options, robotId)).arrayBuffer();
}

// ------------------------------------------------------------------ vowels
export interface FormantTarget {
  f1: number;
  f2: number;
}

export interface VowelInfo {
  key: string;
  ipa: string;
  keyword: string;
  /** One of the five vowels the robot learns (Joshi 2003); the others are extras. */
  core: boolean;
  /** F1/F2 targets per voice ("man", "woman", "child"). */
  targets: Record<string, FormantTarget>;
}

export interface VowelTable {
  order: string[];
  /** The core vowels, in order (the five a robot learns). */
  core: string[];
  vowels: Record<string, VowelInfo>;
}

export function parseVowels(v: unknown): VowelTable {
  if (!isObject(v) || !isObject(v.vowels)) throw new ApiError('the vowel table has no "vowels"');
  const order = Array.isArray(v.order) ? v.order.filter((k): k is string => typeof k === 'string') : Object.keys(v.vowels);
  const vowels: Record<string, VowelInfo> = {};
  for (const [key, raw] of Object.entries(v.vowels)) {
    if (!isObject(raw) || !isObject(raw.targets)) throw new ApiError(`vowel ${key} has no targets`);
    const targets: Record<string, FormantTarget> = {};
    for (const [voice, t] of Object.entries(raw.targets)) {
      if (isObject(t) && typeof t.f1 === 'number' && typeof t.f2 === 'number') targets[voice] = { f1: t.f1, f2: t.f2 };
    }
    vowels[key] = {
      key,
      ipa: typeof raw.ipa === 'string' ? raw.ipa : key,
      keyword: typeof raw.keyword === 'string' ? raw.keyword : '',
      core: raw.core === true,
      targets,
    };
  }
  const known = order.filter((k) => k in vowels);
  return { order: known, core: known.filter((k) => vowels[k].core), vowels };
}

export interface PbToken {
  /** "man", "woman" or "child". */
  speaker: string;
  vowel: string;
  ipa: string;
  f1: number;
  f2: number;
}

/** shared/pb_tokens.json: `columns` ["type", "vowel", "ipa", "f1", "f2"], `types` {m: man …}, `tokens` rows. */
export function parsePbTokens(v: unknown): PbToken[] {
  if (!isObject(v) || !Array.isArray(v.columns) || !Array.isArray(v.tokens)) throw new ApiError('the Peterson & Barney table has no columns/tokens');
  const col = (name: string) => {
    const i = (v.columns as unknown[]).indexOf(name);
    if (i < 0) throw new ApiError(`the Peterson & Barney table has no "${name}" column`);
    return i;
  };
  const [type, vowel, ipa, f1, f2] = [col('type'), col('vowel'), col('ipa'), col('f1'), col('f2')];
  const types = isObject(v.types) ? v.types : {};
  const out: PbToken[] = [];
  for (const row of v.tokens) {
    if (!Array.isArray(row)) continue;
    const a = row[f1];
    const b = row[f2];
    if (typeof a !== 'number' || typeof b !== 'number') continue;
    const t = String(row[type]);
    out.push({ speaker: typeof types[t] === 'string' ? (types[t] as string) : t, vowel: String(row[vowel]), ipa: String(row[ipa]), f1: a, f2: b });
  }
  return out;
}

export async function fetchVowels(options: ApiOptions = {}): Promise<VowelTable> {
  return parseVowels(await json('/api/vowels', {}, options));
}

let vowelTableOnce: Promise<VowelTable> | null = null;

/** The page's vowel table, fetched once (shared/vowels.json through GET /api/vowels). */
export function vowelTable(): Promise<VowelTable> {
  vowelTableOnce ??= fetchVowels();
  vowelTableOnce.catch(() => {
    vowelTableOnce = null;
  });
  return vowelTableOnce;
}

/** A target vowel said by the robot's mouth in `voice` (GET /api/vowels/{key}/audio.wav). */
export function targetAudioUrl(vowel: string, voice: string): string {
  return `/api/vowels/${encodeURIComponent(vowel)}/audio.wav?voice=${encodeURIComponent(voice)}`;
}

export async function fetchPbTokens(options: ApiOptions = {}): Promise<PbToken[]> {
  return parsePbTokens(await json('/api/vowels/pb', {}, options));
}

// ------------------------------------------------------------------ catalog
export interface CatalogVowel {
  key: string;
  ipa: string;
  keyword: string;
  core: boolean;
}

/** GET /api/catalog: every list of names the page offers, from the server's registries. */
export interface Catalog {
  /** Learners a robot can be created with, the default first. */
  learners: string[];
  /** Who can teach a live robot ("human" first). */
  teachers: string[];
  voices: string[];
  vowels: CatalogVowel[];
  limits: Record<string, number>;
}

function strings(v: unknown, what: string): string[] {
  if (!Array.isArray(v) || v.length === 0 || !v.every((x) => typeof x === 'string')) {
    throw new ApiError(`the catalog's ${what} is not a list of names`);
  }
  return v as string[];
}

export function parseCatalog(v: unknown): Catalog {
  if (!isObject(v)) throw new ApiError('the catalog is not an object');
  const vowels = Array.isArray(v.vowels) ? v.vowels : [];
  const limits: Record<string, number> = {};
  for (const [key, value] of Object.entries(isObject(v.limits) ? v.limits : {})) {
    if (typeof value === 'number') limits[key] = value;
  }
  return {
    learners: strings(v.learners, 'learners'),
    teachers: strings(v.teachers, 'teachers'),
    voices: strings(v.voices, 'voices'),
    vowels: vowels.filter(isObject).map((x) => ({
      key: String(x.key),
      ipa: typeof x.ipa === 'string' ? x.ipa : String(x.key),
      keyword: typeof x.keyword === 'string' ? x.keyword : '',
      core: x.core === true,
    })),
    limits,
  };
}

export async function fetchCatalog(options: ApiOptions = {}): Promise<Catalog> {
  return parseCatalog(await json('/api/catalog', {}, options));
}
