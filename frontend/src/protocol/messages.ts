/**
 * The WebSocket protocol (version 1) as data: one `as const` description per JSON message,
 * from which the TypeScript types below are inferred and against which incoming messages are
 * validated (validate.ts).
 *
 * The server's pydantic models (backend/babbler/server/protocol.py) are the source of truth;
 * shared/protocol.schema.json is generated from them. `messages.test.ts` loads that schema and
 * compares every message here with it — property names, required fields, kinds, nullability,
 * enum values, defaults and bounds — so these descriptions, and the types inferred from them,
 * cannot drift from the server without a failing test.
 *
 * A description lists the properties other than `type`; `tag` is the value of `type`.
 * `required` are the properties a sender must give; the others have a `default` here, which
 * the validator fills in when a received message leaves it out (pydantic's `default_factory`
 * does not appear in the schema, so those defaults exist only here: `rewards`, `vowels`).
 */

// ------------------------------------------------------------------ field descriptions
export interface ScalarField {
  readonly kind: 'integer' | 'number' | 'string' | 'boolean';
  readonly nullable?: boolean;
  readonly default?: unknown;
  readonly minimum?: number;
  readonly maximum?: number;
  readonly maxLength?: number;
}
export interface EnumField {
  readonly kind: 'enum';
  readonly values: readonly string[];
  readonly nullable?: boolean;
  readonly default?: unknown;
}
export interface ArrayField {
  readonly kind: 'array';
  readonly items: Field;
  readonly nullable?: boolean;
  readonly default?: unknown;
  readonly minItems?: number;
  readonly maxItems?: number;
}
/** A JSON object with arbitrary keys and values of one kind (`dict[str, float]`). */
export interface MapField {
  readonly kind: 'map';
  readonly values: Field;
  readonly nullable?: boolean;
  readonly default?: unknown;
}
/**
 * A nested model, by its name in `DEFS`. (A plain string here, so that a model of `DEFS` may
 * refer to another; the inferred types and the validator look it up, and the schema test
 * checks every name.)
 */
export interface RefField {
  readonly kind: 'ref';
  readonly ref: string;
  readonly nullable?: boolean;
  readonly default?: unknown;
}
export type Field = ScalarField | EnumField | ArrayField | MapField | RefField;

export interface ModelDescription {
  readonly properties: { readonly [name: string]: Field };
  readonly required: readonly string[];
}
export interface MessageDescription extends ModelDescription {
  readonly tag: string;
  readonly direction: 'client' | 'server';
}

// ------------------------------------------------------------------ shared pieces
const LABELS = ['good', 'none', 'bad'] as const;
const VOWELS = ['a', 'e', 'i', 'ae', 'u', 'iy', 'uw'] as const;
const PACINGS = ['continuous', 'turn-taking'] as const;
const TEACHERS = ['human', 'stage2', 'listening'] as const;
const REQUEST_ID = { kind: 'integer', nullable: true, default: null, minimum: 0, maximum: 2 ** 53 } as const;
const ECHOED_REQUEST_ID = { kind: 'integer', nullable: true, default: null } as const;
const NUMBERS = { kind: 'array', items: { kind: 'number' }, nullable: true, default: null } as const;

export const PROTOCOL_VERSION = 1;

/** Nested models (referenced with `kind: 'ref'`). */
export const DEFS = {
  RewardRecord: {
    properties: {
      utterance_id: { kind: 'integer' },
      label: { kind: 'enum', values: LABELS },
      status: { kind: 'enum', values: ['applied', 'late', 'duplicate', 'unknown', 'undone'] },
    },
    required: ['utterance_id', 'label', 'status'],
  },
  /** One tick of a robot's curve in the host view. */
  CurvePoint: {
    properties: {
      tick: { kind: 'integer' },
      balance: { kind: 'integer' },
      distance: { kind: 'number', nullable: true },
    },
    required: ['tick', 'balance', 'distance'],
  },
  /** One robot as the host view shows it. */
  HostRobot: {
    properties: {
      id: { kind: 'integer' },
      name: { kind: 'string' },
      learner: { kind: 'string' },
      voice: { kind: 'string' },
      live: { kind: 'boolean' },
      pages: { kind: 'integer' },
      paused: { kind: 'boolean', nullable: true },
      teacher: { kind: 'enum', values: TEACHERS, nullable: true },
      ticks: { kind: 'integer' },
      contexts: { kind: 'integer' },
      reward_balance: { kind: 'integer' },
      rewards: { kind: 'map', values: { kind: 'integer' } },
      last_distance: { kind: 'number', nullable: true },
      curve: { kind: 'array', items: { kind: 'ref', ref: 'CurvePoint' } },
    },
    required: ['id', 'name', 'learner', 'voice', 'live', 'pages', 'paused', 'teacher', 'ticks', 'contexts', 'reward_balance', 'rewards', 'last_distance', 'curve'],
  },
} as const satisfies Record<string, ModelDescription>;

/**
 * What the host socket `/ws/host` sends every second (the same JSON as `GET /api/host/robots`):
 * every robot of the server. Not a message of a robot's socket, so not in `MESSAGES`.
 */
export const HOST_SNAPSHOT = {
  tag: 'host',
  direction: 'server',
  properties: {
    time: { kind: 'number' },
    count: { kind: 'integer' },
    live: { kind: 'integer' },
    connections: { kind: 'integer' },
    data: { kind: 'array', items: { kind: 'ref', ref: 'HostRobot' } },
  },
  required: ['time', 'count', 'live', 'connections', 'data'],
} as const satisfies MessageDescription;

/** Every JSON message, by its model name in the schema. */
export const MESSAGES = {
  // -------------------------------------------------------------- client → server
  Hello: {
    tag: 'hello',
    direction: 'client',
    properties: {
      protocol: { kind: 'integer', default: PROTOCOL_VERSION },
      token: { kind: 'string', nullable: true, default: null, maxLength: 256 },
    },
    required: [],
  },
  RewardMessage: {
    tag: 'reward',
    direction: 'client',
    properties: {
      utterance_id: { kind: 'integer', minimum: 1, maximum: 2 ** 32 - 1 },
      label: { kind: 'enum', values: LABELS },
      request_id: REQUEST_ID,
    },
    required: ['utterance_id', 'label'],
  },
  UndoMessage: {
    tag: 'undo',
    direction: 'client',
    properties: { request_id: REQUEST_ID },
    required: [],
  },
  ControlMessage: {
    tag: 'control',
    direction: 'client',
    properties: { action: { kind: 'enum', values: ['pause', 'resume'] } },
    required: ['action'],
  },
  TeacherMessage: {
    tag: 'teacher',
    direction: 'client',
    properties: {
      mode: { kind: 'enum', values: TEACHERS },
      vowels: {
        kind: 'array',
        items: { kind: 'enum', values: VOWELS },
        minItems: 1,
        maxItems: 7,
        default: ['a', 'e', 'i', 'ae', 'u'],
      },
      error_rate: { kind: 'number', default: 0, minimum: 0, maximum: 1 },
      abstain_rate: { kind: 'number', default: 0, minimum: 0, maximum: 1 },
    },
    required: ['mode'],
  },
  PacingMessage: {
    tag: 'pacing',
    direction: 'client',
    properties: {
      mode: { kind: 'enum', values: PACINGS, default: 'continuous' },
      tick_seconds: { kind: 'number', default: 1, minimum: 0.1, maximum: 5 },
      turn_timeout: { kind: 'number', nullable: true, default: null, minimum: 1, maximum: 120 },
    },
    required: [],
  },
  // -------------------------------------------------------------- server → client
  Welcome: {
    tag: 'welcome',
    direction: 'server',
    properties: {
      protocol: { kind: 'integer', default: PROTOCOL_VERSION },
      robot_id: { kind: 'integer' },
      name: { kind: 'string' },
      learner: { kind: 'string' },
      voice: { kind: 'string' },
      sample_rate: { kind: 'integer', default: 11025 },
      tick_seconds: { kind: 'number' },
      pacing: { kind: 'enum', values: PACINGS },
      teacher: { kind: 'enum', values: TEACHERS },
      paused: { kind: 'boolean' },
      max_message_bytes: { kind: 'integer' },
      turn_timeout: { kind: 'number', nullable: true, default: null },
      reward_window: { kind: 'number', nullable: true, default: null },
    },
    required: ['robot_id', 'name', 'learner', 'voice', 'tick_seconds', 'pacing', 'teacher', 'paused', 'max_message_bytes'],
  },
  TickState: {
    tag: 'state',
    direction: 'server',
    properties: {
      tick: { kind: 'integer' },
      time: { kind: 'number' },
      context_id: { kind: 'integer', nullable: true },
      is_new_context: { kind: 'boolean' },
      reason: { kind: 'string' },
      utterance_id: { kind: 'integer', nullable: true },
      action: NUMBERS,
      hl: { kind: 'map', values: { kind: 'number' }, nullable: true, default: null },
      pca: NUMBERS,
      target_pca: NUMBERS,
      vowel_pca: { kind: 'map', values: { kind: 'array', items: { kind: 'number' } }, nullable: true, default: null },
      target: { kind: 'enum', values: VOWELS, nullable: true, default: null },
      distance: { kind: 'number', nullable: true, default: null },
      estimate_distance: { kind: 'number', nullable: true, default: null },
      formants: { kind: 'array', items: { kind: 'number', nullable: true }, nullable: true, default: null },
      spectrum_db: NUMBERS,
      rewards: { kind: 'array', items: { kind: 'ref', ref: 'RewardRecord' }, default: [] },
      reward_balance: { kind: 'integer', default: 0 },
      contexts: { kind: 'integer', default: 0 },
      nearest_vowel: { kind: 'enum', values: VOWELS, nullable: true, default: null },
      nearest_bark: { kind: 'number', nullable: true, default: null },
      closeness: { kind: 'enum', values: ['close', 'near', 'far'], nullable: true, default: null },
      vowel_bark: { kind: 'map', values: { kind: 'number' }, nullable: true, default: null },
    },
    required: ['tick', 'time', 'context_id', 'is_new_context', 'reason', 'utterance_id'],
  },
  RewardAck: {
    tag: 'ack',
    direction: 'server',
    properties: {
      utterance_id: { kind: 'integer' },
      label: { kind: 'enum', values: LABELS },
      status: { kind: 'enum', values: ['applied', 'late', 'duplicate', 'unknown'] },
      request_id: ECHOED_REQUEST_ID,
      context_id: { kind: 'integer', nullable: true, default: null },
    },
    required: ['utterance_id', 'label', 'status'],
  },
  UndoAck: {
    tag: 'undo_ack',
    direction: 'server',
    properties: {
      utterance_id: { kind: 'integer', nullable: true },
      undone: { kind: 'boolean' },
      reason: { kind: 'string' },
      request_id: ECHOED_REQUEST_ID,
      /** Whether the learner had already learned from the reward (it keeps what it learned). */
      learner_affected: { kind: 'boolean', nullable: true, default: null },
    },
    required: ['utterance_id', 'undone', 'reason'],
  },
  ErrorMessage: {
    tag: 'error',
    direction: 'server',
    properties: {
      code: {
        kind: 'enum',
        values: ['bad_json', 'bad_message', 'bad_audio', 'too_large', 'rate_limited', 'protocol', 'refused', 'internal'],
      },
      message: { kind: 'string' },
    },
    required: ['code', 'message'],
  },
  StatusMessage: {
    tag: 'status',
    direction: 'server',
    properties: {
      paused: { kind: 'boolean' },
      teacher: { kind: 'enum', values: TEACHERS },
      pacing: { kind: 'enum', values: PACINGS },
      tick_seconds: { kind: 'number' },
      message: { kind: 'string', default: '' },
      turn_timeout: { kind: 'number', nullable: true, default: null },
    },
    required: ['paused', 'teacher', 'pacing', 'tick_seconds'],
  },
} as const satisfies Record<string, MessageDescription>;

// ------------------------------------------------------------------ inferred types
type Simplify<T> = { [K in keyof T]: T[K] } & {};

type Scalar<K> = K extends 'integer' | 'number' ? number : K extends 'string' ? string : K extends 'boolean' ? boolean : never;

/** The TypeScript type of a value described by field `F`. */
export type FieldValue<F> =
  | (F extends { kind: 'enum'; values: readonly (infer V)[] }
      ? V
      : F extends { kind: 'array'; items: infer I }
        ? FieldValue<I>[]
        : F extends { kind: 'map'; values: infer V }
          ? Record<string, FieldValue<V>>
          : F extends { kind: 'ref'; ref: infer R extends keyof typeof DEFS }
            ? Received<(typeof DEFS)[R]>
            : F extends { kind: infer K }
              ? Scalar<K>
              : never)
  | (F extends { nullable: true } ? null : never);

type Props<M extends ModelDescription> = M['properties'];
type RequiredKeys<M extends ModelDescription> = M['required'][number] & keyof Props<M>;
type OptionalKeys<M extends ModelDescription> = Exclude<keyof Props<M>, RequiredKeys<M>>;
type Tagged<M> = M extends { tag: infer T } ? { type: T } : unknown;

/** A model as received and validated: defaults filled in, so every property is present. */
export type Received<M extends ModelDescription> = Simplify<Tagged<M> & { -readonly [K in keyof Props<M>]: FieldValue<Props<M>[K]> }>;

/** A model as sent: the required properties, and the others if wanted (the server has their defaults). */
export type Sent<M extends ModelDescription> = Simplify<
  Tagged<M> &
    { -readonly [K in RequiredKeys<M>]: FieldValue<Props<M>[K]> } & { -readonly [K in OptionalKeys<M>]?: FieldValue<Props<M>[K]> }
>;

type Messages = typeof MESSAGES;
export type MessageName = keyof Messages;
export type ClientMessageName = { [N in MessageName]: Messages[N]['direction'] extends 'client' ? N : never }[MessageName];
export type ServerMessageName = { [N in MessageName]: Messages[N]['direction'] extends 'server' ? N : never }[MessageName];

export type Label = (typeof LABELS)[number];
export type Vowel = (typeof VOWELS)[number];
export type PacingMode = (typeof PACINGS)[number];
export type TeacherMode = (typeof TEACHERS)[number];

export type Hello = Sent<Messages['Hello']>;
export type RewardMessage = Sent<Messages['RewardMessage']>;
export type UndoMessage = Sent<Messages['UndoMessage']>;
export type ControlMessage = Sent<Messages['ControlMessage']>;
export type TeacherMessage = Sent<Messages['TeacherMessage']>;
export type PacingMessage = Sent<Messages['PacingMessage']>;
export type ClientMessage = { [N in ClientMessageName]: Sent<Messages[N]> }[ClientMessageName];

export type Welcome = Received<Messages['Welcome']>;
export type TickState = Received<Messages['TickState']>;
export type RewardAck = Received<Messages['RewardAck']>;
export type UndoAck = Received<Messages['UndoAck']>;
export type ErrorMessage = Received<Messages['ErrorMessage']>;
export type StatusMessage = Received<Messages['StatusMessage']>;
export type RewardRecord = Received<(typeof DEFS)['RewardRecord']>;
export type CurvePoint = Received<(typeof DEFS)['CurvePoint']>;
export type HostRobot = Received<(typeof DEFS)['HostRobot']>;
export type HostSnapshot = Received<typeof HOST_SNAPSHOT>;
export type ServerMessage = { [N in ServerMessageName]: Received<Messages[N]> }[ServerMessageName];
export type ServerMessageType = ServerMessage['type'];

export const LABEL_VALUES: readonly Label[] = LABELS;
export const VOWEL_VALUES: readonly Vowel[] = VOWELS;
export const PACING_VALUES: readonly PacingMode[] = PACINGS;
export const TEACHER_VALUES: readonly TeacherMode[] = TEACHERS;

/** Model name of each message, by direction and `type` (derived from `MESSAGES`). */
function byTag(direction: 'client' | 'server'): Record<string, MessageName> {
  const out: Record<string, MessageName> = {};
  for (const [name, m] of Object.entries(MESSAGES) as [MessageName, MessageDescription][]) {
    if (m.direction === direction) out[m.tag] = name;
  }
  return out;
}
export const SERVER_MESSAGE_BY_TAG = byTag('server') as Readonly<Record<ServerMessageType, ServerMessageName>>;
export const CLIENT_MESSAGE_BY_TAG = byTag('client') as Readonly<Record<ClientMessage['type'], ClientMessageName>>;
