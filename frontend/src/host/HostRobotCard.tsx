import { memo, useCallback, useId, useState } from 'react';
import { LivePlot } from '../components/LivePlot';
import type { BoardRobot } from './board';
import { robotStatus, teacherText } from './board';
import { curveFigure, curveSeries, curveSummary } from './curve';
import { JoinLink } from './JoinLink';

interface Props {
  entry: BoardRobot;
  /** Load plotly and draw the curve. */
  drawCurve: boolean;
  /** A new token for the robot; resolves with its full join link. */
  onIssue: (robotId: number) => Promise<string>;
  /** Delete the robot (after the person confirmed). */
  onDelete: (robotId: number) => Promise<void>;
}

const REWARD_TEXT = { good: 'Good', none: 'None', bad: 'Bad' } as const;

function signed(n: number): string {
  return n > 0 ? `+${n}` : String(n);
}

function message(error: unknown): string {
  return error instanceof Error ? error.message : String(error);
}

/** One robot on the projector: who it is, whether it is live, what it has learned, its curve, the host's actions. */
export const HostRobotCard = memo(function HostRobotCard({ entry, drawCurve, onIssue, onDelete }: Props) {
  const ids = useId();
  const { robot, lastReward } = entry;
  const [link, setLink] = useState<string | null>(null);
  const [problem, setProblem] = useState<string | null>(null);
  const [busy, setBusy] = useState(false);
  const series = curveSeries(robot.curve);
  const build = useCallback(() => curveFigure(curveSeries(robot.curve)), [robot.curve]);
  const status = robotStatus(robot);
  const teacher = teacherText(robot);

  const issue = async () => {
    if (!window.confirm(`Replace ${robot.name}'s join link? The link the student has now stops working.`)) return;
    setBusy(true);
    setProblem(null);
    try {
      setLink(await onIssue(robot.id));
    } catch (error) {
      setProblem(`No new link: ${message(error)}`);
    } finally {
      setBusy(false);
    }
  };

  const remove = async () => {
    if (!window.confirm(`Delete ${robot.name} (robot ${robot.id}) and everything it has learned? This cannot be undone.`)) return;
    setBusy(true);
    setProblem(null);
    try {
      await onDelete(robot.id);
    } catch (error) {
      setProblem(`Not deleted: ${message(error)}`);
      setBusy(false);
    }
  };

  return (
    <article className={`card host-robot ${robot.live ? 'is-live' : 'is-idle'}`} aria-labelledby={`${ids}-name`} data-testid={`host-robot-${robot.id}`}>
      <header className="host-robot-head">
        <h2 id={`${ids}-name`} data-testid="host-robot-name">
          {robot.name}
        </h2>
        <span className={`badge badge-${robot.live ? (robot.paused ? 'paused' : 'live') : 'idle'}`} data-testid="host-robot-status">
          {status}
        </span>
      </header>
      <p className="host-meta">
        #{robot.id} · {robot.voice} voice · {robot.learner}
        {teacher !== null && <> · taught by {teacher}</>}
      </p>
      <dl className="host-stats">
        <div>
          <dt>Ticks</dt>
          <dd data-testid="host-robot-ticks">{robot.ticks}</dd>
        </div>
        <div>
          <dt>Contexts</dt>
          <dd data-testid="host-robot-contexts">{robot.contexts}</dd>
        </div>
        <div>
          <dt>Last reward</dt>
          <dd className={lastReward === null ? '' : `reward-text-${lastReward}`} data-testid="host-robot-last-reward">
            {lastReward === null ? '—' : REWARD_TEXT[lastReward]}
          </dd>
        </div>
        <div>
          <dt>Balance</dt>
          <dd title={`${robot.rewards.good ?? 0} good, ${robot.rewards.none ?? 0} none, ${robot.rewards.bad ?? 0} bad`}>{signed(robot.reward_balance)}</dd>
        </div>
      </dl>
      <div className="host-curve">
        <LivePlot id={`host-curve-${robot.id}`} build={build} version={entry.version} label={`${robot.name}: ${curveSummary(series)}`} load={drawCurve} />
      </div>
      <div className="host-actions">
        <button type="button" className="secondary" onClick={() => void issue()} disabled={busy} data-testid="host-issue-token">
          New join link
        </button>
        <button type="button" className="secondary danger" onClick={() => void remove()} disabled={busy} data-testid="host-delete">
          Delete
        </button>
      </div>
      {link !== null && <JoinLink robotName={robot.name} url={link} onHide={() => setLink(null)} />}
      {problem !== null && (
        <p className="error" role="alert">
          {problem}
        </p>
      )}
    </article>
  );
});
