"""``babbler bench contexts`` on a small matrix: the synthesizer's voices, two vowels."""

import json
from pathlib import Path

from babbler.cli import main


def test_the_bench_reports_repeats_pairs_and_held_vowels(tmp_path: Path, capsys) -> None:
    out = tmp_path / "contexts.json"
    assert main(["bench", "contexts", "--sources", "man,woman", "--vowels", "a,i", "--takes", "2", "--held", "1.5",
                 "--no-progress", "--json", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "speaker man" in printed and "held vowel" in printed
    document = json.loads(out.read_text())
    result = document["results"]["voiced-envelope"]
    assert set(result["speaker"]) == {"man", "woman"} and set(result["sex"]) == {"male", "female"}
    assert result["speaker"]["man"]["all_repeats"]["n"] == 2  # one repeat per vowel
    assert result["speaker"]["man"]["apart"]["n"] == 4
    assert set(result["held"]) == {"man/a", "man/i", "woman/a", "woman/i"}
    assert all(count >= 1 for count in result["held"].values())
    assert document["config"]["targets"] == {"same": 0.9, "apart": 0.95, "held_contexts": 1}
