/**
 * Validation of JSON messages against their descriptions (messages.ts).
 *
 * Incoming (server → page): `parseServerMessage` checks a text frame and returns a typed
 * message with every default filled in, or throws a `ProtocolError` that names the problem
 * (not JSON, no `type`, an unknown `type`, a missing or mistyped field, by its path). Unknown
 * extra properties are dropped, not refused: a newer server may add fields, and the page keeps
 * working with the ones it knows (the schema test catches the drift in development).
 *
 * Outgoing (page → server): `checkClientMessage` refuses a message the server would refuse
 * (out-of-range tick length, unknown vowel…), so a bug shows up here, with its cause, and not
 * as an `error` frame later.
 */
import {
  CLIENT_MESSAGE_BY_TAG,
  DEFS,
  MESSAGES,
  SERVER_MESSAGE_BY_TAG,
  type ClientMessage,
  type Field,
  type ModelDescription,
  type ServerMessage,
} from './messages';

export type ProtocolErrorCode = 'bad_json' | 'bad_message' | 'unknown_type';

export class ProtocolError extends Error {
  readonly code: ProtocolErrorCode;
  constructor(code: ProtocolErrorCode, message: string) {
    super(message);
    this.name = 'ProtocolError';
    this.code = code;
  }
}

function isPlainObject(value: unknown): value is Record<string, unknown> {
  return typeof value === 'object' && value !== null && !Array.isArray(value);
}

function fail(path: string, problem: string): never {
  throw new ProtocolError('bad_message', `${path}: ${problem}`);
}

function show(value: unknown): string {
  const text = JSON.stringify(value);
  return text === undefined ? String(value) : text.length > 60 ? `${text.slice(0, 57)}...` : text;
}

function checkBounds(field: { minimum?: number; maximum?: number }, value: number, path: string): void {
  if (field.minimum !== undefined && value < field.minimum) fail(path, `${value} is below the minimum ${field.minimum}`);
  if (field.maximum !== undefined && value > field.maximum) fail(path, `${value} is above the maximum ${field.maximum}`);
}

/** The validated value of one field (a fresh copy for arrays and objects). */
export function validateField(field: Field, value: unknown, path: string): unknown {
  if (value === null) {
    if (field.nullable === true) return null;
    fail(path, 'must not be null');
  }
  switch (field.kind) {
    case 'integer':
      if (typeof value !== 'number' || !Number.isInteger(value)) fail(path, `expected an integer, got ${show(value)}`);
      checkBounds(field, value, path);
      return value;
    case 'number':
      if (typeof value !== 'number' || !Number.isFinite(value)) fail(path, `expected a number, got ${show(value)}`);
      checkBounds(field, value, path);
      return value;
    case 'string':
      if (typeof value !== 'string') fail(path, `expected a string, got ${show(value)}`);
      if (field.maxLength !== undefined && value.length > field.maxLength) fail(path, `longer than ${field.maxLength} characters`);
      return value;
    case 'boolean':
      if (typeof value !== 'boolean') fail(path, `expected true or false, got ${show(value)}`);
      return value;
    case 'enum':
      if (typeof value !== 'string' || !field.values.includes(value)) {
        fail(path, `expected one of ${field.values.map((v) => JSON.stringify(v)).join(', ')}, got ${show(value)}`);
      }
      return value;
    case 'array': {
      if (!Array.isArray(value)) fail(path, `expected an array, got ${show(value)}`);
      if (field.minItems !== undefined && value.length < field.minItems) fail(path, `needs at least ${field.minItems} items`);
      if (field.maxItems !== undefined && value.length > field.maxItems) fail(path, `allows at most ${field.maxItems} items`);
      return value.map((item, i) => validateField(field.items, item, `${path}[${i}]`));
    }
    case 'map': {
      if (!isPlainObject(value)) fail(path, `expected an object, got ${show(value)}`);
      const out: Record<string, unknown> = {};
      for (const [key, item] of Object.entries(value)) out[key] = validateField(field.values, item, `${path}.${key}`);
      return out;
    }
    case 'ref': {
      const model = (DEFS as Record<string, ModelDescription>)[field.ref];
      if (model === undefined) fail(path, `described by an unknown model ${show(field.ref)}`);
      return validateModel(model, value, path);
    }
  }
}

/**
 * Check an object against a model: required properties present, each property valid;
 * absent optional properties get their default, unknown properties are dropped.
 */
export function validateModel(model: ModelDescription, value: unknown, path: string): Record<string, unknown> {
  if (!isPlainObject(value)) fail(path, `expected an object, got ${show(value)}`);
  const out: Record<string, unknown> = {};
  for (const [name, field] of Object.entries(model.properties)) {
    const at = `${path}.${name}`;
    if (!Object.hasOwn(value, name) || value[name] === undefined) {
      if (model.required.includes(name)) fail(at, 'is missing');
      out[name] = structuredClone(field.default ?? null);
      continue;
    }
    out[name] = validateField(field, value[name], at);
  }
  return out;
}

/**
 * Parse and validate one text frame from the server.
 *
 * @throws ProtocolError: `bad_json` (not JSON, or not an object with a string `type`),
 *   `unknown_type` (a `type` this page does not know), `bad_message` (a field is wrong).
 */
export function parseServerMessage(text: string): ServerMessage {
  let data: unknown;
  try {
    data = JSON.parse(text);
  } catch {
    throw new ProtocolError('bad_json', `not JSON: ${show(text)}`);
  }
  if (!isPlainObject(data) || typeof data.type !== 'string') {
    throw new ProtocolError('bad_json', `a message must be an object with a string "type", got ${show(data)}`);
  }
  const name = (SERVER_MESSAGE_BY_TAG as Record<string, keyof typeof MESSAGES | undefined>)[data.type];
  if (name === undefined) throw new ProtocolError('unknown_type', `unknown message type ${show(data.type)}`);
  const body = validateModel(MESSAGES[name], data, data.type);
  return { type: data.type, ...body } as ServerMessage;
}

/**
 * Check a message before it is sent.
 *
 * @throws ProtocolError (`bad_message`) naming the field the server would refuse.
 */
export function checkClientMessage(message: ClientMessage): void {
  const name = (CLIENT_MESSAGE_BY_TAG as Record<string, keyof typeof MESSAGES | undefined>)[message.type];
  if (name === undefined) throw new ProtocolError('unknown_type', `unknown message type ${show(message.type)}`);
  const model = MESSAGES[name];
  for (const key of Object.keys(message)) {
    if (key !== 'type' && !Object.hasOwn(model.properties, key)) fail(`${message.type}.${key}`, 'is not a field of this message');
  }
  validateModel(model, message, message.type);
}
