import { describe, expect, it } from 'vitest';
import { MemoryStore } from '../api/memory-store';
import { LastRobot } from './lastrobot';


describe('LastRobot', () => {
  it('keeps one robot per server, and forgets only that one', () => {
    const store = new MemoryStore();
    const here = new LastRobot(store, '127.0.0.1:8000');
    const there = new LastRobot(store, 'school:8000');
    expect(here.recall()).toBeNull();
    here.remember(7);
    there.remember(3);
    expect(new LastRobot(store, '127.0.0.1:8000').recall()).toBe(7); // a reload reads it back
    here.forget(3);
    expect(here.recall()).toBe(7);
    here.forget(7);
    expect(here.recall()).toBeNull();
    expect(there.recall()).toBe(3);
  });

  it('ignores what is not a robot id, and works without storage', () => {
    const store = new MemoryStore();
    store.setItem('babbler.lastRobot.h', 'abc');
    expect(new LastRobot(store, 'h').recall()).toBeNull();
    const none = new LastRobot(null, 'h');
    none.remember(2);
    expect(none.recall()).toBeNull();
  });
});
