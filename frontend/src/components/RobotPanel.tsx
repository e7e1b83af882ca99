import { useEffect, useId, useRef, useState, type FormEvent } from 'react';
import { VoiceField } from './VoiceField';
import { brainUrl, createRobot, deleteRobot, fetchCatalog, historyCsvUrl, importBrain, isConflict, type Robot } from '../api/rest';

interface Props {
  robots: Robot[];
  selectedId: number | null;
  onSelect: (id: number | null) => void;
  /** Reload the list; resolves with it. */
  onRefresh: () => Promise<Robot[]>;
  loadError: string | null;
  /** A robot was created or imported: keep it among the choices, even if the list is not ours to read. */
  onAdopt?: (robot: Robot) => void;
  /** A robot was created or imported (and chosen): the page moves the focus to Start. */
  onReady?: () => void;
}

function text(error: unknown): string {
  return error instanceof Error ? error.message : String(error);
}

/** Choose a robot, create one (name, learner, voice), import or export a brain. */
export function RobotPanel({ robots, selectedId, onSelect, onRefresh, loadError, onAdopt, onReady }: Props) {
  const ids = useId();
  const [name, setName] = useState('');
  // The learners and voices come from the server's registries (GET /api/catalog), the first of each chosen.
  const [choices, setChoices] = useState<{ learners: string[]; voices: string[] }>({ learners: [], voices: [] });
  const [learner, setLearner] = useState<string>('');
  const [voice, setVoice] = useState<string>('');
  const [busy, setBusy] = useState(false);
  const [message, setMessage] = useState<{ ok: boolean; text: string } | null>(null);
  const fileRef = useRef<HTMLInputElement>(null);
  const selected = robots.find((r) => r.id === selectedId) ?? null;

  useEffect(() => {
    let live = true;
    fetchCatalog()
      .then((catalog) => {
        if (!live) return;
        setChoices({ learners: catalog.learners, voices: catalog.voices });
        setLearner((l) => l || catalog.learners[0]);
        setVoice((v) => v || catalog.voices[0]);
      })
      .catch((error: unknown) => live && setMessage({ ok: false, text: `The server's lists are missing: ${text(error)}` }));
    return () => {
      live = false;
    };
  }, []);

  const create = async (e: FormEvent) => {
    e.preventDefault();
    const trimmed = name.trim();
    setBusy(true);
    try {
      // Before the catalog arrives the choices are empty: the server's own defaults apply (a fast
      // keyboard user can press Create before GET /api/catalog answers).
      const robot = await createRobot({
        ...(trimmed === '' ? {} : { name: trimmed }),
        ...(learner === '' ? {} : { learner }),
        ...(voice === '' ? {} : { voice }),
      });
      await onRefresh();
      onAdopt?.(robot);
      onSelect(robot.id);
      setName('');
      setMessage({ ok: true, text: `Created ${robot.name} (robot ${robot.id}, ${robot.learner}, ${robot.voice}).` });
      onReady?.();
    } catch (error) {
      setMessage({ ok: false, text: `The server refused: ${text(error)}` });
    } finally {
      setBusy(false);
    }
  };

  // A brain file whose robot's name is taken (a re-import): it waits here for a new name.
  const [renaming, setRenaming] = useState<{ file: File; name: string } | null>(null);

  const upload = async (file: File | undefined = fileRef.current?.files?.[0], as: string | null = null) => {
    if (file === undefined) return;
    setBusy(true);
    try {
      const robot = await importBrain(file, as);
      setRenaming(null);
      await onRefresh();
      onAdopt?.(robot);
      onSelect(robot.id);
      setMessage({ ok: true, text: `Imported ${robot.name} as robot ${robot.id}.` });
      onReady?.();
    } catch (error) {
      if (isConflict(error) && /exists already/.test(text(error))) {
        setRenaming({ file, name: as ?? '' });
        setMessage({ ok: false, text: `${text(error)}: give the imported robot a new name.` });
      } else setMessage({ ok: false, text: `Import failed: ${text(error)}` });
    } finally {
      setBusy(false);
      if (fileRef.current) fileRef.current.value = '';
    }
  };

  const remove = async () => {
    if (selected === null || !window.confirm(`Delete ${selected.name} and everything it has learned?`)) return;
    setBusy(true);
    try {
      await deleteRobot(selected.id);
      onSelect(null);
      await onRefresh();
      setMessage({ ok: true, text: `Deleted ${selected.name}.` });
    } catch (error) {
      setMessage({ ok: false, text: `Delete failed: ${text(error)}` });
    } finally {
      setBusy(false);
    }
  };

  return (
    <section className="card" aria-labelledby={`${ids}-title`}>
      <h2 id={`${ids}-title`}>Robot</h2>
      <p className="hint">Optional: Start teaching makes a robot for you. Here you choose another, name a new one, or move one between computers.</p>
      <div className="field">
        <label htmlFor={`${ids}-pick`}>Teach</label>
        <select
          id={`${ids}-pick`}
          value={selectedId ?? ''}
          onChange={(e) => onSelect(e.target.value === '' ? null : Number(e.target.value))}
          data-testid="robot-select"
        >
          <option value="">{robots.length === 0 ? '(no robots yet: create one below)' : '(choose a robot)'}</option>
          {robots.map((r) => (
            <option key={r.id} value={r.id}>
              {r.name} — {r.learner}, {r.voice}, {r.ticks} ticks
            </option>
          ))}
        </select>
      </div>
      {loadError && (
        <p className="error" role="alert">
          Could not load the robots: {loadError}
        </p>
      )}
      <form className="create" onSubmit={(e) => void create(e)} aria-label="Create a robot">
        <div className="field">
          <label htmlFor={`${ids}-name`}>Name (unique)</label>
          <input
            id={`${ids}-name`}
            value={name}
            maxLength={80}
            onChange={(e) => setName(e.target.value)}
            placeholder="optional: a friendly one is picked"
            autoComplete="off"
            data-testid="robot-name"
          />
        </div>
        <div className="field">
          <label htmlFor={`${ids}-learner`}>Learner</label>
          <select id={`${ids}-learner`} value={learner} onChange={(e) => setLearner(e.target.value)} data-testid="robot-learner">
            {choices.learners.map((l) => (
              <option key={l} value={l}>
                {l}
              </option>
            ))}
          </select>
        </div>
        <VoiceField id={`${ids}-voice`} value={voice} onChange={setVoice} testId="robot-voice" voices={choices.voices} />
        <button type="submit" disabled={busy} data-testid="create-robot">
          Create robot
        </button>
      </form>
      <div className="brain-row">
        {selected !== null ? (
          <>
            <a className="button-link" href={brainUrl(selected.id)} download data-testid="export-brain">
              Export brain
            </a>
            <a className="button-link" href={historyCsvUrl(selected.id)} download data-testid="history-csv">
              History (CSV)
            </a>
          </>
        ) : (
          <span className="button-link disabled" aria-disabled="true">
            Export brain
          </span>
        )}
        <button type="button" className="secondary" onClick={() => fileRef.current?.click()} disabled={busy}>
          Import brain…
        </button>
        <input
          ref={fileRef}
          type="file"
          hidden
          aria-label="Brain file to import"
          onChange={() => void upload()}
          data-testid="import-brain"
        />
        <button type="button" className="secondary danger" onClick={() => void remove()} disabled={selected === null || busy}>
          Delete robot
        </button>
      </div>
      {renaming && (
        <form
          className="rename"
          aria-label="Name the imported robot"
          onSubmit={(e) => {
            e.preventDefault();
            if (renaming.name.trim() !== '') void upload(renaming.file, renaming.name.trim());
          }}
        >
          <div className="field">
            <label htmlFor={`${ids}-rename`}>New name for the imported robot</label>
            <input
              id={`${ids}-rename`}
              value={renaming.name}
              maxLength={80}
              autoComplete="off"
              onChange={(e) => setRenaming({ ...renaming, name: e.target.value })}
              data-testid="import-name"
            />
          </div>
          <button type="submit" disabled={busy || renaming.name.trim() === ''} data-testid="import-as">
            Import
          </button>
          <button type="button" className="secondary" onClick={() => setRenaming(null)}>
            Cancel
          </button>
        </form>
      )}
      {message && (
        <p className={message.ok ? 'ok' : 'error'} role={message.ok ? 'status' : 'alert'} data-testid="robot-message">
          {message.text}
        </p>
      )}
    </section>
  );
}
