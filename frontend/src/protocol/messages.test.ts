/**
 * The TypeScript side of the protocol against shared/protocol.schema.json (generated from the
 * server's pydantic models). Any drift — a field added, removed, renamed, made required or
 * nullable, an enum value or a bound changed, a message added — fails here.
 */
import { readFileSync } from 'node:fs';
import { describe, expect, it } from 'vitest';
import { AUDIO_KINDS, AUDIO_MAGIC, HEADER_BYTES } from './frames';
import {
  CLIENT_MESSAGE_BY_TAG,
  DEFS,
  HOST_SNAPSHOT,
  MESSAGES,
  PROTOCOL_VERSION,
  SERVER_MESSAGE_BY_TAG,
  type ClientMessage,
  type Field,
  type HostSnapshot,
  type Label,
  type MessageName,
  type ModelDescription,
  type RewardAck,
  type RewardMessage,
  type RewardRecord,
  type ServerMessage,
  type TickState,
} from './messages';

type JsonObject = Record<string, unknown>;

const schema = JSON.parse(readFileSync(new URL('../../../shared/protocol.schema.json', import.meta.url), 'utf8')) as JsonObject;
const defs = schema.$defs as Record<string, JsonObject>;

/** A field as both sides can describe it, minus the default (compared on its own). */
interface Shape {
  kind: string;
  nullable: boolean;
  values?: readonly unknown[];
  items?: Shape;
  ref?: string;
  bounds: Record<string, number>;
}

const BOUND_KEYS = ['minimum', 'maximum', 'maxLength', 'minItems', 'maxItems'] as const;

function bounds(source: Record<string, unknown>): Record<string, number> {
  const out: Record<string, number> = {};
  for (const key of BOUND_KEYS) if (typeof source[key] === 'number') out[key] = source[key];
  return out;
}

function shapeOfSchema(prop: JsonObject, nullable = false): Shape {
  if (Array.isArray(prop.anyOf)) {
    const options = prop.anyOf as JsonObject[];
    const others = options.filter((o) => o.type !== 'null');
    expect(others, `anyOf with one non-null alternative: ${JSON.stringify(prop)}`).toHaveLength(1);
    return shapeOfSchema(others[0], others.length < options.length);
  }
  if (typeof prop.$ref === 'string') return { kind: 'ref', ref: prop.$ref.replace('#/$defs/', ''), nullable, bounds: {} };
  if (Array.isArray(prop.enum)) return { kind: 'enum', values: prop.enum, nullable, bounds: {} };
  if (prop.type === 'array') return { kind: 'array', items: shapeOfSchema(prop.items as JsonObject), nullable, bounds: bounds(prop) };
  if (prop.type === 'object') {
    return { kind: 'map', items: shapeOfSchema(prop.additionalProperties as JsonObject), nullable, bounds: {} };
  }
  expect(['integer', 'number', 'string', 'boolean'], `a scalar type: ${JSON.stringify(prop)}`).toContain(prop.type);
  return { kind: prop.type as string, nullable, bounds: bounds(prop) };
}

function shapeOfField(field: Field): Shape {
  const nullable = field.nullable === true;
  switch (field.kind) {
    case 'ref':
      return { kind: 'ref', ref: field.ref, nullable, bounds: {} };
    case 'enum':
      return { kind: 'enum', values: field.values, nullable, bounds: {} };
    case 'array':
      return { kind: 'array', items: shapeOfField(field.items), nullable, bounds: bounds(field as unknown as JsonObject) };
    case 'map':
      return { kind: 'map', items: shapeOfField(field.values), nullable, bounds: {} };
    default:
      return { kind: field.kind, nullable, bounds: bounds(field as unknown as JsonObject) };
  }
}

/** The default a property has in the schema, if any (anyOf wrappers carry it outside). */
function schemaDefault(prop: JsonObject): { has: boolean; value?: unknown } {
  return Object.hasOwn(prop, 'default') ? { has: true, value: prop.default } : { has: false };
}

/** The host view's models are the REST answer's (open pydantic models); the socket's are closed. */
const OPEN_MODELS = new Set(['HostSnapshot', 'HostRobot', 'CurvePoint']);

function compareModel(name: string, model: ModelDescription, tag: string | null): void {
  const def = defs[name];
  expect(def, `schema has $defs.${name}`).toBeDefined();
  const props = def.properties as Record<string, JsonObject>;
  const schemaNames = Object.keys(props).filter((p) => tag === null || p !== 'type');
  expect(Object.keys(model.properties).sort(), `${name}: property names`).toEqual(schemaNames.sort());
  expect([...model.required].sort(), `${name}: required`).toEqual(((def.required as string[] | undefined) ?? []).slice().sort());
  if (!OPEN_MODELS.has(name)) expect(def.additionalProperties, `${name}: closed model`).toBe(false);
  if (tag !== null) {
    expect(props.type.const, `${name}: type tag`).toBe(tag);
    expect(def.required ?? [], `${name}: type is not required`).not.toContain('type');
  }
  for (const [prop, field] of Object.entries(model.properties)) {
    const sp = props[prop];
    expect(shapeOfField(field), `${name}.${prop}`).toEqual(shapeOfSchema(sp));
    const d = schemaDefault(sp);
    if (d.has) expect(field.default, `${name}.${prop}: default`).toEqual(d.value);
    else if (!model.required.includes(prop)) {
      // pydantic's default_factory leaves no default in the schema: this side must have one.
      expect(field.default, `${name}.${prop}: a local default for an optional field`).not.toBeUndefined();
    } else expect(field.default, `${name}.${prop}: a required field has no default`).toBeUndefined();
  }
}

describe('protocol descriptions match shared/protocol.schema.json', () => {
  it('has the same protocol version', () => {
    expect(PROTOCOL_VERSION).toBe(schema.version);
  });

  it.each(Object.keys(MESSAGES) as MessageName[])('%s: fields, required, enums, defaults and bounds', (name) => {
    compareModel(name, MESSAGES[name], MESSAGES[name].tag);
  });

  it.each(Object.keys(DEFS) as (keyof typeof DEFS)[])('nested model %s', (name) => {
    compareModel(name, DEFS[name], null);
  });

  it('HostSnapshot (the host socket /ws/host): fields, required, defaults', () => {
    expect(schema.host_message).toEqual({ $ref: '#/$defs/HostSnapshot' });
    compareModel('HostSnapshot', HOST_SNAPSHOT, HOST_SNAPSHOT.tag);
  });

  it('knows every client and server message, by type', () => {
    const mapping = (key: string) => {
      const m = (schema[key] as { discriminator: { mapping: Record<string, string> } }).discriminator.mapping;
      return Object.fromEntries(Object.entries(m).map(([tag, ref]) => [tag, ref.replace('#/$defs/', '')]));
    };
    expect(CLIENT_MESSAGE_BY_TAG).toEqual(mapping('client_message'));
    expect(SERVER_MESSAGE_BY_TAG).toEqual(mapping('server_message'));
    const nested = new Set(Object.keys(DEFS));
    const described = new Set([...Object.keys(MESSAGES), ...nested, 'HostSnapshot']);
    expect([...described].sort()).toEqual(Object.keys(defs).sort());
  });

  it('has the same binary audio header', () => {
    const header = schema.binary_audio_header as JsonObject;
    expect(header.magic).toBe(AUDIO_MAGIC);
    expect(header.bytes).toBe(HEADER_BYTES);
    expect(header.layout).toBe('<4sIII');
    expect(header.kinds).toEqual(AUDIO_KINDS);
  });
});

describe('the comparison itself', () => {
  it('notices a changed enum, a lost field and a nullability change', () => {
    const changed = structuredClone(MESSAGES.RewardAck) as unknown as { properties: Record<string, Field>; required: string[] };
    (changed.properties.status as unknown as { values: string[] }).values = ['applied', 'late'];
    expect(() => compareModel('RewardAck', changed as unknown as ModelDescription, 'ack')).toThrow();
    const lost = structuredClone(MESSAGES.Welcome) as unknown as { properties: Record<string, Field>; required: string[] };
    delete lost.properties.voice;
    expect(() => compareModel('Welcome', lost as unknown as ModelDescription, 'welcome')).toThrow();
    const nullable = structuredClone(MESSAGES.TickState) as unknown as { properties: Record<string, Field>; required: string[] };
    nullable.properties.tick = { kind: 'integer', nullable: true };
    expect(() => compareModel('TickState', nullable as unknown as ModelDescription, 'state')).toThrow();
  });
});

// ---------------------------------------------------------------- the inferred types (checked by tsc)
type Equal<A, B> = (<T>() => T extends A ? 1 : 2) extends <T>() => T extends B ? 1 : 2 ? true : false;
const ackType: Equal<
  RewardAck,
  {
    type: 'ack';
    utterance_id: number;
    label: 'good' | 'none' | 'bad';
    status: 'applied' | 'late' | 'duplicate' | 'unknown';
    request_id: number | null;
    context_id: number | null;
  }
> = true;
const rewardType: Equal<
  RewardMessage,
  { type: 'reward'; utterance_id: number; label: 'good' | 'none' | 'bad'; request_id?: number | null }
> = true;
const stateFields: Equal<TickState['rewards'], { utterance_id: number; label: Label; status: RewardRecord['status'] }[]> = true;
const stateFormants: Equal<TickState['formants'], (number | null)[] | null> = true;
const stateHl: Equal<TickState['hl'], Record<string, number> | null> = true;
const serverTypes: Equal<ServerMessage['type'], 'welcome' | 'state' | 'ack' | 'undo_ack' | 'error' | 'status'> = true;
const clientTypes: Equal<ClientMessage['type'], 'hello' | 'reward' | 'undo' | 'control' | 'teacher' | 'pacing'> = true;
const hostCurve: Equal<HostSnapshot['data'][number]['curve'], { tick: number; balance: number; distance: number | null }[]> = true;
const hostTeacher: Equal<HostSnapshot['data'][number]['teacher'], 'human' | 'stage2' | 'listening' | null> = true;

describe('inferred types', () => {
  it('were checked by the compiler', () => {
    expect([ackType, rewardType, stateFields, stateFormants, stateHl, serverTypes, clientTypes, hostCurve, hostTeacher]).toEqual(Array(9).fill(true));
  });
});
