import { describe, expect, it } from 'vitest';
import { HOST_VIEW_PATH, pageView } from './view';

describe('pageView', () => {
  it('is the host view only for ?view=host', () => {
    expect(pageView('?view=host')).toBe('host');
    expect(pageView('?probe&view=host')).toBe('host');
    expect(pageView(new URL(HOST_VIEW_PATH, 'http://x').search)).toBe('host');
    expect(pageView('')).toBe('teaching');
    expect(pageView('?robot=3&token=t')).toBe('teaching');
    expect(pageView('?view=hostile')).toBe('teaching');
  });
});
