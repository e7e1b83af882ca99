import { useCallback, useEffect, useState, useSyncExternalStore } from 'react';
import { ApiError, createRobot, getRobot, listRobots, robotListError, type Robot } from './api/rest';
import { lastRobot } from './teaching/lastrobot';
import { AccessNotice, HostViewLink, useAccess } from './components/AccessNotice';
import { Gallery } from './components/Gallery';
import { Plots } from './components/Plots';
import { ProgressStrip } from './components/ProgressStrip';
import { useVowels } from './components/useVowels';
import { RobotPanel } from './components/RobotPanel';
import { SessionPanel } from './components/SessionPanel';
import { SessionStatus } from './components/SessionStatus';
import { SoundCheck } from './components/SoundCheck';
import { StatusLine } from './components/StatusLine';
import { TeachPanel } from './components/TeachPanel';
import { TeachingController } from './teaching/controller';
import { robotFromUrl } from './diagnostics';
import { keyAction, SHORTCUT_LABELS } from './teaching/keyboard';

export function App() {
  const [controller] = useState(() => new TeachingController());
  const snap = useSyncExternalStore(controller.subscribe, controller.getSnapshot);
  const [robots, setRobots] = useState<Robot[]>([]);
  const [selectedId, setSelectedId] = useState<number | null>(null);
  const [loadError, setLoadError] = useState<string | null>(null);
  const vowels = useVowels();
  const access = useAccess();
  const [robotProblem, setRobotProblem] = useState<string | null>(null);

  const refresh = useCallback(async () => {
    try {
      const list = await listRobots();
      setRobots(list);
      setLoadError(null);
      return list;
    } catch (error) {
      setLoadError(robotListError(error));
      return [];
    }
  }, []);

  // A robot the page knows without the list (a student's own, by its token: the list may be
  // the host's only): keep it among the choices.
  const adopt = useCallback((robot: Robot) => {
    setRobots((list) => (list.some((r) => r.id === robot.id) ? list.map((r) => (r.id === robot.id ? robot : r)) : [...list, robot]));
  }, []);

  // The robot to teach when the page opens: the address's (`?robot=`), else the one this browser
  // taught last (a reload, a browser restart: its token is kept), when it still opens.
  useEffect(() => {
    void refresh().then(async (list) => {
      const wanted = robotFromUrl() ?? lastRobot.recall();
      if (wanted === null) return;
      if (!list.some((r) => r.id === wanted)) {
        try {
          adopt(await getRobot(wanted));
        } catch (error) {
          lastRobot.forget(wanted);
          // Not ours (any more): say why when the server says (e.g. "this join link … was replaced").
          if (error instanceof ApiError && error.status === 403) setRobotProblem(error.message);
          return; // not there, or not ours: the list says what there is
        }
      }
      setSelectedId((id) => id ?? wanted);
      lastRobot.remember(wanted); // a join link opened once: the browser comes back to this robot
    });
  }, [refresh, adopt]);

  // Start with no robot chosen (the first visit) makes one, with a friendly name the server picks.
  const makeRobot = useCallback(async () => {
    const robot = await createRobot({});
    adopt(robot);
    setSelectedId(robot.id);
    return robot.id;
  }, [adopt]);

  useEffect(() => () => controller.dispose(), [controller]);

  // Keyboard shortcuts (keyboard.ts): rewards, undo, pause, hold Space to talk.
  useEffect(() => {
    const onKey = (e: KeyboardEvent) => {
      const { action, preventDefault } = keyAction(e);
      if (preventDefault) e.preventDefault();
      if (action === null) return;
      switch (action.kind) {
        case 'reward':
          controller.reward(action.label, 'key');
          break;
        case 'undo':
          controller.undo();
          break;
        case 'pause':
          controller.togglePause();
          break;
        case 'replay':
          controller.replay();
          break;
        case 'talk':
          controller.talk(action.down);
          break;
      }
    };
    const release = () => controller.talk(false);
    window.addEventListener('keydown', onKey);
    window.addEventListener('keyup', onKey);
    window.addEventListener('blur', release);
    return () => {
      window.removeEventListener('keydown', onKey);
      window.removeEventListener('keyup', onKey);
      window.removeEventListener('blur', release);
    };
  }, [controller]);

  // After creating or importing a robot, Start is the next thing to press: take the focus there
  // (once React has enabled it), so the keyboard path is Tab… Enter (create), Enter (start).
  const focusStart = () => setTimeout(() => document.getElementById('start-button')?.focus(), 0);

  // The robot being taught counts its ticks live (the list was read when the page opened).
  const live = snap.lastState;
  const shown = live === null ? robots : robots.map((r) => (r.id === snap.robotId ? { ...r, ticks: live.tick + 1, contexts: live.contexts } : r));
  const selected = shown.find((r) => r.id === selectedId) ?? null;
  const teaching = shown.find((r) => r.id === snap.robotId) ?? selected;
  const onSelect = (id: number | null) => {
    setSelectedId(id);
    if (id !== null) lastRobot.remember(id);
    if (id !== snap.robotId && snap.connection.state !== 'idle' && snap.connection.state !== 'closed') controller.stop();
  };

  return (
    <>
      <header className="header">
        <h1>Babbler</h1>
        <StatusLine />
        <HostViewLink access={access} robotId={selectedId ?? robotFromUrl()} />
        <SessionStatus snap={snap} />
      </header>
      <main className="main">
        <AccessNotice access={access} />
        {robotProblem && (
          <p className="card access-notice error" role="alert" data-testid="robot-problem">
            {robotProblem}
          </p>
        )}
        <div className="stage">
          <TeachPanel
            controller={controller}
            snap={snap}
            robotName={teaching?.name ?? null}
            voice={snap.welcome?.voice ?? teaching?.voice ?? 'child'}
            onStart={() => void controller.start(selected === null ? makeRobot : selected.id)}
            hasRobot={selected !== null}
          />
          <div className="charts">
            <ProgressStrip controller={controller} vowels={vowels} version={snap.seriesVersion} />
            <Plots
              series={controller.series}
              version={snap.seriesVersion}
              voice={snap.welcome?.voice ?? teaching?.voice ?? 'man'}
              active={snap.lastState !== null}
            />
          </div>
        </div>
        <div className="setup">
          <RobotPanel
            robots={shown}
            selectedId={selectedId}
            onSelect={onSelect}
            onRefresh={refresh}
            loadError={loadError}
            onAdopt={adopt}
            onReady={focusStart}
          />
          <SessionPanel controller={controller} snap={snap} vowels={vowels?.core ?? []} />
          <Gallery controller={controller} robotId={snap.robotId ?? selectedId} />
          <section className="card" aria-labelledby="help-title">
            <h2 id="help-title">How to teach</h2>
            <p>
              The robot babbles a vowel; you answer with <strong>Good</strong>, <strong>None</strong> or <strong>Bad</strong>.
              It never hears the right answer, only your rewards, and its sounds drift toward the vowels you like.
            </p>
            <ul className="keys">
              <li>
                <kbd>{SHORTCUT_LABELS.good}</kbd> <kbd>{SHORTCUT_LABELS.none}</kbd> <kbd>{SHORTCUT_LABELS.bad}</kbd> reward the
                utterance you just heard
              </li>
              <li>
                <kbd>{SHORTCUT_LABELS.undo}</kbd> or <kbd>Ctrl+Z</kbd> undo the last reward
              </li>
              <li>
                hold <kbd>{SHORTCUT_LABELS.talk}</kbd> to talk (push-to-talk); <kbd>Enter</kbd> presses a focused button
              </li>
              <li>
                <kbd>{SHORTCUT_LABELS.pause}</kbd> pause or resume
              </li>
              <li>
                <kbd>{SHORTCUT_LABELS.replay}</kbd> replay the last utterance (a reward then goes to it)
              </li>
            </ul>
          </section>
          <SoundCheck />
        </div>
      </main>
    </>
  );
}
