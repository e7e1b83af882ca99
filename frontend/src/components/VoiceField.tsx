import { VOICES } from '../api/rest';

/** The "Voice" field of a form that makes robots (man, woman, child). */
export function VoiceField({ id, value, onChange, testId }: { id: string; value: string; onChange: (voice: string) => void; testId?: string }) {
  return (
    <div className="field">
      <label htmlFor={id}>Voice</label>
      <select id={id} value={value} onChange={(e) => onChange(e.target.value)} data-testid={testId}>
        {VOICES.map((v) => (
          <option key={v} value={v}>
            {v}
          </option>
        ))}
      </select>
    </div>
  );
}
