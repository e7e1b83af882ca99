/**
 * Diagnostics switches, read once from the page's URL (for the end-to-end tests and for
 * anyone checking a setup):
 *
 *   ?ctxrate=48000   create the AudioContext at that rate. Headless Chromium runs at 44100 Hz,
 *                    an exact multiple of 11025, so without it the tests never see a fractional
 *                    resampling ratio; many laptops run at 48000.
 *   ?robot=3         choose robot 3 when the page opens (a bookmark for the classroom projector).
 *   ?probe           expose `window.babblerProbe`: what the sound check measured (the tone's
 *                    playback report, the microphone's first seconds at 11025 Hz) and what the
 *                    teaching screen saw (utterances played, with `performance.now()` at each
 *                    source.start() and the analyser's peak RMS; clicks; acks; tick states; mic
 *                    frames sent), so a test can check it from outside. Read-only reporting; it
 *                    changes nothing.
 */
import type { PlaybackReport } from './audio/player';
import type { RewardAck, TickState, UndoAck, Welcome } from './protocol/messages';
import { MAX_RATE, MIN_RATE, TARGET_RATE } from './audio/resampler';

export interface MicProbe {
  /** Rate of the AudioContext the worklet ran in (in Hz). */
  contextRate: number;
  label: string;
  blocks: number;
  /** The first seconds of Int16 samples at 11025 Hz (at most `MIC_PROBE_SECONDS`). */
  samples: number[];
  lastRms: number;
}

/** One sound the teaching screen played. */
export interface PlayProbe {
  /** 0 robot utterance (a replay too), 1 teacher prompt (protocol kinds), -1 a gallery clip, -2 a target vowel. */
  kind: number;
  utteranceId: number;
  samples: number;
  sampleRate: number;
  /** `performance.now()` right after source.start(), or null until it started. */
  startedAt: number | null;
  /** `performance.now()` when it ended or was cut, or null while it plays. */
  endedAt: number | null;
  /** The analyser's highest RMS while it played (null until it ended). */
  peakRms: number | null;
  interrupted: boolean | null;
}

/** A tick state, shortened. */
export interface StateProbe {
  tick: number;
  context_id: number | null;
  is_new_context: boolean;
  reason: string;
  utterance_id: number | null;
  target: string | null;
  distance: number | null;
  estimate_distance: number | null;
  contexts: number;
  reward_balance: number;
  at: number;
}

export interface TeachingProbe {
  welcome: Welcome | null;
  connection: string[];
  plays: PlayProbe[];
  clicks: { label: string; at: number; outcome: string; utteranceId: number | null; source: string }[];
  acks: (RewardAck & { at: number })[];
  undoAcks: UndoAck[];
  states: StateProbe[];
  lastState: TickState | null;
  micBlocks: number;
  micSent: number;
  /** `performance.now()` of each microphone block sent (the newest 5000). */
  micSentAt: number[];
  protocolErrors: string[];
  serverErrors: string[];
}

export interface Probe {
  tone: PlaybackReport | null;
  mic: MicProbe | null;
  teaching: TeachingProbe | null;
  /** How long importing plotly.js took (ms, fetch + parse), once it is loaded. */
  plotlyLoadMs: number | null;
  /** Redraws per chart: by Plotly.react, and by Plotly.extendTraces. */
  plotDraws: Record<string, { react: number; extend: number }>;
  errors: string[];
}

/** Keep a probe list from growing without bound. */
export function pushCapped<T>(list: T[], item: T, cap = 5000): void {
  list.push(item);
  if (list.length > cap) list.splice(0, list.length - cap);
}

/** How much microphone audio the probe keeps (in s). */
export const MIC_PROBE_SECONDS = 4;
export const MIC_PROBE_SAMPLES = MIC_PROBE_SECONDS * TARGET_RATE;

declare global {
  interface Window {
    babblerProbe?: Probe;
  }
}

const params = new URLSearchParams(window.location.search);

/** AudioContext options from `?ctxrate=`, or undefined for the browser's default rate. */
export function audioContextOptions(): AudioContextOptions | undefined {
  const raw = params.get('ctxrate');
  if (raw === null) return undefined;
  const rate = Number(raw);
  if (!Number.isInteger(rate) || rate < MIN_RATE || rate > MAX_RATE) {
    console.warn(`ignoring ctxrate=${raw}: not an integer number of Hz in [${MIN_RATE}, ${MAX_RATE}]`);
    return undefined;
  }
  return { sampleRate: rate };
}

/** The robot chosen by `?robot=`, or null. */
export function robotFromUrl(): number | null {
  const raw = params.get('robot');
  const id = raw === null ? NaN : Number(raw);
  return Number.isInteger(id) && id > 0 ? id : null;
}

/** The probe when `?probe` is in the URL (also installed as `window.babblerProbe`), else null. */
export const probe: Probe | null = params.has('probe') ? { tone: null, mic: null, teaching: null, plotlyLoadMs: null, plotDraws: {}, errors: [] } : null;
if (probe !== null) window.babblerProbe = probe;
