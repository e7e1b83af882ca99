"""``babbler bench plots``: the learning curves of a ``babbler bench teachers --sequences`` file.

Reads the JSON that ``babbler bench teachers --sequences --json PATH`` wrote and draws, for
every (dimension, label error rate, placement) of it, two PNGs into ``--out``:

``{prefix}_curves_d{d}_err{e}_{placement}.png``
    one panel per teacher, one line per learner: the median over runs of the distance of the
    utterance actually produced, in the teacher's own metric, as a fraction of the start
    distance D0, against the utterance index (log-log), the 25-75 % band shaded and the
    convergence level 1/20 dashed.
``{prefix}_rise_d{d}_err{e}_{placement}.png``
    the same panels for the rise measure so far (the worst rise of
    :func:`babbler.teachers.episode.worst_rise` over the utterances up to the index): its median
    over runs, the band, the largest run's value dotted and the issue's target 0.2 dashed.

A run stops at its converging utterance; from there it holds its last value, so the median
drops below 1/20 exactly at the cell's median steps. A failed run (cap reached) continues to the
cap and stays in the medians. Figures are drawn with matplotlib's headless Agg backend and saved
as 256-colour PNGs (a third of the size of full-colour ones, the same to the eye).
"""

from __future__ import annotations

import argparse
import io
import json
import textwrap
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from babbler.teachers.episode import RISE_STRETCH, RISE_WINDOW
from babbler.teachers.st1 import CONVERGENCE_FACTOR

# Okabe & Ito's colour-blind-safe palette (black dropped: it is the reference lines' colour).
PALETTE = ("#0072B2", "#E69F00", "#009E73", "#CC79A7", "#56B4E9", "#D55E00", "#F0E442")
LINESTYLES = ("-", "--", "-.", ":")
FIGSIZE = (14.0, 9.0)  # inches; at DPI, 1400 x 900 px
DPI = 100
BAND = (25.0, 75.0)
TITLE_WIDTH = 150  # characters per title line
CURVE_LIMITS = (0.02, 30.0)  # y range of the curves (fractions of D0): the notes sit above 10


def load(path: Path) -> dict[str, Any]:
    """The bench JSON at ``path``; raises ``ValueError`` if a run has no per-utterance distances."""
    data = json.loads(Path(path).read_text())
    for row in data["cells"]:
        for episode in row["episodes"]:
            if "distances" not in episode:
                raise ValueError(f"{path} has no per-utterance distances: make it with "
                                 "`babbler bench teachers --sequences`")
    return data


def held(sequences: Sequence[Sequence[float]]) -> np.ndarray:
    """The sequences (each non-empty) as one array (runs, longest), each padded with its last value."""
    length = max(len(s) for s in sequences)
    out = np.empty((len(sequences), length))
    for row, sequence in zip(out, sequences):
        row[:len(sequence)] = sequence
        row[len(sequence):] = sequence[-1]
    return out


def fractions(episodes: Sequence[dict[str, Any]]) -> np.ndarray:
    """Each run's per-utterance distance over its ``d0``, held after it stops: (runs, longest utterances)."""
    return held([np.asarray(e["distances"], dtype=np.float64) / e["d0"] for e in episodes])


def running_rise(distances: np.ndarray, d0: float, window: int = RISE_WINDOW, stretch: int = RISE_STRETCH
                 ) -> np.ndarray:
    """The worst rise over utterances ``1..k`` for every ``k``, as a fraction of ``d0``: (n,) for ``distances`` (n,).

    Entry ``k - 1`` is :func:`babbler.teachers.episode.worst_rise` of ``distances[:k]`` (0 until a
    rise can be measured), so the last entry is that of the whole run.
    """
    distances = np.asarray(distances, dtype=np.float64)
    out = np.zeros(distances.size)
    if distances.size < window + stretch or d0 <= 0:
        return out
    medians = np.median(np.lib.stride_tricks.sliding_window_view(distances, window), axis=1)
    lowest_before = np.minimum.accumulate(medians[:-stretch])
    rises = np.maximum(0.0, np.maximum.accumulate(medians[stretch:] - lowest_before)) / d0
    # medians[stretch + i] ends at utterance stretch + i + window, i.e. index stretch + i + window - 1.
    out[stretch + window - 1:] = rises
    return out


def bands(values: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(25th percentile, median, 75th percentile) over runs of ``values`` (runs, n): three (n,) arrays."""
    low, median, high = np.percentile(values, [BAND[0], 50.0, BAND[1]], axis=0)
    return low, median, high


def command_of(config: dict[str, Any]) -> str:
    """The ``babbler bench teachers`` command line that the JSON's ``config`` records."""
    def joined(values: Sequence[Any]) -> str:
        return ",".join(f"{v:g}" if isinstance(v, float) else str(v) for v in values)

    return (f"babbler bench teachers --learners {joined(config['learners'])} --teachers {joined(config['teachers'])} "
            f"--dims {joined(config['dims'])} --errors {joined(config['errors'])} "
            f"--placements {joined(config['placements'])} --runs {config['runs']} --seed {config['seed']} "
            f"--cap {config['cap']} --sequences")


def groups(data: dict[str, Any]) -> dict[tuple[int, float, str], dict[tuple[str, str], dict[str, Any]]]:
    """The cells by (dimension, error rate, placement), then by (teacher, learner)."""
    out: dict[tuple[int, float, str], dict[tuple[str, str], dict[str, Any]]] = {}
    for row in data["cells"]:
        key = (int(row["dim"]), float(row["error"]), str(row["placement"]))
        out.setdefault(key, {})[(row["teacher"], row["learner"])] = row
    return out


def _grid(count: int) -> tuple[int, int]:
    columns = min(4, count)
    return -(-count // columns), columns


def figure(data: dict[str, Any], dim: int, error: float, placement: str, kind: str = "curves"):
    """The figure of one (``dim``, ``error``, ``placement``) of ``data`` (as :func:`load` returns it).

    ``kind`` is ``"curves"`` (distance over D0, log-log) or ``"rise"`` (the rise so far, fraction
    of D0, log x). One axes per teacher of the config that has cells there, one line per learner.
    Returns the matplotlib ``Figure`` (FIGSIZE at DPI), not yet saved.
    """
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    if kind not in ("curves", "rise"):
        raise ValueError(f"kind must be 'curves' or 'rise', got {kind!r}")
    config = data["config"]
    cells = groups(data)[(dim, error, placement)]
    teachers = [t for t in config["teachers"] if any((t, name) in cells for name in config["learners"])]
    rows, columns = _grid(len(teachers))
    fig = Figure(figsize=FIGSIZE, dpi=DPI, layout="constrained")
    axes = fig.subplots(rows, columns, sharex=True, sharey=kind == "curves", squeeze=False).ravel()
    for ax in axes[len(teachers):]:
        fig.delaxes(ax)
    cap = int(config["cap"])
    for ax, teacher in zip(axes, teachers):
        notes = []
        highest = 0.0  # the panel's largest value drawn (rise figure)
        for i, learner in enumerate(config["learners"]):
            row = cells.get((teacher, learner))
            if row is None:
                continue
            colour, style = PALETTE[i % len(PALETTE)], LINESTYLES[i % len(LINESTYLES)]
            episodes = row["episodes"]
            if kind == "curves":
                values = fractions(episodes)
            else:
                values = held([running_rise(e["distances"], e["d0"]) for e in episodes])
            low, median, high = bands(values)
            x = np.arange(1, values.shape[1] + 1)
            ax.fill_between(x, low, high, color=colour, alpha=0.2, linewidth=0)
            ax.plot(x, median, color=colour, linestyle=style, linewidth=1.8, label=learner)
            if kind == "rise":
                ax.plot(x, values.max(axis=0), color=colour, linestyle=":", linewidth=1.0)
                highest = max(highest, float(values.max()))
            median_steps = ">cap" if row["median"] is None else f"{row['median']:g}"
            notes.append(f"{learner}: median {median_steps}, {row['failures']}/{row['runs']} failed")
        if kind == "curves":
            ax.axhline(1.0 / CONVERGENCE_FACTOR, color="black", linestyle="--", linewidth=1.0)
            ax.set_yscale("log")
        else:
            ax.axhline(config.get("rise_target", 0.2), color="black", linestyle="--", linewidth=1.0)
        ax.set_xscale("log")
        ax.set_xlim(1, cap)
        ax.axvline(cap, color="grey", linewidth=0.8)
        ax.set_title(teacher, fontsize=12)
        if kind == "curves":
            ax.set_ylim(CURVE_LIMITS)
        else:  # each panel its own scale (one listener run can rise by 17 D0), room for the notes above
            top = max(float(config.get("rise_target", 0.2)), highest)
            ax.set_ylim(-0.02 * top, 1.45 * top)
        ax.text(0.98, 0.98, "\n".join(notes), transform=ax.transAxes, fontsize=8, va="top", ha="right",
                bbox={"facecolor": "white", "alpha": 0.8, "linewidth": 0})
        ax.grid(True, which="major", alpha=0.3)
    for i, ax in enumerate(axes[:len(teachers)]):
        if i + columns >= len(teachers):  # no panel below
            ax.set_xlabel("utterance index (1 = first utterance)")
            ax.xaxis.set_tick_params(labelbottom=True)
        if i % columns == 0:
            ax.set_ylabel("distance produced / D0 (teacher's metric)" if kind == "curves"
                          else "worst rise so far / D0")
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncols=len(labels), fontsize=10, title="learner")
    what = ("median over runs of the distance of the utterance produced, 25-75 % band; dashed: convergence D0/20"
            if kind == "curves" else
            f"rise so far (rolling median, window {RISE_WINDOW}, over >= {RISE_STRETCH} utterances): median, "
            "25-75 % band, dotted: the largest run; dashed: target 0.2")
    command = textwrap.fill(f"data: {command_of(config)}", width=TITLE_WIDTH, subsequent_indent="    ")
    fig.suptitle(f"d = {dim}, label error {error:g}, {placement} placement, {config['runs']} runs per cell, "
                 f"cap {cap}\n{what}\n{command}", fontsize=10)
    return fig


def file_name(prefix: str, dim: int, error: float, placement: str, kind: str) -> str:
    """``{prefix}_{kind}_d{dim}_err{error:g}_{placement}.png``."""
    return f"{prefix}_{kind}_d{dim}_err{error:g}_{placement}.png"


def save(fig, path: Path) -> None:
    """Saves ``fig`` at DPI to ``path`` as a PNG of 256 colours (median-cut palette)."""
    from PIL import Image

    buffer = io.BytesIO()
    fig.savefig(buffer, dpi=DPI, format="png")
    buffer.seek(0)
    with Image.open(buffer) as image:
        image.convert("RGB").quantize(colors=256).save(path, format="PNG", optimize=True)


def draw_all(data: dict[str, Any], out: Path, prefix: str = "teachers") -> list[Path]:
    """Saves both figures of every (dimension, error, placement) of ``data`` into ``out``; returns their paths."""
    out.mkdir(parents=True, exist_ok=True)
    written = []
    for dim, error, placement in groups(data):
        for kind in ("curves", "rise"):
            path = out / file_name(prefix, dim, error, placement, kind)
            save(figure(data, dim, error, placement, kind), path)
            written.append(path)
    return written


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser("plots", help="learning-curve PNGs from a `bench teachers --sequences` JSON",
                                   description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--json", type=Path, required=True, metavar="PATH",
                        help="a file written by `babbler bench teachers --sequences --json PATH`")
    parser.add_argument("--out", type=Path, required=True, metavar="DIR", help="folder for the PNGs")
    parser.add_argument("--prefix", default="teachers", help="file-name prefix (default teachers)")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from babbler.cli import UsageError

    try:
        data = load(args.json)
    except (OSError, ValueError, KeyError) as error:
        raise UsageError(str(error)) from error
    for path in draw_all(data, args.out, args.prefix):
        print(f"{path} ({path.stat().st_size / 1024:.0f} KB)")
    return 0
