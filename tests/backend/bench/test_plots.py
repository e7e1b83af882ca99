"""``babbler bench plots``: the learning-curve figures of a tiny synthetic bench JSON."""

from __future__ import annotations

import json

import numpy as np
import pytest

from babbler.bench import plots
from babbler.cli import main
from babbler.teachers.episode import worst_rise

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
TEACHERS = ["st1", "comparative", "rotated", "listener", "silent"]
LEARNERS = ["preference", "cmaes"]
CAP = 80


def _episode(run: int, steps: int | None, rng: np.random.Generator) -> dict:
    d0 = 1.0 + run
    length = CAP if steps is None else steps
    distances = d0 * np.exp(-np.linspace(0.0, 3.5 if steps else 1.0, length)) * (1 + 0.1 * rng.random(length))
    if steps is not None:
        distances[-1] = d0 / 25  # the converging utterance
    return {"run": run, "steps": steps, "d0": d0, "worst_rise": float(worst_rise(distances, d0)),
            "longest_repeat": 0, "utterances": length, "seconds": 0.01, "cpu_seconds": 0.01,
            "distances": [float(d) for d in distances]}


@pytest.fixture
def bench_json(tmp_path):
    rng = np.random.default_rng(0)
    cells = []
    for teacher in TEACHERS:
        for learner in LEARNERS:
            episodes = [_episode(0, 40, rng), _episode(1, None, rng)]
            cells.append({"learner": learner, "teacher": teacher, "dim": 3, "error": 0.2, "placement": "random",
                          "runs": 2, "mean": 40.0, "median": None, "p90": None, "failures": 1,
                          "worst_rise": max(e["worst_rise"] for e in episodes), "longest_repeat": 0,
                          "episodes": episodes})
    config = {"learners": LEARNERS, "teachers": TEACHERS, "runs": 2, "dims": [3], "errors": [0.2],
              "placements": ["random"], "seed": 0, "cap": CAP, "jobs": 1, "rise_target": 0.2}
    path = tmp_path / "bench.json"
    path.write_text(json.dumps({"config": config, "cells": cells}))
    return path


@pytest.mark.parametrize("kind", ["curves", "rise"])
def test_figure_has_one_axes_per_teacher_and_saves_a_png(bench_json, tmp_path, kind):
    fig = plots.figure(plots.load(bench_json), 3, 0.2, "random", kind)
    assert [ax.get_title() for ax in fig.axes] == TEACHERS
    assert all(len(ax.get_lines()) >= len(LEARNERS) for ax in fig.axes)
    path = tmp_path / f"{kind}.png"
    fig.savefig(path, dpi=plots.DPI)
    assert path.read_bytes()[:8] == PNG_MAGIC


def test_cli_writes_both_pngs(bench_json, tmp_path, capsys):
    out = tmp_path / "figures"
    assert main(["bench", "plots", "--json", str(bench_json), "--out", str(out)]) == 0
    names = sorted(p.name for p in out.iterdir())
    assert names == ["teachers_curves_d3_err0.2_random.png", "teachers_rise_d3_err0.2_random.png"]
    assert all((out / name).read_bytes()[:8] == PNG_MAGIC for name in names)
    assert "teachers_curves_d3_err0.2_random.png" in capsys.readouterr().out


def test_a_file_without_sequences_is_refused(bench_json, tmp_path, capsys):
    data = json.loads(bench_json.read_text())
    for row in data["cells"]:
        for episode in row["episodes"]:
            del episode["distances"]
    path = tmp_path / "no_sequences.json"
    path.write_text(json.dumps(data))
    assert main(["bench", "plots", "--json", str(path), "--out", str(tmp_path)]) == 2
    assert "--sequences" in capsys.readouterr().err


def test_held_pads_each_run_with_its_last_value():
    assert plots.held([[3.0, 2.0, 1.0], [5.0]]).tolist() == [[3.0, 2.0, 1.0], [5.0, 5.0, 5.0]]


def test_running_rise_is_the_worst_rise_of_every_prefix():
    rng = np.random.default_rng(1)
    distances = np.abs(np.cumsum(rng.normal(size=120))) + 0.1
    running = plots.running_rise(distances, 2.0)
    expected = [worst_rise(distances[:k], 2.0) for k in range(1, distances.size + 1)]
    np.testing.assert_allclose(running, expected, rtol=0, atol=1e-12)
    assert running[-1] > 0
