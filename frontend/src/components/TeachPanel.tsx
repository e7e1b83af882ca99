import { useEffect, useRef, useState } from 'react';
import type { Label } from '../protocol/messages';
import type { MicMode } from '../teaching/micgate';
import type { TeachingController, TeachingSnapshot } from '../teaching/controller';
import { SHORTCUT_LABELS } from '../teaching/keyboard';
import { canUndo, describeEntry, undoTarget } from '../teaching/rewards';
import { describeHeard, distanceTo } from '../teaching/heard';
import { turnCountdown } from '../teaching/turn';
import { LevelMeter } from './LevelMeter';
import { ipaOf, useVowels } from './useVowels';

const REWARDS: { label: Label; text: string; key: string }[] = [
  { label: 'good', text: 'Good', key: SHORTCUT_LABELS.good },
  { label: 'none', text: 'None', key: SHORTCUT_LABELS.none },
  { label: 'bad', text: 'Bad', key: SHORTCUT_LABELS.bad },
];

const MIC_MODES: { mode: MicMode; text: string }[] = [
  { mode: 'push-to-talk', text: 'Push to talk' },
  { mode: 'voice', text: 'Voice-activated' },
  { mode: 'off', text: 'Off' },
];

const GATE_TEXT: Record<string, string> = {
  off: 'microphone off',
  'waiting for talk': 'hold Space or the button to talk',
  talking: 'sending your voice',
  listening: 'listening for your voice',
  voice: 'sending your voice',
  hangover: 'sending your voice',
  'robot speaking': 'muted while the robot speaks',
  'synthetic teacher': 'not used: the synthetic teacher gives the robot its context',
};

interface Props {
  controller: TeachingController;
  snap: TeachingSnapshot;
  robotName: string | null;
  /** The robot's voice (for "Hear the target"). */
  voice: string;
  /** Start teaching (the chosen robot, or a new one). Called from the click itself. */
  onStart: () => void;
  /** A robot is chosen (else Start makes one). */
  hasRobot: boolean;
}

/** Start, what is playing, the three reward buttons with undo, and the microphone. */
export function TeachPanel({ controller, snap, robotName, voice, onStart, hasRobot }: Props) {
  const vowels = useVowels();
  const ipa = ipaOf(vowels);
  // The vowel being taught: the synthetic teacher's, else the one the person says.
  const synthetic = snap.session !== null && snap.session.teacher !== 'human';
  const target = synthetic ? (snap.lastState?.target ?? null) : snap.teachingVowel;
  const [now, setNow] = useState(() => performance.now());
  const awaiting = snap.awaiting;
  useEffect(() => {
    if (awaiting === null) return;
    const timer = setInterval(() => setNow(performance.now()), 250);
    return () => clearInterval(timer);
  }, [awaiting]);
  const countdown = awaiting === null ? null : turnCountdown(awaiting, now, snap.welcome?.reward_window ?? null);
  const connected = snap.connection.state === 'ready';
  const humanTeaches = snap.session === null || snap.session.teacher === 'human';
  const active = snap.connection.state !== 'idle' && snap.connection.state !== 'closed';
  const latest = snap.rewards.entries[snap.rewards.entries.length - 1];
  const undoable = canUndo(snap.rewards);
  const undoWhy = undoTarget(snap.rewards);
  const playing = snap.nowPlaying;
  const heard = snap.rewards.lastPlayed;
  const [pressed, setPressed] = useState<Label | null>(null);
  const pressTimer = useRef<ReturnType<typeof setTimeout> | undefined>(undefined);

  // Flash the button a key pressed, so a keyboard reward is as visible as a click.
  useEffect(() => {
    const last = snap.rewards.entries[snap.rewards.entries.length - 1];
    if (last === undefined) return;
    setPressed(last.label);
    clearTimeout(pressTimer.current);
    pressTimer.current = setTimeout(() => setPressed(null), 250);
  }, [snap.rewards.nextKey]);

  const start = () => {
    if (active) controller.stop();
    else onStart();
  };

  const talkDown = (e: React.PointerEvent<HTMLButtonElement>) => {
    e.currentTarget.setPointerCapture(e.pointerId);
    controller.talk(true);
  };
  const talkUp = () => controller.talk(false);

  return (
    <section className="card teach" aria-labelledby="teach-title">
      <h2 id="teach-title">Teach {robotName ? <span className="robot-name">{robotName}</span> : null}</h2>
      <div className="start-row">
        <button
          id="start-button"
          type="button"
          className={`start ${active ? 'stop' : ''}`}
          onClick={start}
          data-testid="start"
          aria-describedby="start-help"
        >
          {active ? 'Stop' : 'Start teaching'}
        </button>
        <p id="start-help" className="hint">
          {active
            ? connected
              ? 'Listen, then reward what you heard.'
              : 'Connecting…'
            : hasRobot
              ? 'Turns the sound on: the robot starts to babble.'
              : 'Makes you a robot and turns the sound on (name, learner and voice: see Robot below).'}
        </p>
      </div>
      {snap.audioBlocked && (
        <p className="warning" role="alert">
          Sound is blocked by the browser: press Start again.
        </p>
      )}

      <div className="target-row">
        <label htmlFor="teaching-vowel">Teaching</label>
        {synthetic ? (
          <span className="target-vowel" data-testid="teaching-vowel-shown">
            {target === null ? 'the synthetic teacher’s vowels' : `/${ipa(target)}/ (the synthetic teacher’s)`}
          </span>
        ) : (
          <select
            id="teaching-vowel"
            value={snap.teachingVowel ?? ''}
            onChange={(e) => controller.setTeachingVowel(e.target.value === '' ? null : e.target.value)}
            title="Optional: which vowel you are prompting. The progress strip counts the robot's utterances toward it."
            data-testid="teaching-vowel"
          >
            <option value="">any vowel (not said)</option>
            {(vowels?.core ?? []).map((v) => (
              <option key={v} value={v}>
                /{ipa(v)}/ as in “{vowels?.vowels[v].keyword}”
              </option>
            ))}
          </select>
        )}
        <button
          type="button"
          className="secondary"
          onClick={() => target !== null && void controller.playTarget(target, voice)}
          disabled={target === null}
          title={target === null ? 'Say which vowel you teach first' : `Hear /${ipa(target)}/ as the robot's own mouth says it`}
          data-testid="hear-target"
        >
          ▶ Hear the target
        </button>
      </div>

      <div className="now-row">
        <div className={`now-playing ${playing ? `playing-${playing.kind}` : ''}`} data-testid="now-playing" aria-live="off">
          {playing === null
            ? heard
              ? `Last heard: utterance #${heard.utteranceId}`
              : 'Silence'
            : playing.kind === 'utterance'
              ? `Robot: utterance #${playing.utteranceId}`
              : playing.kind === 'replay'
                ? `Replay: utterance #${playing.utteranceId}`
                : playing.kind === 'prompt'
                  ? 'Teacher prompt'
                  : playing.kind === 'target'
                    ? 'The target vowel'
                    : `Gallery: context ${playing.utteranceId}`}
          {(() => {
            const id = playing === null ? heard?.utteranceId : playing.kind === 'utterance' || playing.kind === 'replay' ? playing.utteranceId : undefined;
            const h = id === undefined ? null : controller.heardOf(id);
            if (h === null) return null;
            const words = describeHeard(h, ipa);
            const off = target !== null && h.nearest_vowel !== target ? distanceTo(h, target, ipa) : null;
            return (
              <span className="heard" data-testid="heard">
                {words}
                {off ? ` · ${off}` : ''}
              </span>
            );
          })()}
        </div>
        <button
          type="button"
          className="secondary replay"
          onClick={() => controller.replay()}
          disabled={heard === null && snap.lastPlayed === null}
          aria-keyshortcuts={SHORTCUT_LABELS.replay}
          title="Play the robot's last utterance again; a reward then goes to it"
          data-testid="replay"
        >
          Replay <kbd>{SHORTCUT_LABELS.replay}</kbd>
        </button>
      </div>
      {countdown !== null && (
        <p className="countdown" data-testid="countdown">
          {countdown}
        </p>
      )}

      <div className="rewards" role="group" aria-label="Reward the utterance you just heard">
        {REWARDS.map((r) => (
          <button
            key={r.label}
            type="button"
            className={`reward reward-${r.label} ${pressed === r.label ? 'pressed' : ''}`}
            onClick={() => controller.reward(r.label, 'click')}
            disabled={!connected || !humanTeaches}
            aria-keyshortcuts={r.key}
            data-testid={`reward-${r.label}`}
          >
            <span className="reward-text">{r.text}</span>
            <kbd>{r.key}</kbd>
            {heard && <span className="sr-only">, for utterance {heard.utteranceId}</span>}
          </button>
        ))}
      </div>
      {!humanTeaches && <p className="hint">The synthetic teacher is rewarding the robot: watch the charts.</p>}
      <div className="undo-row">
        <button
          type="button"
          className="secondary"
          onClick={() => controller.undo()}
          disabled={!undoable}
          aria-keyshortcuts="U Control+Z"
          title={typeof undoWhy === 'string' ? undoWhy : `take back the reward for utterance #${undoWhy.utteranceId}`}
          data-testid="undo"
        >
          Undo <kbd>{SHORTCUT_LABELS.undo}</kbd> <kbd>Ctrl+Z</kbd>
        </button>
        <p className={`feedback ${latest ? `status-${latest.status}` : ''}`} data-testid="reward-feedback">
          {latest ? describeEntry(latest) : 'No reward yet.'}
        </p>
      </div>
      {snap.rewards.lastUndo && !snap.rewards.lastUndo.undone && <p className="hint">Undo refused: {snap.rewards.lastUndo.reason}</p>}
      <p className="sr-only" aria-live="polite" aria-atomic="true" data-testid="announcer">
        {snap.announcement.text}
      </p>

      <fieldset className="mic">
        <legend>Your voice (the robot&rsquo;s context)</legend>
        <div className="segmented" role="group" aria-label="Microphone mode">
          {MIC_MODES.map((m) => (
            <button
              key={m.mode}
              type="button"
              aria-pressed={snap.mic.mode === m.mode}
              onClick={() => void controller.setMicMode(m.mode)}
              data-testid={`mic-${m.mode}`}
            >
              {m.text}
            </button>
          ))}
        </div>
        <div className="talk-row">
          <button
            type="button"
            className={`talk ${snap.mic.talkHeld ? 'held' : ''}`}
            onPointerDown={talkDown}
            onPointerUp={talkUp}
            onPointerCancel={talkUp}
            onLostPointerCapture={talkUp}
            disabled={snap.mic.mode !== 'push-to-talk'}
            aria-pressed={snap.mic.talkHeld}
            aria-keyshortcuts="Space"
            data-testid="talk"
          >
            Hold to talk <kbd>{SHORTCUT_LABELS.talk}</kbd>
          </button>
          <div className="mic-status">
            <LevelMeter rms={snap.mic.level} label="Your voice, input level" />
            <p className={`on-air ${snap.mic.sending ? 'sending' : ''}`} data-testid="mic-state">
              {snap.mic.opening
                ? 'Opening the microphone…'
                : snap.mic.error
                  ? `Microphone unavailable: ${snap.mic.error}`
                  : !snap.mic.open
                    ? snap.mic.mode === 'off'
                      ? 'Microphone off'
                      : 'The microphone opens at Start'
                    : `${snap.mic.sending ? '● ' : ''}${GATE_TEXT[snap.mic.reason] ?? snap.mic.reason}`}
            </p>
          </div>
        </div>
        {snap.voiceContexts.length > 0 && (
          <ul className="voice-contexts" aria-label="Where your voice landed" data-testid="voice-contexts">
            {snap.voiceContexts.map((v) => (
              <li key={`${v.tick}-${v.contextId}`} className={v.isNew ? 'new-context' : ''}>
                Your voice → context {v.contextId}
                {v.isNew ? ' (new context)' : ''}
                {v.tag ? `, prompting /${ipa(v.tag)}/` : ''} · tick {v.tick}
              </li>
            ))}
          </ul>
        )}
      </fieldset>
    </section>
  );
}
