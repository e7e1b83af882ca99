import { useEffect, useState } from 'react';
import { fetchCatalog } from '../api/rest';

/**
 * The "Voice" field of a form that makes robots. Its choices are the server's voices: `voices` when
 * the form already has the catalog, else read once from `GET /api/catalog`.
 */
export function VoiceField({ id, value, onChange, testId, voices }: { id: string; value: string; onChange: (voice: string) => void; testId?: string; voices?: string[] }) {
  const [fetched, setFetched] = useState<string[]>([]);
  useEffect(() => {
    if (voices) return undefined;
    let live = true;
    fetchCatalog()
      .then((catalog) => live && setFetched(catalog.voices))
      .catch(() => undefined); // the field stays empty; creating then uses the server's default voice
    return () => {
      live = false;
    };
  }, [voices]);
  return (
    <div className="field">
      <label htmlFor={id}>Voice</label>
      <select id={id} value={value} onChange={(e) => onChange(e.target.value)} data-testid={testId}>
        {(voices ?? fetched).map((v) => (
          <option key={v} value={v}>
            {v}
          </option>
        ))}
      </select>
    </div>
  );
}
