"""``babbler bench table61``: aggregation, determinism across --jobs, JSON shape, clear errors."""

from __future__ import annotations

import json
import math

import pytest

from babbler import learners
from babbler.bench import table61
from babbler.cli import main


def test_summarize_mean_over_converged_median_over_all():
    summary = table61.summarize([10, None, 20, 30])
    assert summary.runs == 4 and summary.failures == 1
    assert summary.mean == pytest.approx(20.0)
    assert summary.median == pytest.approx(25.0)       # median of 10, 20, 30, inf


def test_summarize_with_failures_in_the_majority():
    summary = table61.summarize([None, 5, None])
    assert summary.mean == 5.0 and math.isinf(summary.median) and summary.failures == 2


def test_summarize_all_failed():
    summary = table61.summarize([None, None])
    assert summary.mean is None and math.isinf(summary.median) and summary.failures == 2


def test_summarize_needs_runs():
    with pytest.raises(ValueError, match="at least one"):
        table61.summarize([])


def test_thesis_values():
    assert table61.thesis_mean(10, 0.25, "random") == 2279.45
    assert table61.thesis_mean(2, 0.0, "boundary") == 3.44
    assert table61.thesis_mean(3, 0.0, "center") is None
    assert table61.thesis_mean(2, 0.0, "face") is None
    assert len(table61.THESIS_TABLE_61) == 18


def test_rows_and_table_for_infinite_median():
    cell = table61.Cell("default", 2, 0.0, "center")
    rows = table61.cell_rows([cell], {cell: [None, None, 4]})
    assert rows == [{"learner": "default", "dim": 2, "error": 0.0, "placement": "center", "runs": 3,
                     "mean": 4.0, "median": None, "failures": 2, "thesis": 29.91}]
    text = table61.format_table(rows)
    assert ">cap" in text and "29.9" in text and "7.5x" in text


def _run(tmp_path, name, *extra):
    out = tmp_path / name
    code = main(["bench", "table61", "--runs", "3", "--dims", "2", "--placements", "center,boundary",
                 "--no-progress", "--json", str(out), *extra])
    assert code == 0
    return json.loads(out.read_text())


def test_json_shape_and_determinism_across_jobs(tmp_path, capsys):
    serial = _run(tmp_path, "serial.json", "--jobs", "1")
    parallel = _run(tmp_path, "parallel.json", "--jobs", "2")
    assert serial["cells"] == parallel["cells"]
    assert serial["config"]["runs"] == 3 and serial["config"]["learners"] == ["default"]
    cells = serial["cells"]
    assert len(cells) == 4                                  # 1 learner x 1 dim x 2 errors x 2 placements
    for cell in cells:
        assert set(cell) == {"learner", "dim", "error", "placement", "runs", "mean", "median", "failures", "thesis"}
        assert cell["runs"] == 3 and cell["dim"] == 2 and cell["thesis"] is not None
    assert {(c["error"], c["placement"]) for c in cells} == {(0.0, "center"), (0.0, "boundary"),
                                                          (0.25, "center"), (0.25, "boundary")}
    printed = capsys.readouterr().out
    assert "thesis" in printed and "speed-up" in printed


def test_seed_shifts_the_runs(tmp_path):
    first = _run(tmp_path, "a.json", "--seed", "0")
    shifted = _run(tmp_path, "b.json", "--seed", "50")
    assert first["config"]["seed"] == 0 and shifted["config"]["seed"] == 50
    assert first["cells"] != shifted["cells"]


def test_unknown_learner_is_a_clear_error(tmp_path, capsys):
    code = main(["bench", "table61", "--learner", "nosuch", "--runs", "1", "--no-progress"])
    assert code == 2
    assert "unknown learner 'nosuch'" in capsys.readouterr().err


def test_registered_but_missing_learner_is_a_clear_error(monkeypatch, capsys):
    monkeypatch.setitem(learners._REGISTRY, "ghost", "babbler.learners.ghost_not_written:Ghost")
    code = main(["bench", "table61", "--learner", "ghost", "--runs", "1", "--no-progress"])
    assert code == 2
    assert "cannot be loaded" in capsys.readouterr().err


@pytest.mark.parametrize("args", [["--runs", "0"], ["--placements", "corner"], ["--errors", "2"]])
def test_bad_arguments(args, capsys):
    assert main(["bench", "table61", "--no-progress", *args]) == 2


def test_learner_options_reach_every_episode_and_the_json(tmp_path):
    """An ablation: PBR without its corner search changes the boundary cells only
    through that option, and the config records it."""
    path = tmp_path / "ablation.json"
    assert main(["bench", "table61", "--learner", "pbr", "--runs", "4", "--dims", "5", "--errors", "0.25",
                 "--placements", "boundary", "--option", "corner_threshold=null", "--option", "model_prior=[0.4, 0.2, 0.4]",
                 "--no-progress", "--json", str(path)]) == 0
    ablation = json.loads(path.read_text())
    assert ablation["config"]["options"] == {"corner_threshold": None, "model_prior": [0.4, 0.2, 0.4]}
    expected = [table61.run_episode("pbr", 5, 0.25, "boundary", run, corner_threshold=None,
                                    model_prior=[0.4, 0.2, 0.4]).steps for run in range(4)]
    assert ablation["cells"][0]["mean"] == pytest.approx(sum(expected) / 4)


@pytest.mark.parametrize("option", ["nosuch=1", "corner_threshold=2"])
def test_options_the_learner_refuses_are_clear_errors(option, capsys):
    assert main(["bench", "table61", "--learner", "pbr", "--runs", "1", "--no-progress", "--option", option]) == 2
    assert "refuses the options" in capsys.readouterr().err


@pytest.mark.parametrize("option, message", [("corner_threshold", "KEY=VALUE"), ("corner_threshold=off", "must be JSON")])
def test_malformed_options_are_usage_errors(option, message, capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(["bench", "table61", "--runs", "1", "--no-progress", "--option", option])
    assert exit_info.value.code == 2 and message in capsys.readouterr().err
