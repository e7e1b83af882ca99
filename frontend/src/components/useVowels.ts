import { useEffect, useState } from 'react';
import { vowelTable, type VowelTable } from '../api/rest';

/** The vowel table (fetched once per page), null until it is in. */
export function useVowels(): VowelTable | null {
  const [table, setTable] = useState<VowelTable | null>(null);
  useEffect(() => {
    let live = true;
    vowelTable().then(
      (t) => live && setTable(t),
      () => undefined, // the charts report a missing table
    );
    return () => {
      live = false;
    };
  }, []);
  return table;
}

/** `/ɑ/` for `a`, from the table (the key itself until it is in). */
export function ipaOf(table: VowelTable | null): (vowel: string) => string {
  return (vowel) => table?.vowels[vowel]?.ipa ?? vowel;
}
