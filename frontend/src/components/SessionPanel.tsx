import { useEffect, useId, useRef, useState } from 'react';
import type { PacingMode, TeacherMode, Vowel } from '../protocol/messages';
import type { TeachingController, TeachingSnapshot } from '../teaching/controller';
import { SHORTCUT_LABELS } from '../teaching/keyboard';

const TEACHERS: { mode: TeacherMode; text: string }[] = [
  { mode: 'human', text: 'You (microphone and reward buttons)' },
  { mode: 'stage2', text: 'Synthetic teacher (classroom demo)' },
  { mode: 'listening', text: 'Synthetic listening teacher' },
];

interface Props {
  controller: TeachingController;
  snap: TeachingSnapshot;
  /** The five vowels a robot learns (the vowel table's core ones, in order). */
  vowels: readonly string[];
}

/** Who teaches (you, or a synthetic teacher with its vowels and error rate), the pacing, pause. */
export function SessionPanel({ controller, snap, vowels: core }: Props) {
  const CORE_VOWELS = core as Vowel[];
  const ids = useId();
  const session = snap.session;
  const connected = snap.connection.state === 'ready';
  const [teacher, setTeacher] = useState<TeacherMode>('human');
  const [vowels, setVowels] = useState<Vowel[] | null>(null); // null: all five
  const chosen = vowels ?? CORE_VOWELS;
  const [turnTimeout, setTurnTimeout] = useState('15');
  const [errorRate, setErrorRate] = useState('0');
  const [pacing, setPacing] = useState<PacingMode>('continuous');
  const [tick, setTick] = useState('1');
  const [problem, setProblem] = useState<string | null>(null);

  // Show what the server says the session is, whenever it says so; one field at a time, so a
  // status about the pacing does not undo a teacher choice not yet sent (and the other way round).
  const serverTeacher = session?.teacher;
  const serverPacing = session?.pacing;
  const serverTick = session?.tickSeconds;
  const serverTimeout = session?.turnTimeout;
  useEffect(() => {
    if (serverTimeout !== undefined && serverTimeout !== null) setTurnTimeout(String(serverTimeout));
  }, [serverTimeout]);
  // A teacher chosen before Start is kept, and applied once connected (the server's "you" does not undo it).
  const [chosenBeforeStart, setChosenBeforeStart] = useState(false);
  const pending = useRef(false);
  pending.current = chosenBeforeStart;
  useEffect(() => {
    if (serverTeacher !== undefined && !pending.current) setTeacher(serverTeacher);
  }, [serverTeacher]);
  useEffect(() => {
    if (serverPacing !== undefined) setPacing(serverPacing);
  }, [serverPacing]);
  useEffect(() => {
    if (serverTick !== undefined) setTick(String(serverTick));
  }, [serverTick]);

  const toggleVowel = (v: Vowel) => {
    const vs = chosen;
    setVowels(vs.includes(v) ? vs.filter((x) => x !== v) : CORE_VOWELS.filter((x) => x === v || vs.includes(x)));
  };

  const applyTeacher = () => {
    const rate = Number(errorRate);
    if (teacher !== 'human' && chosen.length === 0) return setProblem('Choose at least one vowel.');
    if (!(rate >= 0 && rate <= 1)) return setProblem('The error rate is a number from 0 to 1.');
    setProblem(null);
    controller.setTeacher(teacher, chosen.length > 0 ? chosen : CORE_VOWELS, rate);
  };

  useEffect(() => {
    if (!connected || !pending.current) return;
    setChosenBeforeStart(false);
    applyTeacher();
  }, [connected]); // eslint-disable-line react-hooks/exhaustive-deps -- once, when the session is ready

  const applyPacing = () => {
    const seconds = Number(tick);
    if (!(seconds >= 0.1 && seconds <= 5)) return setProblem('The tick length is from 0.1 to 5 seconds.');
    const wait = Number(turnTimeout);
    if (!(wait >= 1 && wait <= 120)) return setProblem('The wait for a reward is from 1 to 120 seconds.');
    setProblem(null);
    controller.setPacing(pacing, seconds, wait);
  };

  return (
    <section className="card" aria-labelledby={`${ids}-title`}>
      <h2 id={`${ids}-title`}>Session</h2>
      <div className="field">
        <label htmlFor={`${ids}-teacher`}>Teacher</label>
        <select id={`${ids}-teacher`} value={teacher} onChange={(e) => {
            setTeacher(e.target.value as TeacherMode);
            if (!connected) setChosenBeforeStart(true);
          }}
          data-testid="teacher-mode"
        >
          {TEACHERS.map((t) => (
            <option key={t.mode} value={t.mode}>
              {t.text}
            </option>
          ))}
        </select>
      </div>
      {teacher !== 'human' && (
        <>
          <div className="field">
            <span className="label" id={`${ids}-vowels`}>
              Vowels
            </span>
            <div className="segmented wrap" role="group" aria-labelledby={`${ids}-vowels`}>
              {CORE_VOWELS.map((v) => (
                <button key={v} type="button" aria-pressed={chosen.includes(v)} onClick={() => toggleVowel(v)} data-testid={`vowel-${v}`}>
                  /{v}/
                </button>
              ))}
            </div>
          </div>
          <div className="field">
            <label htmlFor={`${ids}-error`}>Error rate</label>
            <input
              id={`${ids}-error`}
              type="number"
              min={0}
              max={1}
              step={0.05}
              value={errorRate}
              onChange={(e) => setErrorRate(e.target.value)}
              data-testid="error-rate"
            />
          </div>
        </>
      )}
      <button type="button" onClick={applyTeacher} disabled={!connected} data-testid="apply-teacher">
        Set teacher
      </button>
      {chosenBeforeStart && <p className="hint">Applied when you press Start teaching.</p>}

      <div className="field">
        <label htmlFor={`${ids}-pacing`}>Pacing</label>
        <select id={`${ids}-pacing`} value={pacing} onChange={(e) => setPacing(e.target.value as PacingMode)} data-testid="pacing-mode">
          <option value="continuous">continuous (a tick every tick length)</option>
          <option value="turn-taking">turn-taking (waits for your reward)</option>
        </select>
      </div>
      {pacing === 'turn-taking' && (
        <div className="field">
          <label htmlFor={`${ids}-wait`}>Wait for a reward up to (s)</label>
          <input
            id={`${ids}-wait`}
            type="number"
            min={1}
            max={120}
            step={1}
            value={turnTimeout}
            onChange={(e) => setTurnTimeout(e.target.value)}
            title="In turn-taking the robot says nothing new until you reward it, or until this time is up"
            data-testid="turn-timeout"
          />
        </div>
      )}
      <div className="field">
        <label htmlFor={`${ids}-tick`}>Tick length (s)</label>
        <input
          id={`${ids}-tick`}
          type="number"
          min={0.1}
          max={5}
          step={0.1}
          value={tick}
          onChange={(e) => setTick(e.target.value)}
          data-testid="tick-seconds"
        />
      </div>
      <button type="button" onClick={applyPacing} disabled={!connected} data-testid="apply-pacing">
        Set pacing
      </button>
      <div className="pause-row">
        <button
          type="button"
          className="secondary"
          onClick={() => controller.togglePause()}
          disabled={!connected}
          aria-pressed={session?.paused ?? false}
          aria-keyshortcuts={SHORTCUT_LABELS.pause}
          data-testid="pause"
        >
          {session?.paused ? 'Resume' : 'Pause'} <kbd>{SHORTCUT_LABELS.pause}</kbd>
        </button>
      </div>
      {problem && (
        <p className="error" role="alert">
          {problem}
        </p>
      )}
    </section>
  );
}
