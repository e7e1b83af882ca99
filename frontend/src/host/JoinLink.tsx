import { useId, useRef, useState } from 'react';

interface Props {
  robotName: string;
  url: string;
  onHide: () => void;
}

/** A robot's new join link, to copy (the clipboard where the page may use it, else selected for Ctrl+C). */
export function JoinLink({ robotName, url, onHide }: Props) {
  const id = useId();
  const input = useRef<HTMLInputElement>(null);
  const [note, setNote] = useState('');

  const copy = async () => {
    input.current?.select();
    try {
      await navigator.clipboard.writeText(url);
      setNote('Copied.');
    } catch {
      setNote('Selected: press Ctrl+C to copy.');
    }
  };

  return (
    <div className="join-link" data-testid="join-link">
      <label htmlFor={id}>Join link for {robotName} (its old link no longer works)</label>
      <input id={id} ref={input} readOnly value={url} onFocus={(e) => e.currentTarget.select()} data-testid="join-link-url" />
      <div className="host-actions">
        <button type="button" className="secondary" onClick={() => void copy()}>
          Copy
        </button>
        <button type="button" className="secondary" onClick={onHide}>
          Hide
        </button>
        <span role="status" className="hint">
          {note}
        </span>
      </div>
    </div>
  );
}
