"""``babbler bench table61``: the thesis's Table 6.1 grid under the ST-1 teacher.

For every learner × dimension × error rate × target placement, runs ST-1 episodes
(:func:`babbler.teachers.run_episode`, runs ``seed .. seed + runs - 1``) and reports
the mean steps over converged runs, the median over all runs (a failure, i.e. reaching
the cap, counts as +inf), the failures, and Joshi (2003) Table 6.1's mean beside it.
Episodes are independent and fully seeded, so the numbers do not depend on ``--jobs``.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from babbler import learners
from babbler.bench._common import map_unordered
from babbler.teachers import DEFAULT_CAP, PLACEMENT_CODES, TABLE_PLACEMENTS, run_episode

# Joshi (2003), Table 6.1: average steps to a 20-fold distance reduction, (dim, error, placement) -> mean.
THESIS_TABLE_61: dict[tuple[int, float, str], float] = {
    (2, 0.0, "center"): 29.91, (2, 0.0, "boundary"): 3.44, (2, 0.0, "random"): 54.48,
    (2, 0.25, "center"): 35.24, (2, 0.25, "boundary"): 3.84, (2, 0.25, "random"): 44.32,
    (5, 0.0, "center"): 257.37, (5, 0.0, "boundary"): 55.66, (5, 0.0, "random"): 319.18,
    (5, 0.25, "center"): 303.49, (5, 0.25, "boundary"): 50.12, (5, 0.25, "random"): 856.04,
    (10, 0.0, "center"): 1248.22, (10, 0.0, "boundary"): 445.27, (10, 0.0, "random"): 1089.82,
    (10, 0.25, "center"): 1844.08, (10, 0.25, "boundary"): 717.64, (10, 0.25, "random"): 2279.45,
}
RUNS_PER_TASK = 5


@dataclass(frozen=True)
class Cell:
    """One configuration of the grid."""

    learner: str
    dim: int
    error: float
    placement: str


@dataclass(frozen=True)
class Summary:
    """Aggregate of one cell: ``mean`` over converged runs (None if none), ``median`` over all (inf if failures dominate)."""

    runs: int
    mean: float | None
    median: float
    failures: int


def summarize(steps: Sequence[int | None]) -> Summary:
    """Aggregate episode step counts (None = failure) into a :class:`Summary`."""
    if len(steps) == 0:
        raise ValueError("summarize needs at least one run")
    converged = [s for s in steps if s is not None]
    mean = float(np.mean(converged)) if converged else None
    median = float(np.median([math.inf if s is None else float(s) for s in steps]))
    return Summary(len(steps), mean, median, len(steps) - len(converged))


def thesis_mean(dim: int, error: float, placement: str) -> float | None:
    """Table 6.1's mean for the configuration, or None where the thesis has no such cell."""
    return THESIS_TABLE_61.get((dim, round(float(error), 6), placement))


Task = tuple[Cell, tuple[int, ...], int, dict[str, Any]]


def _run_task(task: Task) -> tuple[Cell, list[tuple[int, int | None]]]:
    cell, runs, cap, options = task
    return cell, [(run, run_episode(cell.learner, cell.dim, cell.error, cell.placement, run, cap, **options).steps)
                  for run in runs]


def _tasks(cells: Iterable[Cell], runs: Sequence[int], cap: int, options: dict[str, Any]) -> list[Task]:
    # Expensive cells first (high dim, noisy), so the last tasks to finish are short ones.
    ordered = sorted(cells, key=lambda c: (-c.dim, -c.error))
    return [(cell, tuple(runs[i:i + RUNS_PER_TASK]), cap, options)
            for cell in ordered for i in range(0, len(runs), RUNS_PER_TASK)]


def run_grid(cells: Sequence[Cell], runs: Sequence[int], cap: int = DEFAULT_CAP, jobs: int = 1,
             progress: bool = True, options: dict[str, Any] | None = None) -> dict[Cell, list[int | None]]:
    """Episode step counts per cell, in run order; ``jobs`` worker processes (1 = in-process);
    ``options``: keyword options for every learner (e.g. an ablation of the default learner)."""
    from tqdm import tqdm

    tasks = _tasks(cells, runs, cap, dict(options or {}))
    results: dict[Cell, dict[int, int | None]] = {cell: {} for cell in cells}
    with tqdm(total=len(cells) * len(runs), desc="table61", unit="ep", file=sys.stderr, disable=not progress) as bar:
        def collect(done: tuple[Cell, list[tuple[int, int | None]]]) -> None:
            cell, steps = done
            results[cell].update(steps)
            bar.update(len(steps))

        for done in map_unordered(_run_task, tasks, jobs):
            collect(done)
    return {cell: [by_run[run] for run in runs] for cell, by_run in results.items()}


def _format_number(value: float | None) -> str:
    if value is None:
        return "-"
    if math.isinf(value):
        return ">cap"
    return f"{value:.1f}"


def format_table(rows: Sequence[dict[str, Any]]) -> str:
    """The printed table: one line per cell (rows as in the JSON ``cells``)."""
    header = f"{'learner':<10} {'d':>3} {'err':>5} {'placement':<9} {'mean':>9} {'median':>8} {'F':>4} " \
             f"{'thesis':>9} {'speed-up':>9}"
    lines = [header, "-" * len(header)]
    for row in rows:
        speedup = "-" if row["mean"] is None or row["thesis"] is None else f"{row['thesis'] / row['mean']:.1f}x"
        median = math.inf if row["median"] is None else row["median"]
        lines.append(f"{row['learner']:<10} {row['dim']:>3} {row['error']:>5.2f} {row['placement']:<9} "
                     f"{_format_number(row['mean']):>9} {_format_number(median):>8} {row['failures']:>4} "
                     f"{_format_number(row['thesis']):>9} {speedup:>9}")
    return "\n".join(lines)


def cell_rows(cells: Sequence[Cell], steps: dict[Cell, list[int | None]]) -> list[dict[str, Any]]:
    """JSON rows ``{"learner","dim","error","placement","runs","mean","median","failures","thesis"}``."""
    rows = []
    for cell in cells:
        summary = summarize(steps[cell])
        rows.append({
            "learner": cell.learner, "dim": cell.dim, "error": cell.error, "placement": cell.placement,
            "runs": summary.runs, "mean": summary.mean,
            "median": None if math.isinf(summary.median) else summary.median,
            "failures": summary.failures, "thesis": thesis_mean(cell.dim, cell.error, cell.placement),
        })
    return rows


def _parse_list(text: str, kind: type, what: str) -> list:
    try:
        values = [kind(item) for item in text.split(",") if item.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"{what} must be a comma-separated list, got {text!r}") from None
    if not values:
        raise argparse.ArgumentTypeError(f"{what} must not be empty")
    return values


def _parse_option(text: str) -> tuple[str, Any]:
    """``KEY=VALUE`` with VALUE in JSON (``corner_threshold=null``, ``model_prior=[0.4,0.2,0.4]``)."""
    key, sep, value = text.partition("=")
    if not sep or not key.strip().isidentifier():
        raise argparse.ArgumentTypeError(f"--option must be KEY=VALUE, got {text!r}")
    try:
        return key.strip(), json.loads(value)
    except json.JSONDecodeError:
        raise argparse.ArgumentTypeError(f"--option {key}: the value must be JSON (a number, list, "
                                         f"true/false or null), got {value!r}") from None


def _check_learner(name: str, options: dict[str, Any] | None = None) -> None:
    """Raise UsageError unless ``name`` is registered, its module imports and it takes ``options``."""
    from babbler.cli import UsageError

    if not learners.is_known(name):
        raise UsageError(f"unknown learner {name!r}; choose one of {', '.join(learners.names())}")
    try:
        learners.create(name, dim=2, start=np.full(2, 0.5), seed=0, **(options or {}))
    except ImportError as error:
        raise UsageError(f"learner {name!r} is registered but cannot be loaded yet ({error})") from None
    except (TypeError, ValueError) as error:
        raise UsageError(f"learner {name!r} refuses the options {options}: {error}") from None


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser("table61", help="Joshi (2003) Table 6.1 grid under the ST-1 teacher",
                                   description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--learner", action="append", dest="learners", metavar="NAME",
                        help="learner to measure (repeatable; default: default)")
    parser.add_argument("--runs", type=int, default=100, help="episodes per cell (default 100)")
    parser.add_argument("--dims", type=lambda t: _parse_list(t, int, "--dims"), default=[2, 5, 10],
                        help="comma-separated dimensions (default 2,5,10)")
    parser.add_argument("--errors", type=lambda t: _parse_list(t, float, "--errors"), default=[0.0, 0.25],
                        help="comma-separated label error rates (default 0,0.25)")
    parser.add_argument("--placements", type=lambda t: _parse_list(t, str, "--placements"),
                        default=list(TABLE_PLACEMENTS),
                        help="comma-separated target placements (default center,boundary,random)")
    parser.add_argument("--jobs", type=int, default=1, help="worker processes (default 1)")
    parser.add_argument("--seed", type=int, default=0, help="first run index; runs are seed..seed+runs-1 (default 0)")
    parser.add_argument("--cap", type=int, default=DEFAULT_CAP, help=f"utterance cap per episode (default {DEFAULT_CAP})")
    parser.add_argument("--option", type=_parse_option, action="append", dest="options", metavar="KEY=VALUE",
                        help="a learner option, VALUE in JSON (repeatable; e.g. an ablation: "
                             "--option corner_threshold=null)")
    parser.add_argument("--json", type=Path, default=None, metavar="OUT", help="write the cells and config here")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from babbler.cli import UsageError

    names = args.learners or ["default"]
    if args.runs < 1 or args.jobs < 1 or args.cap < 1 or args.seed < 0:
        raise UsageError("--runs, --jobs and --cap must be >= 1 and --seed >= 0")
    if any(d < 1 for d in args.dims) or any(not 0.0 <= e <= 1.0 for e in args.errors):
        raise UsageError("--dims must be >= 1 and --errors in [0, 1]")
    unknown = [p for p in args.placements if p not in PLACEMENT_CODES]
    if unknown:
        raise UsageError(f"unknown placement(s) {', '.join(unknown)}; choose from {', '.join(PLACEMENT_CODES)}")
    options = dict(args.options or [])
    for name in names:
        _check_learner(name, options)

    cells = [Cell(name, dim, float(error), placement) for name in names for dim in args.dims
             for error in args.errors for placement in args.placements]
    runs = list(range(args.seed, args.seed + args.runs))
    began = time.perf_counter()
    steps = run_grid(cells, runs, args.cap, args.jobs, progress=not args.no_progress, options=options)
    seconds = time.perf_counter() - began
    rows = cell_rows(cells, steps)
    print(format_table(rows))
    print(f"{len(cells) * len(runs)} episodes in {seconds:.1f} s with {args.jobs} job(s)")
    if args.json is not None:
        config = {"learners": names, "runs": args.runs, "dims": args.dims, "errors": args.errors,
                  "placements": args.placements, "seed": args.seed, "cap": args.cap, "protocol": "ST-1",
                  "seconds": round(seconds, 1), "jobs": args.jobs, "options": options}
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps({"config": config, "cells": rows}, indent=1) + "\n")
    return 0
