/**
 * The page's REST parsers against shared/openapi.json (generated from the server's routes and models,
 * checked there by tests/backend/server/test_catalog.py). A field the page reads that the server
 * renamed or dropped, or a catalog field the page does not read, fails here.
 */
import { readFileSync } from 'node:fs';
import { describe, expect, it } from 'vitest';
import { RESPONSE_FIELDS, parseCatalog } from './rest';

type JsonObject = Record<string, unknown>;

const openapi = JSON.parse(readFileSync(new URL('../../../shared/openapi.json', import.meta.url), 'utf8')) as JsonObject;
const schemas = (openapi.components as JsonObject).schemas as Record<string, JsonObject>;
const paths = openapi.paths as Record<string, JsonObject>;

function responseSchema(path: string): string {
  const get = paths[path]?.get as JsonObject | undefined;
  const ok = ((get?.responses as JsonObject)?.['200'] as JsonObject)?.content as JsonObject;
  const ref = ((ok?.['application/json'] as JsonObject)?.schema as JsonObject)?.$ref;
  return typeof ref === 'string' ? ref.split('/').pop() ?? '' : '';
}

describe('REST shapes against the OpenAPI document', () => {
  for (const [name, fields] of Object.entries(RESPONSE_FIELDS)) {
    it(`${name}: every field the page reads is in the schema`, () => {
      const schema = schemas[name];
      expect(schema, `components.schemas.${name}`).toBeDefined();
      expect(Object.keys(schema.properties as JsonObject)).toEqual(expect.arrayContaining([...fields]));
    });
  }

  it('the catalog: the page reads every field the server sends', () => {
    for (const name of ['Catalog', 'VowelPublic'] as const) {
      expect([...RESPONSE_FIELDS[name]].sort()).toEqual(Object.keys(schemas[name].properties as JsonObject).sort());
    }
  });

  it('the routes the page calls answer with these schemas', () => {
    expect(responseSchema('/api/catalog')).toBe('Catalog');
    expect(responseSchema('/api/robots/{robot_id}')).toBe('RobotPublic');
  });
});

describe('parseCatalog', () => {
  it('keeps the lists in the server order', () => {
    const catalog = parseCatalog({
      learners: ['default', 'dudc'], teachers: ['human', 'stage2'], voices: ['man', 'child'],
      vowels: [{ key: 'a', ipa: 'ɑ', keyword: 'car', core: true }], limits: { max_robots: 5, junk: 'x' },
    });
    expect(catalog.learners).toEqual(['default', 'dudc']);
    expect(catalog.voices).toEqual(['man', 'child']);
    expect(catalog.vowels).toEqual([{ key: 'a', ipa: 'ɑ', keyword: 'car', core: true }]);
    expect(catalog.limits).toEqual({ max_robots: 5 });
  });

  it('refuses a catalog without names', () => {
    expect(() => parseCatalog({ learners: [], teachers: ['human'], voices: ['man'] })).toThrow(/learners/);
    expect(() => parseCatalog(null)).toThrow(/not an object/);
  });
});
