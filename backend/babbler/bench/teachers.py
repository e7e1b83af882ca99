"""``babbler bench teachers``: every learner under every teacher of the family.

For every learner (:func:`babbler.learners.names`) x teacher
(:func:`babbler.teachers.family.names`) x dimension x label error rate x target placement,
runs episodes ``seed .. seed + runs - 1`` of :func:`babbler.teachers.run_teacher_episode`.
Seeding pairs every learner and teacher of a (dimension, placement, run) on the same target,
start and noise draws (see :mod:`babbler.teachers.episode`).

A run converges at the first utterance whose distance in the teacher's own metric is
``<= D0 / 20`` (``D0``: the start point's distance in that metric); reaching ``--cap``
utterances is a failure. Per run it records the steps, the worst *rise* (the largest
increase of the rolling median, window 10, of the utterances' distances over a stretch of
at least 30 steps, as a fraction of ``D0``; the issue's target is never above 0.2) and the
longest run of utterances sounding the same as the one before (``|ΔD| < 1e-9``) not begun by
a Good. Per cell it prints the mean steps over converged runs, the median and 90th
percentile over all runs (a failure counts as +inf), the failures, the worst rise and the
longest repeat, and writes them with every run to ``--json``. The wall and processor time
of every episode are measured, and the wall time of the same matrix at 100 runs per cell on
``--jobs`` idle cores is projected from the processor time.
Episodes are independent and fully seeded, so the numbers do not depend on ``--jobs``.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from babbler import learners
from babbler.bench._common import map_unordered
from babbler.bench.table61 import _check_learner, _format_number, _parse_list, summarize
from babbler.paths import REPO_ROOT
from babbler.teachers import family
from babbler.teachers.episode import DEFAULT_CAP, PLACEMENTS, run_teacher_episode

DEFAULT_DIMS = (5, 10)
DEFAULT_ERRORS = (0.0, 0.2)
DEFAULT_PLACEMENTS = ("random", "outer")
DEFAULT_JSON = REPO_ROOT / "results" / "teachers.json"
PROJECTED_RUNS = 100
RUNS_PER_TASK = 5
RISE_TARGET = 0.2
MAX_LISTENER_DIM = 10


@dataclass(frozen=True)
class Cell:
    """One configuration of the matrix."""

    learner: str
    teacher: str
    dim: int
    error: float
    placement: str


@dataclass(frozen=True)
class Run:
    """What one episode left: ``steps`` (None: failure), ``d0``, ``worst_rise``, ``longest_repeat``, the
    ``utterances`` made, ``seconds`` of wall and ``cpu_seconds`` of processor time, and the per-utterance
    ``distances`` when asked for."""

    run: int
    steps: int | None
    d0: float
    worst_rise: float
    longest_repeat: int
    utterances: int
    seconds: float
    cpu_seconds: float
    distances: list[float] | None = None


Task = tuple[Cell, tuple[int, ...], int, bool]


def _run_task(task: Task) -> tuple[Cell, list[Run]]:
    cell, runs, cap, keep_sequences = task
    done = []
    for run in runs:
        began, began_cpu = time.perf_counter(), time.process_time()
        episode = run_teacher_episode(cell.learner, cell.teacher, cell.dim, cell.error, cell.placement, run, cap)
        seconds, cpu_seconds = time.perf_counter() - began, time.process_time() - began_cpu
        distances = [float(f"{d:.6g}") for d in episode.distances] if keep_sequences else None
        # Rounded so that a 100-run matrix stays a readable file; the printed summaries keep 3 decimals.
        done.append(Run(run, episode.steps, float(f"{episode.d0:.6g}"), round(episode.worst_rise, 4),
                        episode.longest_repeat, len(episode.distances), round(seconds, 4), round(cpu_seconds, 4),
                        distances))
    return cell, done


def _cost_order(cell: Cell) -> tuple:
    # Listener cells and high dimensions first, so the last tasks to finish are short ones.
    return (cell.teacher != "listener", -cell.dim, -cell.error)


def run_matrix(cells: Sequence[Cell], runs: Sequence[int], cap: int = DEFAULT_CAP, jobs: int = 1,
               progress: bool = True, keep_sequences: bool = False) -> dict[Cell, list[Run]]:
    """The runs of every cell, in run order; ``jobs`` worker processes (1 = in-process)."""
    from tqdm import tqdm

    tasks = [(cell, tuple(runs[i:i + RUNS_PER_TASK]), cap, keep_sequences)
             for cell in sorted(cells, key=_cost_order) for i in range(0, len(runs), RUNS_PER_TASK)]
    results: dict[Cell, dict[int, Run]] = {cell: {} for cell in cells}
    with tqdm(total=len(cells) * len(runs), desc="teachers", unit="ep", file=sys.stderr,
              disable=not progress) as bar:
        def collect(done: tuple[Cell, list[Run]]) -> None:
            cell, finished = done
            results[cell].update((r.run, r) for r in finished)
            bar.update(len(finished))

        for done in map_unordered(_run_task, tasks, jobs):
            collect(done)
    return {cell: [by_run[run] for run in runs] for cell, by_run in results.items()}


def _finite_or_none(value: float) -> float | None:
    return None if math.isinf(value) else value


def cell_row(cell: Cell, runs: Sequence[Run]) -> dict[str, Any]:
    """The JSON row of a cell: its configuration, the summary and every run."""
    steps = [r.steps for r in runs]
    summary = summarize(steps)
    p90 = float(np.percentile([math.inf if s is None else float(s) for s in steps], 90, method="higher"))
    return {
        "learner": cell.learner, "teacher": cell.teacher, "dim": cell.dim, "error": cell.error,
        "placement": cell.placement, "runs": summary.runs, "mean": summary.mean,
        "median": _finite_or_none(summary.median), "p90": _finite_or_none(p90), "failures": summary.failures,
        "worst_rise": max(r.worst_rise for r in runs), "longest_repeat": max(r.longest_repeat for r in runs),
        "seconds_per_episode": float(np.mean([r.seconds for r in runs])),
        "cpu_seconds_per_episode": float(np.mean([r.cpu_seconds for r in runs])),
        "ms_per_utterance": 1000.0 * sum(r.cpu_seconds for r in runs) / sum(r.utterances for r in runs),
        "episodes": [{key: value for key, value in vars(r).items() if value is not None or key == "steps"}
                     for r in runs],
    }


def format_table(rows: Sequence[dict[str, Any]]) -> str:
    """The printed table, one line per cell (rows as :func:`cell_row` makes them)."""
    header = (f"{'learner':<10} {'teacher':<12} {'d':>3} {'err':>5} {'placement':<9} {'mean':>8} {'median':>8} "
              f"{'p90':>8} {'F':>4} {'rise':>6} {'rep':>5} {'cpu s':>7}")
    lines = [header, "-" * len(header)]
    for row in rows:
        median = math.inf if row["median"] is None else row["median"]
        p90 = math.inf if row["p90"] is None else row["p90"]
        flag = "!" if row["worst_rise"] > RISE_TARGET else " "
        lines.append(f"{row['learner']:<10} {row['teacher']:<12} {row['dim']:>3} {row['error']:>5.2f} "
                     f"{row['placement']:<9} {_format_number(row['mean']):>8} {_format_number(median):>8} "
                     f"{_format_number(p90):>8} {row['failures']:>4} {row['worst_rise']:>5.2f}{flag} "
                     f"{row['longest_repeat']:>5} {row['cpu_seconds_per_episode']:>7.3f}")
    return "\n".join(lines)


def projected_seconds(rows: Sequence[dict[str, Any]], jobs: int, runs: int = PROJECTED_RUNS) -> float:
    """Wall time of the same cells at ``runs`` runs each on ``jobs`` idle cores, from the processor time per episode
    (wall time on a shared machine would count the other users' load too)."""
    return sum(row["cpu_seconds_per_episode"] for row in rows) * runs / max(1, jobs)


def teacher_costs(rows: Sequence[dict[str, Any]]) -> dict[str, float]:
    """Processor milliseconds per utterance (learner and teacher together) of each teacher, over all its runs."""
    seconds: dict[str, float] = {}
    utterances: dict[str, int] = {}
    for row in rows:
        seconds[row["teacher"]] = seconds.get(row["teacher"], 0.0) + sum(e["cpu_seconds"] for e in row["episodes"])
        utterances[row["teacher"]] = utterances.get(row["teacher"], 0) + sum(e["utterances"] for e in row["episodes"])
    return {name: 1000.0 * seconds[name] / utterances[name] for name in seconds}


def _names(text: str, known: Sequence[str], what: str) -> list[str]:
    chosen = _parse_list(text, str, what)
    unknown = [name for name in chosen if name not in known]
    if unknown:
        raise argparse.ArgumentTypeError(f"unknown {what[2:]} {', '.join(unknown)}; choose from {', '.join(known)}")
    return chosen


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser("teachers", help="every learner under every teacher of the family",
                                   description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--learners", type=lambda t: _names(t, learners.names(), "--learners"), default=None,
                        help="comma-separated learners (default: every registered one)")
    parser.add_argument("--teachers", type=lambda t: _names(t, family.names(), "--teachers"), default=None,
                        help=f"comma-separated teachers (default: all, {','.join(family.names())})")
    parser.add_argument("--dims", type=lambda t: _parse_list(t, int, "--dims"), default=list(DEFAULT_DIMS),
                        help="comma-separated dimensions (default 5,10)")
    parser.add_argument("--errors", type=lambda t: _parse_list(t, float, "--errors"), default=list(DEFAULT_ERRORS),
                        help="comma-separated label error rates (default 0,0.2)")
    parser.add_argument("--placements", type=lambda t: _names(t, tuple(PLACEMENTS), "--placements"),
                        default=list(DEFAULT_PLACEMENTS),
                        help="comma-separated target placements (default random,outer)")
    parser.add_argument("--runs", type=int, default=100, help="episodes per cell (default 100)")
    parser.add_argument("--cap", type=int, default=DEFAULT_CAP,
                        help=f"utterance cap per episode (default {DEFAULT_CAP})")
    parser.add_argument("--jobs", type=int, default=os.cpu_count() or 1, help="worker processes (default: cores)")
    parser.add_argument("--seed", type=int, default=0, help="first run index; runs are seed..seed+runs-1 (default 0)")
    parser.add_argument("--json", type=Path, default=DEFAULT_JSON, metavar="PATH",
                        help="write the cells, runs and config here (default results/teachers.json)")
    parser.add_argument("--sequences", action="store_true", help="also write every run's per-utterance distances")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from babbler.cli import UsageError

    names = args.learners or list(learners.names())
    teachers = args.teachers or list(family.names())
    if args.runs < 1 or args.jobs < 1 or args.cap < 1 or args.seed < 0:
        raise UsageError("--runs, --jobs and --cap must be >= 1 and --seed >= 0")
    if any(d < 1 for d in args.dims) or any(not 0.0 <= e <= 1.0 for e in args.errors):
        raise UsageError("--dims must be >= 1 and --errors in [0, 1]")
    if "listener" in teachers and max(args.dims) > MAX_LISTENER_DIM:
        raise UsageError(f"the listener's box has at most {MAX_LISTENER_DIM} dimensions (the HL controls)")
    for name in names:
        _check_learner(name)

    cells = [Cell(learner, teacher, dim, float(error), placement) for learner in names for teacher in teachers
             for dim in args.dims for error in args.errors for placement in args.placements]
    runs = list(range(args.seed, args.seed + args.runs))
    began = time.perf_counter()
    results = run_matrix(cells, runs, args.cap, args.jobs, progress=not args.no_progress,
                         keep_sequences=args.sequences)
    seconds = time.perf_counter() - began
    rows = [cell_row(cell, results[cell]) for cell in cells]
    print(format_table(rows))
    projected = projected_seconds(rows, args.jobs)
    print(f"{len(cells) * len(runs)} episodes in {seconds:.1f} s with {args.jobs} job(s); "
          f"the same cells at {PROJECTED_RUNS} runs: about {projected / 60:.1f} min on {args.jobs} idle core(s)")
    costs = teacher_costs(rows)
    print("processor ms per utterance by teacher: " + ", ".join(f"{name} {cost:.2f}" for name, cost in costs.items()))
    config = {"learners": names, "teachers": teachers, "runs": args.runs, "dims": args.dims, "errors": args.errors,
              "placements": args.placements, "seed": args.seed, "cap": args.cap, "jobs": args.jobs,
              "seconds": round(seconds, 1), "projected_seconds_at_100_runs": round(projected, 1),
              "rise_target": RISE_TARGET, "ms_per_utterance_by_teacher": costs}
    args.json.parent.mkdir(parents=True, exist_ok=True)
    args.json.write_text(json.dumps({"config": config, "cells": rows}, indent=1) + "\n")
    return 0
