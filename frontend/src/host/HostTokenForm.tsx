import { useId, useState, type FormEvent } from 'react';

interface Props {
  /** Why a token is asked for (refused, or required). */
  reason: string | null;
  /** Take the token; false if it cannot be one. */
  onToken: (token: string) => boolean;
}

/** Asks for the host token (what `babbler serve` prints at start). */
export function HostTokenForm({ reason, onToken }: Props) {
  const id = useId();
  const [value, setValue] = useState('');
  const [invalid, setInvalid] = useState(false);

  const submit = (e: FormEvent) => {
    e.preventDefault();
    const ok = onToken(value);
    setInvalid(!ok);
    if (ok) setValue('');
  };

  return (
    <section className="card host-token" aria-labelledby={`${id}-title`}>
      <h2 id={`${id}-title`}>Host access</h2>
      {reason !== null && (
        <p className="error" role="alert" data-testid="host-error">
          {reason}
        </p>
      )}
      <p>
        The host view shows every robot of this server. Enter the <strong>host token</strong> that <code>babbler serve</code> printed
        when it started (or open this page as <code>/?view=host#token=…</code>).
      </p>
      <form onSubmit={submit} className="host-token-form">
        <div className="field">
          <label htmlFor={id}>Host token</label>
          <input
            id={id}
            type="password"
            autoComplete="off"
            spellCheck={false}
            value={value}
            onChange={(e) => setValue(e.target.value)}
            aria-invalid={invalid}
            aria-describedby={invalid ? `${id}-invalid` : undefined}
            data-testid="host-token-input"
          />
        </div>
        <button type="submit" data-testid="host-token-submit">
          Open the host view
        </button>
      </form>
      {invalid && (
        <p className="error" id={`${id}-invalid`} role="alert">
          That cannot be a token (it is empty, has spaces, or is over 256 characters).
        </p>
      )}
    </section>
  );
}
