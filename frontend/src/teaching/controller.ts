/**
 * The teaching screen's engine: one object that owns the robot connection, the player, the
 * microphone, the reward state and the plot series, and hands React an immutable snapshot
 * (`subscribe` / `getSnapshot`, for useSyncExternalStore).
 *
 * Sound: every robot utterance (kind 0) and teacher prompt (kind 1) is played as it arrives,
 * through the shared Player (AudioBufferSourceNode → AnalyserNode → speakers); a newer one cuts
 * the one before. The moment a robot utterance really starts is the moment a click names it
 * (rewards.ts). While anything plays, and for the echo tail after, the microphone gate is shut
 * (micgate.ts).
 *
 * Start (from a click, the autoplay gesture): create or resume the AudioContext, create a robot
 * when the page has none to teach (the first visit), connect at once (plotly.js for the charts
 * loads after the first tick), and open the microphone when a microphone mode is chosen.
 */
import { startCapture, type Capture } from '../audio/capture';
import { resumeContext, sharedAudioContext } from '../audio/context';
import { AudioBlockedError, Player } from '../audio/player';
import { TARGET_RATE } from '../audio/resampler';
import { fetchAudio, targetAudioUrl } from '../api/rest';
import { tokens } from '../api/tokens';
import { audioContextOptions, probe, pushCapped, type PlayProbe, type TeachingProbe } from '../diagnostics';
import { lastRobot } from './lastrobot';
import { TeachingSeries } from '../plots/series';
import { RobotConnection, type StateChange } from '../protocol/connection';
import { KIND_UTTERANCE, type AudioFrame } from '../protocol/frames';
import type { Label, PacingMode, TeacherMode, TickState, Vowel, Welcome } from '../protocol/messages';
import { type Heard, VowelProgress } from './heard';
import { MicGate, type GateReason, type GateResult, type MicMode } from './micgate';
import type { Awaiting } from './turn';
import {
  acknowledge,
  click,
  connectionLost,
  describeEntry,
  expire,
  forgetPlayed,
  initialRewardState,
  notePlayed,
  refused,
  requestUndo,
  sent,
  undoAcknowledged,
  undoSent,
  type RewardState,
} from './rewards';

export interface SessionSettings {
  paused: boolean;
  teacher: TeacherMode;
  pacing: PacingMode;
  tickSeconds: number;
  /** Turn-taking: the longest wait for a reward after an utterance (s; null: the server's). */
  turnTimeout: number | null;
}

export interface NowPlaying {
  kind: 'utterance' | 'replay' | 'prompt' | 'gallery' | 'target';
  utteranceId: number;
  startedAt: number;
}

/** A context the teacher's voice landed in (the first tick after the voice was sent). */
export interface VoiceContext {
  tick: number;
  contextId: number;
  isNew: boolean;
  /** The vowel the teacher said they prompt, when they said one. */
  tag: string | null;
}

/** A tick this soon after the last microphone block sent heard the teacher's voice (ms). */
const VOICE_HEARD_MS = 1500;

export interface MicSnapshot {
  mode: MicMode;
  /** The microphone is open (capture running). */
  open: boolean;
  opening: boolean;
  error: string | null;
  label: string;
  level: number;
  /** Blocks are going to the server right now. */
  sending: boolean;
  reason: GateReason;
  talkHeld: boolean;
  framesSent: number;
}

export interface TeachingSnapshot {
  robotId: number | null;
  connection: StateChange;
  welcome: Welcome | null;
  session: SessionSettings | null;
  lastState: TickState | null;
  nowPlaying: NowPlaying | null;
  lastPlayed: NowPlaying | null;
  /** Turn-taking: the utterance the robot waits a reward for, and until when (performance.now() ms). */
  awaiting: Awaiting | null;
  /** The vowel the person says they are teaching (the optional tag; null: none said). */
  teachingVowel: string | null;
  /** Where the robot's contexts came from, newest last (at most 5): each tick's context after the teacher spoke. */
  voiceContexts: VoiceContext[];
  rewards: RewardState;
  mic: MicSnapshot;
  audioBlocked: boolean;
  lastError: string | null;
  announcement: { text: string; seq: number };
  seriesVersion: number;
}

/** What to tell the teacher when the server closes for good (see connection.ts). */
const CLOSE_TEXT: Record<number, string> = {
  4401: 'This robot needs its access token: open the page from the link you were given.',
  4403: 'This access token does not open this robot.',
  4404: 'This robot does not exist any more (it was deleted).',
  1002: 'This page and the server speak different protocol versions: reload the page.',
  1008: 'The server closed the connection (origin refused, no hello in time, or too many messages).',
  1013: 'The server is full right now; trying again…',
};

const LABEL_WORD: Record<Label, string> = { good: 'Good', none: 'None', bad: 'Bad' };

function errorText(error: unknown): string {
  return error instanceof Error ? `${error.name}: ${error.message}` : String(error);
}

export class TeachingController {
  readonly series = new TeachingSeries();
  /** Per vowel, how the utterances aimed at it come along (teaching/heard.ts). */
  readonly progress = new VowelProgress();
  private readonly heard = new Map<number, Heard>();
  readonly player: Player;
  private readonly gate = new MicGate('push-to-talk');
  private conn: RobotConnection | null = null;
  private capture: Capture | null = null;
  private pendingRms = 0;
  private lastMicSentAt: number | null = null;
  private lastUtterance: { id: number; samples: Float32Array; rate: number } | null = null;
  private playToken = 0;
  private listeners = new Set<() => void>();
  private expireTimer: ReturnType<typeof setInterval> | undefined;
  private snap: TeachingSnapshot;
  private readonly probe: TeachingProbe | null;

  constructor() {
    this.player = new Player({ context: () => this.context() });
    this.snap = {
      robotId: null,
      connection: { state: 'idle', attempt: 0 },
      welcome: null,
      session: null,
      lastState: null,
      nowPlaying: null,
      lastPlayed: null,
      awaiting: null,
      teachingVowel: null,
      voiceContexts: [],
      rewards: initialRewardState,
      mic: {
        mode: 'push-to-talk',
        open: false,
        opening: false,
        error: null,
        label: '',
        level: 0,
        sending: false,
        reason: 'waiting for talk',
        talkHeld: false,
        framesSent: 0,
      },
      audioBlocked: false,
      lastError: null,
      announcement: { text: '', seq: 0 },
      seriesVersion: 0,
    };
    this.probe =
      probe === null
        ? null
        : {
            welcome: null,
            connection: [],
            plays: [],
            clicks: [],
            acks: [],
            undoAcks: [],
            states: [],
            lastState: null,
            micBlocks: 0,
            micSent: 0,
            micSentAt: [],
            protocolErrors: [],
            serverErrors: [],
          };
    if (probe !== null) probe.teaching = this.probe;
  }

  // ---------------------------------------------------------------- React glue
  subscribe = (listener: () => void): (() => void) => {
    this.listeners.add(listener);
    return () => this.listeners.delete(listener);
  };

  getSnapshot = (): TeachingSnapshot => this.snap;

  private set(change: Partial<TeachingSnapshot>): void {
    this.snap = { ...this.snap, ...change };
    for (const l of [...this.listeners]) l();
  }

  private setMic(change: Partial<MicSnapshot>): void {
    this.set({ mic: { ...this.snap.mic, ...change } });
  }

  private setRewards(rewards: RewardState): void {
    if (rewards !== this.snap.rewards) this.set({ rewards });
  }

  private announce(text: string): void {
    this.set({ announcement: { text, seq: this.snap.announcement.seq + 1 } });
  }

  private fail(text: string): void {
    probe?.errors.push(text);
    this.set({ lastError: text });
  }

  private context(): AudioContext {
    return sharedAudioContext(audioContextOptions());
  }

  // ---------------------------------------------------------------- session
  /**
   * Start teaching robot `robotId`. Call it from a click handler: it creates (or resumes) the
   * AudioContext inside the gesture, then connects and opens the microphone.
   */
  async start(robot: number | (() => Promise<number>)): Promise<void> {
    const ctx = this.context(); // first, synchronously: inside the user gesture
    const unlocked = resumeContext(ctx, { timeoutMs: 1500 });
    this.stop();
    let robotId: number;
    if (typeof robot === 'number') robotId = robot;
    else {
      // A robot made for this click (the first visit): the sound is already unlocked above.
      this.set({ connection: { state: 'connecting', attempt: 0 }, lastError: null });
      try {
        robotId = await robot();
      } catch (error) {
        this.set({ connection: { state: 'closed', attempt: 0 } });
        this.fail(`Could not create a robot: ${error instanceof Error ? error.message : String(error)}`);
        return;
      }
    }
    lastRobot.remember(robotId);
    const conn = new RobotConnection({ robotId, token: tokens.tokenFor(robotId) ?? undefined });
    this.conn = conn;
    this.set({ robotId, welcome: null, session: null, lastState: null, lastError: null, rewards: connectionLost(this.snap.rewards) });
    this.series.clear();
    this.progress.clear();
    this.heard.clear();
    this.set({ voiceContexts: [] });
    this.set({ seriesVersion: this.series.version });
    conn.on('state', (change) => {
      if (this.conn !== conn) return;
      if (this.probe) pushCapped(this.probe.connection, `${change.state}${change.reason ? ` (${change.reason})` : ''}`, 200);
      if (change.state === 'waiting' || change.state === 'failed') this.setRewards(connectionLost(this.snap.rewards));
      if (change.code === 4401 || change.code === 4403) tokens.forget(robotId); // a kept token that no longer opens it
      const why = change.code !== undefined ? CLOSE_TEXT[change.code] : undefined;
      const lastError = change.reason && change.state !== 'ready' ? (why ?? `connection ${change.reason}`) : undefined;
      this.set({ connection: change, ...(lastError ? { lastError } : {}) });
    });
    conn.on('welcome', (w) => {
      if (this.probe) this.probe.welcome = w;
      this.set({ welcome: w, session: { paused: w.paused, teacher: w.teacher, pacing: w.pacing, tickSeconds: w.tick_seconds, turnTimeout: w.turn_timeout }, lastError: null });
    });
    conn.on('status', (s) => {
      this.set({ session: { paused: s.paused, teacher: s.teacher, pacing: s.pacing, tickSeconds: s.tick_seconds, turnTimeout: s.turn_timeout } });
      if (s.pacing !== 'turn-taking') this.set({ awaiting: null });
      else {
        // Switched to turn-taking: the robot now waits for the reward of its last utterance, if unrewarded.
        const last = this.snap.rewards.lastPlayed;
        const rewarded = last !== null && this.snap.rewards.entries.some((e) => e.utteranceId === last.utteranceId && e.status !== 'failed');
        if (last !== null && !rewarded && s.teacher === 'human') this.awaitReward(last.utteranceId, last.at);
      }
      if (s.message) this.announce(s.message);
    });
    conn.on('tick', (s) => this.onTick(s));
    conn.on('audio', (f) => this.onAudio(f));
    conn.on('ack', (a) => {
      if (this.probe) pushCapped(this.probe.acks, { ...a, at: performance.now() });
      const before = this.snap.rewards;
      const after = acknowledge(before, a);
      this.setRewards(after);
      const entry = after.entries.find((e) => e.requestId === a.request_id && e.utteranceId === a.utterance_id);
      if (after !== before && entry) this.announce(describeEntry(entry));
    });
    conn.on('undoAck', (u) => {
      if (this.probe) pushCapped(this.probe.undoAcks, u);
      const after = undoAcknowledged(this.snap.rewards, u);
      this.setRewards(after);
      this.announce(u.undone ? `Undone: the reward for utterance #${u.utterance_id}` : `Could not undo: ${u.reason}`);
    });
    conn.on('serverError', (e) => {
      if (this.probe) pushCapped(this.probe.serverErrors, `${e.code}: ${e.message}`, 200);
      if (e.code === 'refused') this.setRewards(refused(this.snap.rewards, e.message));
      this.set({ lastError: `server: ${e.message} (${e.code})` });
    });
    conn.on('protocolError', (e) => {
      if (this.probe) pushCapped(this.probe.protocolErrors, `${e.name}: ${e.message}`, 200);
      this.set({ lastError: `${e.name}: ${e.message}` });
    });
    this.set({ connection: { state: 'connecting', attempt: 0 } });
    // The charts (plotly.js) load once the first tick is in (components/Plots.tsx): its parse
    // never delays the first babble.
    conn.connect();
    clearInterval(this.expireTimer);
    this.expireTimer = setInterval(() => this.setRewards(expire(this.snap.rewards, performance.now())), 500);
    const ok = await unlocked;
    this.set({ audioBlocked: !ok });
    if (!ok) this.fail('Sound is blocked by the browser: click Start again.');
    if (this.snap.mic.mode !== 'off' && this.capture === null) await this.openMic();
  }

  /** Close the connection (the microphone stays open for the next robot). */
  stop(): void {
    const conn = this.conn;
    this.conn = null;
    conn?.close();
    this.player.stop();
    clearInterval(this.expireTimer);
    this.set({ connection: { state: 'closed', attempt: 0 }, nowPlaying: null });
  }

  /** Stop everything: the connection and the microphone. */
  dispose(): void {
    this.stop();
    this.closeMic();
  }

  private onTick(s: TickState): void {
    if (this.probe) {
      this.probe.lastState = s;
      pushCapped(this.probe.states, {
        tick: s.tick,
        context_id: s.context_id,
        is_new_context: s.is_new_context,
        reason: s.reason,
        utterance_id: s.utterance_id,
        target: s.target,
        distance: s.distance,
        estimate_distance: s.estimate_distance,
        contexts: s.contexts,
        reward_balance: s.reward_balance,
        at: performance.now(),
      });
    }
    // What it was aimed at: the synthetic teacher's target, else the vowel the person teaches.
    const aim = s.target ?? (this.snap.session?.teacher === 'human' ? this.snap.teachingVowel : null);
    this.series.push(s, aim);
    const spoke = this.lastMicSentAt !== null && performance.now() - this.lastMicSentAt < VOICE_HEARD_MS;
    if (spoke && s.context_id !== null) {
      const landing: VoiceContext = { tick: s.tick, contextId: s.context_id, isNew: s.is_new_context, tag: this.snap.teachingVowel };
      const last = this.snap.voiceContexts[this.snap.voiceContexts.length - 1];
      if (last === undefined || last.contextId !== landing.contextId || landing.isNew) {
        this.set({ voiceContexts: [...this.snap.voiceContexts, landing].slice(-5) });
      }
    }
    if (s.utterance_id !== null && s.nearest_vowel !== null) {
      this.heard.set(s.utterance_id, s);
      if (this.heard.size > 200) this.heard.delete(this.heard.keys().next().value as number);
      this.progress.add(aim, s);
    }
    this.set({ lastState: s, seriesVersion: this.series.version });
  }

  private onAudio(frame: AudioFrame): void {
    if (frame.samples.length === 0) return;
    const kind = frame.kind === KIND_UTTERANCE ? 'utterance' : 'prompt';
    if (kind === 'utterance') this.lastUtterance = { id: frame.utteranceId, samples: frame.samples, rate: frame.sampleRate };
    this.play(frame.samples, frame.sampleRate, kind, frame.utteranceId, frame.kind);
  }

  /** Turn-taking: the robot waits for the reward of `utteranceId`, heard from `at` (ms): start the countdown. */
  private awaitReward(utteranceId: number, at: number): void {
    const session = this.snap.session;
    if (session === null) return;
    // The server waits max(turn timeout, tick) from when it spoke: about when it started here.
    const wait = Math.max(session.turnTimeout ?? 0, session.tickSeconds) * 1000;
    this.set({ awaiting: { utteranceId, since: at, until: at + wait } });
  }

  /** What utterance `id` sounded like (its tick state's nearest vowel), once its state is in. */
  heardOf(id: number): Heard | null {
    return this.heard.get(id) ?? null;
  }

  /** The vowel the person is teaching (null: not said); the progress strip counts toward it. */
  setTeachingVowel(vowel: string | null): void {
    this.set({ teachingVowel: vowel });
  }

  /** Play the robot's last utterance again (button or R); a reward then names it. */
  replay(): void {
    const last = this.lastUtterance;
    if (last === null) {
      this.announce('Nothing to replay yet: the robot has not spoken.');
      return;
    }
    void this.play(last.samples, last.rate, 'replay', last.id, KIND_UTTERANCE);
  }

  private play(samples: Float32Array, rate: number, kind: NowPlaying['kind'], utteranceId: number, probeKind: number): Promise<void> {
    const token = ++this.playToken;
    const record: PlayProbe = {
      kind: probeKind,
      utteranceId,
      samples: samples.length,
      sampleRate: rate,
      startedAt: null,
      endedAt: null,
      peakRms: null,
      interrupted: null,
    };
    if (this.probe) pushCapped(this.probe.plays, record, 2000);
    return this.player
      .play(samples, rate, {
        onStart: (at) => {
          record.startedAt = at;
          if (token !== this.playToken) return;
          this.gate.setRobotPlaying(true, at);
          const now: NowPlaying = { kind, utteranceId, startedAt: at };
          if (kind === 'utterance' || kind === 'replay') this.setRewards(notePlayed(this.snap.rewards, utteranceId, at));
          if (kind === 'gallery') this.setRewards(forgetPlayed(this.snap.rewards));
          const session = this.snap.session;
          if (kind === 'utterance' && session?.pacing === 'turn-taking' && session.teacher === 'human') this.awaitReward(utteranceId, at);
          this.set({ nowPlaying: now, lastPlayed: kind === 'target' ? this.snap.lastPlayed : now, audioBlocked: false });
        },
      })
      .then((report) => {
        record.endedAt = performance.now();
        record.peakRms = report.peakRms;
        record.interrupted = report.interrupted;
        if (token === this.playToken) {
          this.gate.setRobotPlaying(false, performance.now());
          this.set({ nowPlaying: null });
        }
      })
      .catch((error: unknown) => {
        if (error instanceof AudioBlockedError) {
          this.set({ audioBlocked: true });
          this.fail('Sound is blocked by the browser: click Start to allow it.');
        } else this.fail(errorText(error));
      });
  }

  // ---------------------------------------------------------------- rewards
  reward(label: Label, source: 'click' | 'key' = 'click'): void {
    const at = performance.now();
    if (this.snap.session !== null && this.snap.session.teacher !== 'human') {
      if (this.probe) pushCapped(this.probe.clicks, { label, at, source, outcome: 'synthetic teacher', utteranceId: null });
      this.announce('The synthetic teacher is rewarding the robot: choose “You” as the teacher to reward it yourself.');
      return;
    }
    const playing = this.snap.nowPlaying;
    if (playing?.kind === 'gallery' || playing?.kind === 'target') {
      const what = playing.kind === 'gallery' ? `context ${playing.utteranceId} from the gallery` : 'the target vowel';
      if (this.probe) pushCapped(this.probe.clicks, { label, at, source, outcome: playing.kind, utteranceId: null });
      this.announce(`${LABEL_WORD[label]} not sent: you are hearing ${what}, not the robot. Reward the robot's own babbling (Replay it with R).`);
      return;
    }
    const r = click(this.snap.rewards, label, at);
    if (this.probe) {
      pushCapped(this.probe.clicks, {
        label,
        at,
        source,
        outcome: r.outcome.kind === 'send' ? 'send' : r.outcome.reason,
        utteranceId: r.outcome.kind === 'send' ? r.outcome.utteranceId : null,
      });
    }
    if (r.outcome.kind === 'ignored') {
      if (r.outcome.reason !== 'double click') this.announce(`${label}: ${r.outcome.reason}`);
      return;
    }
    if (this.snap.awaiting?.utteranceId === r.outcome.utteranceId) this.set({ awaiting: null });
    const requestId = this.conn?.sendReward(r.outcome.utteranceId, label) ?? null;
    const next = sent(r.state, r.outcome.key, requestId);
    this.setRewards(next);
    const entry = next.entries.find((e) => e.key === (r.outcome as { key: number }).key);
    if (entry) this.announce(describeEntry(entry));
  }

  undo(): void {
    const r = requestUndo(this.snap.rewards, performance.now());
    if (r.outcome.kind === 'ignored') {
      this.announce(`Undo: ${r.outcome.reason}`);
      return;
    }
    const requestId = this.conn?.sendUndo() ?? null;
    this.setRewards(undoSent(r.state, requestId));
    this.announce(requestId === null ? 'Undo failed: not connected' : `Undoing the reward for utterance #${r.outcome.utteranceId}…`);
  }

  // ---------------------------------------------------------------- settings
  setTeacher(mode: TeacherMode, vowels: Vowel[], errorRate: number): boolean {
    const ok = this.conn?.sendTeacher({ mode, vowels, error_rate: errorRate }) ?? false;
    if (!ok) this.fail('Not connected: press Start first.');
    return ok;
  }

  setPacing(mode: PacingMode, tickSeconds: number, turnTimeout: number | null = null): boolean {
    const ok = this.conn?.sendPacing(mode, tickSeconds, turnTimeout) ?? false;
    if (!ok) this.fail('Not connected: press Start first.');
    return ok;
  }

  togglePause(): void {
    const paused = this.snap.session?.paused ?? false;
    if (!(this.conn?.sendControl(paused ? 'resume' : 'pause') ?? false)) this.fail('Not connected: press Start first.');
  }

  // ---------------------------------------------------------------- microphone
  async setMicMode(mode: MicMode): Promise<void> {
    this.gate.setMode(mode);
    this.setMic({ mode, sending: false, reason: mode === 'off' ? 'off' : this.snap.mic.reason });
    if (mode === 'off') this.closeMic();
    else if (this.capture === null && this.conn !== null) await this.openMic();
  }

  /** Push-to-talk pressed or released (button or Space). */
  talk(down: boolean): void {
    if (this.gate.talkHeld === down) return;
    this.gate.setTalk(down);
    this.setMic({ talkHeld: down });
  }

  private async openMic(): Promise<void> {
    if (this.snap.mic.opening) return;
    this.setMic({ opening: true, error: null });
    try {
      const ctx = this.context();
      const capture = await startCapture(ctx, {
        onLevel: (rms) => {
          this.pendingRms = rms;
        },
        onBlock: (block) => this.onMicBlock(block),
        onError: (text) => this.setMic({ error: text, open: false }),
      });
      this.capture = capture;
      this.setMic({ open: true, opening: false, label: capture.label });
    } catch (error) {
      this.setMic({ opening: false, open: false, error: errorText(error) });
    }
  }

  private closeMic(): void {
    this.capture?.stop();
    this.capture = null;
    this.setMic({ open: false, level: 0, sending: false });
  }

  private onMicBlock(block: Int16Array): void {
    const now = performance.now();
    // A synthetic teacher owns the air (the server ignores the microphone then): send nothing.
    const synthetic = this.snap.session !== null && this.snap.session.teacher !== 'human';
    const result: GateResult = synthetic
      ? { send: [], open: false, reason: 'synthetic teacher' }
      : this.gate.push(block, this.pendingRms, now);
    if (this.probe) this.probe.micBlocks += 1;
    let sentNow = 0;
    for (const b of result.send) if (this.conn?.sendMic(b, TARGET_RATE)) sentNow += 1;
    if (sentNow > 0) this.lastMicSentAt = now;
    if (this.probe && sentNow > 0) {
      this.probe.micSent += sentNow;
      pushCapped(this.probe.micSentAt, now);
    }
    const m = this.snap.mic;
    if (m.level !== this.pendingRms || m.sending !== result.open || m.reason !== result.reason || sentNow > 0) {
      this.setMic({ level: this.pendingRms, sending: result.open, reason: result.reason, framesSent: m.framesSent + sentNow });
    }
  }

  // ---------------------------------------------------------------- gallery, target
  /** Fetch a WAV from the server, decode it and play it through the player. */
  async playUrl(url: string, robotId: number | null, contextId: number, kind: 'gallery' | 'target' = 'gallery'): Promise<void> {
    const ctx = this.context();
    await resumeContext(ctx, { timeoutMs: 1500 });
    try {
      const bytes = await fetchAudio(url, robotId);
      const buffer = await ctx.decodeAudioData(bytes);
      await this.play(buffer.getChannelData(0), buffer.sampleRate, kind, contextId, kind === 'gallery' ? -1 : -2);
    } catch (error) {
      this.fail(`Could not play ${kind === 'gallery' ? `context ${contextId}` : 'the target'}: ${errorText(error)}`);
    }
  }

  /** "Hear the target": `vowel` said by the robot's own mouth, in its voice. */
  playTarget(vowel: string, voice: string): Promise<void> {
    return this.playUrl(targetAudioUrl(vowel, voice), null, 0, 'target');
  }
}
