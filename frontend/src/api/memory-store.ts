import type { TokenStore } from './tokens';

/** A `TokenStore` in memory (the unit tests' localStorage / sessionStorage). */
export class MemoryStore implements TokenStore {
  data = new Map<string, string>();
  getItem(key: string): string | null {
    return this.data.get(key) ?? null;
  }
  setItem(key: string, value: string): void {
    this.data.set(key, value);
  }
  removeItem(key: string): void {
    this.data.delete(key);
  }
}
