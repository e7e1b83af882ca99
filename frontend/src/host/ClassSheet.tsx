import { useId, useState, type FormEvent } from 'react';
import { createClass, joinUrl, type ClassRobot } from '../api/host';
import { VoiceField } from '../components/VoiceField';
import { qrMatrix } from './qr';

/** A QR code as SVG (one rectangle per dark module, a 4-module quiet zone). */
function Qr({ text, label }: { text: string; label: string }) {
  const m = qrMatrix(text);
  const side = m.size + 8;
  return (
    <svg className="qr" viewBox={`0 0 ${side} ${side}`} role="img" aria-label={label} shapeRendering="crispEdges">
      <rect width={side} height={side} fill="#fff" />
      {m.dark.map(([r, c]) => (
        <rect key={`${r}-${c}`} x={c + 4} y={r + 4} width={1} height={1} fill="#000" />
      ))}
    </svg>
  );
}

/**
 * The host makes a class in one step (names, one a line, and/or a number of robots) and gets a
 * printable sheet: one card per robot with its name, join link and QR code. The links are shown
 * once (the server keeps only their hash): print the sheet now.
 */
export function ClassSheet() {
  const ids = useId();
  const [names, setNames] = useState('');
  const [count, setCount] = useState('');
  const [voice, setVoice] = useState<string>('child');
  const [busy, setBusy] = useState(false);
  const [problem, setProblem] = useState<string | null>(null);
  const [made, setMade] = useState<ClassRobot[]>([]);

  const submit = async (e: FormEvent) => {
    e.preventDefault();
    const list = names.split('\n').map((n) => n.trim()).filter((n) => n !== '');
    const n = count.trim() === '' ? 0 : Number(count);
    if (!(Number.isInteger(n) && n >= 0 && n <= 100)) return setProblem('The number of robots is a whole number from 0 to 100.');
    if (list.length === 0 && n === 0) return setProblem('Give the students’ names (one a line) or a number of robots.');
    setBusy(true);
    setProblem(null);
    try {
      setMade(await createClass({ names: list, count: n, voice }));
    } catch (error) {
      setProblem(`The server refused: ${error instanceof Error ? error.message : String(error)}`);
    } finally {
      setBusy(false);
    }
  };

  return (
    <section className="card class-sheet" aria-labelledby={`${ids}-title`}>
      <h2 id={`${ids}-title`}>Create a class</h2>
      <form className="class-form no-print" onSubmit={(e) => void submit(e)}>
        <div className="field">
          <label htmlFor={`${ids}-names`}>Students’ names, one a line (optional)</label>
          <textarea id={`${ids}-names`} rows={4} value={names} onChange={(e) => setNames(e.target.value)} data-testid="class-names" />
        </div>
        <div className="field">
          <label htmlFor={`${ids}-count`}>Robots in all (optional: friendly names for the rest)</label>
          <input id={`${ids}-count`} type="number" min={0} max={100} value={count} onChange={(e) => setCount(e.target.value)} data-testid="class-count" />
        </div>
        <VoiceField id={`${ids}-voice`} value={voice} onChange={setVoice} />
        <button type="submit" disabled={busy} data-testid="class-create">
          Create the class
        </button>
        {problem && (
          <p className="error" role="alert">
            {problem}
          </p>
        )}
      </form>
      {made.length > 0 && (
        <>
          <p className="hint no-print" role="status">
            {made.length} robot{made.length === 1 ? '' : 's'} made. Their links are shown only now:{' '}
            <button type="button" className="secondary" onClick={() => window.print()} data-testid="class-print">
              Print the links
            </button>
          </p>
          <ul className="join-cards" data-testid="class-links">
            {made.map(({ robot, issued }) => {
              const url = joinUrl(issued, window.location.origin);
              return (
                <li key={robot.id} className="join-card">
                  <strong>{robot.name}</strong>
                  <Qr text={url} label={`QR code of ${robot.name}'s join link`} />
                  <code className="join-url">{url}</code>
                </li>
              );
            })}
          </ul>
        </>
      )}
    </section>
  );
}
