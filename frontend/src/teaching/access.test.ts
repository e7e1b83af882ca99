import { describe, expect, it } from 'vitest';
import { accessProblem, offersHostView } from './access';

const strict = { tokensRequired: true, openCreation: true };

describe('accessProblem', () => {
  it('says nothing where tokens are optional, or when the page has one', () => {
    expect(accessProblem({ tokensRequired: false, openCreation: true }, null, 3, null)).toBeNull();
    expect(accessProblem(strict, 'join-token', 3, 'join-token')).toBeNull();
    expect(accessProblem(strict, null, 3, 'kept-robot-token')).toBeNull(); // a robot made in this browser
  });

  it('names the robot that needs its token, and what the student can still do', () => {
    expect(accessProblem(strict, null, 3, null)).toBe(
      'Robot 3 needs its access token, and this page has none. Open Babbler from the join link your teacher gave you ' +
        '(it looks like /?robot=3&token=…). You can still create a new robot below: this browser keeps its token.',
    );
    expect(accessProblem({ tokensRequired: true, openCreation: false }, null, null, null)).toBe(
      'This server requires an access token, and this page has none. Open Babbler from the join link your teacher gave you (it looks like /?robot=3&token=…).',
    );
  });
});

describe('offersHostView', () => {
  it('offers the host view where tokens are optional, and to a page with a token that opens no robot of its own', () => {
    expect(offersHostView({ tokensRequired: false, openCreation: true }, null, null)).toBe(true);
    expect(offersHostView(strict, 'host-token', null)).toBe(true);
    expect(offersHostView(strict, 'host-token', 'another-robot-token')).toBe(true);
  });

  it('hides it from a student (a join link, a reload, a browser restart) and until the access mode is known', () => {
    expect(offersHostView(strict, 'join-token', 'join-token')).toBe(false); // the join link and its reloads
    expect(offersHostView(strict, null, 'join-token')).toBe(false); // after a browser restart
    expect(offersHostView(strict, null, null)).toBe(false);
    expect(offersHostView(null, 'host-token', null)).toBe(false);
  });
});
