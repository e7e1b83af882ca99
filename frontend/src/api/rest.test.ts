import { readFileSync } from 'node:fs';
import { describe, expect, it } from 'vitest';
import { ApiError, brainUrl, createRobot, deleteRobot, listRobots, parseGallery, parsePbTokens, parseVowels, robotListError } from './rest';
import { fakeFetch } from './fake-fetch';
import { Tokens } from './tokens';

const shared = (name: string) => JSON.parse(readFileSync(new URL(`../../../shared/${name}`, import.meta.url), 'utf8'));

describe('REST client', () => {
  it('keeps quiet when a classroom server reserves the robot list to the host', () => {
    expect(robotListError(new ApiError('this token is not the host token', 403))).toBeNull();
    expect(robotListError(new ApiError('a token is needed', 401))).toBeNull();
    expect(robotListError(new ApiError('HTTP 500 Internal Server Error', 500))).toBe('HTTP 500 Internal Server Error');
    expect(robotListError(new TypeError('Failed to fetch'))).toBe('Failed to fetch');
  });

  it('creates a robot with a JSON POST and reads it back', async () => {
    const f = fakeFetch(201, { id: 3, name: 'Ada', learner: 'dudc', voice: 'child', ticks: 0, contexts: 0, created_at: 1.5, config: {} });
    const robot = await createRobot({ name: 'Ada', learner: 'dudc', voice: 'child' }, { fetch: f.fetch });
    expect(robot).toEqual({ id: 3, name: 'Ada', learner: 'dudc', voice: 'child', ticks: 0, contexts: 0, createdAt: 1.5 });
    expect(f.calls[0].url).toBe('/api/robots');
    expect(f.calls[0].init.method).toBe('POST');
    expect(JSON.parse(f.calls[0].init.body as string)).toEqual({ name: 'Ada', learner: 'dudc', voice: 'child' });
  });

  it('presents tokens: the robot’s own (kept from its creation), else the page’s', async () => {
    const store = new Map<string, string>();
    const local = { getItem: (k: string) => store.get(k) ?? null, setItem: (k: string, v: string) => void store.set(k, v), removeItem: (k: string) => void store.delete(k) };
    const tokens = new Tokens({ href: 'http://school:8000/?token=host', replaceUrl: () => {}, session: null, local });
    const f = fakeFetch(201, { id: 3, name: 'Ada', learner: 'dudc', voice: 'child', token: 'robot-3' });
    await createRobot({ name: 'Ada', learner: 'dudc', voice: 'child' }, { fetch: f.fetch, tokens });
    expect((f.calls[0].init.headers as Record<string, string>).Authorization).toBe('Bearer host');
    expect(tokens.tokenFor(3)).toBe('robot-3');
    const g = fakeFetch(200, {});
    await deleteRobot(3, { fetch: g.fetch, tokens });
    expect((g.calls[0].init.headers as Record<string, string>).Authorization).toBe('Bearer robot-3');
    expect(brainUrl(3, tokens)).toBe('/api/robots/3/brain?token=robot-3');
    // refused: forgotten, the page's token is next
    const h = fakeFetch(403, { detail: 'this token does not open robot 3' });
    await expect(deleteRobot(3, { fetch: h.fetch, tokens })).rejects.toThrow('this token does not open robot 3');
    expect(tokens.tokenFor(3)).toBe('host');
  });

  it('shows the server’s reason when it refuses', async () => {
    const f = fakeFetch(422, { detail: [{ loc: ['body', 'learner'], msg: "unknown learner 'x'" }] });
    await expect(createRobot({ name: 'A', learner: 'x', voice: 'man' }, { fetch: f.fetch })).rejects.toThrow("body.learner: unknown learner 'x'");
    const g = fakeFetch(404, { detail: 'no robot 9' });
    await expect(listRobots({ fetch: g.fetch })).rejects.toMatchObject({ name: 'ApiError', status: 404, message: 'no robot 9' });
  });

  it('reads a robot list bare or wrapped, and refuses nonsense', async () => {
    const robot = { id: 1, name: 'A', learner: 'default', voice: 'man' };
    expect(await listRobots({ fetch: fakeFetch(200, [robot]).fetch })).toHaveLength(1);
    expect(await listRobots({ fetch: fakeFetch(200, { robots: [robot] }).fetch })).toHaveLength(1);
    expect(await listRobots({ fetch: fakeFetch(200, { data: [robot, robot], count: 2 }).fetch })).toHaveLength(2);
    await expect(listRobots({ fetch: fakeFetch(200, [{ id: 'x' }]).fetch })).rejects.toBeInstanceOf(ApiError);
  });

  it('reads the gallery with an audio URL per context', () => {
    const g = parseGallery(4, {
      robot_id: 4,
      live: true,
      contexts: [
        { context_id: 2, steps: 3, action: [0.5], hl: {}, formants: [730.4, 1090, 2440], audio_url: '/api/robots/4/contexts/2/audio.wav' },
        { context_id: 5 },
      ],
    });
    expect(g).toEqual([
      { contextId: 2, details: '3 rounds of rewards, F1 730 Hz, F2 1090 Hz', audioUrl: '/api/robots/4/contexts/2/audio.wav' },
      { contextId: 5, details: '', audioUrl: '/api/robots/4/contexts/5/audio.wav' },
    ]);
  });

  it('reads the shared vowel table and the Peterson & Barney tokens', () => {
    const vowels = parseVowels(shared('vowels.json'));
    expect(vowels.order).toEqual(['a', 'e', 'i', 'ae', 'u', 'iy', 'uw']);
    expect(vowels.vowels.a.targets.man).toEqual({ f1: 730, f2: 1090 });
    const tokens = parsePbTokens(shared('pb_tokens.json'));
    expect(tokens.length).toBeGreaterThan(100);
    expect(tokens[0]).toEqual({ speaker: 'man', vowel: 'iy', ipa: 'i', f1: 240, f2: 2280 });
    expect(new Set(tokens.map((t) => t.speaker))).toEqual(new Set(['man', 'woman', 'child']));
  });
});
