"""``babbler bench train``: ticks to converge per vowel under each teacher, over seeds.

Each cell (teacher × error rate × seed) is one ``babbler train`` run (a new robot in a
temporary database). Printed per teacher and error rate: for each vowel the median and
mean tick of convergence over the seeds that converged, and how many did, and the median
over seeds of how close its last answers came (``recent_ratio`` of
:func:`babbler.brain.training.train`: a fraction of the start distance in the teacher's own
metric, 0.05 being the convergence criterion); with
``--praat`` also the formants of the learned vowels measured by Praat (parselmouth, a
test-time oracle: GPL, never used by the app) next to their targets.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np
from tqdm import tqdm


def register(benchmarks: argparse._SubParsersAction) -> None:
    parser = benchmarks.add_parser("train", help="ticks to converge per vowel, per teacher and error rate, over seeds")
    parser.add_argument("--teachers", default="stage1,stage2,listening")
    parser.add_argument("--errors", default="0,0.25")
    parser.add_argument("--abstain", type=float, default=0.0, help="probability that the teacher gives no reward")
    parser.add_argument("--vowels", default="a,e,i,ae,u")
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--learner", default="default")
    parser.add_argument("--voice", default="child", choices=("man", "woman", "child"))
    parser.add_argument("--max-ticks", type=int, default=3000)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--praat", action="store_true", help="measure the learned vowels' formants with Praat")
    parser.add_argument("--json", type=Path, default=None, metavar="OUT", help="write all results to OUT")
    parser.set_defaults(func=run)


def _one(cell: dict[str, Any]) -> dict[str, Any]:
    from babbler.brain.training import TrainingRequest, train

    with tempfile.TemporaryDirectory() as folder:
        request = TrainingRequest(
            vowels=tuple(cell["vowels"]), teacher=cell["teacher"], learner=cell["learner"], voice=cell["voice"],
            error=cell["error"], abstain=cell["abstain"], max_ticks=cell["max_ticks"], seed=cell["seed"],
            db=Path(folder) / "bench.sqlite3",
        )
        outcome = train(request, progress=False)
    result = {**cell, "ticks": outcome["ticks"], "vowels": outcome["vowels"]}
    if cell["praat"]:
        result["praat"] = {v: _praat_formants(r["hl"], cell["voice"]) for v, r in outcome["vowels"].items() if r["hl"]}
    return result


def _praat_formants(hl: dict[str, float], voice: str) -> dict[str, list[float]]:
    """Praat Burg F1-F3 of the learned setting as uttered, and re-rendered at f0 = 90 Hz.

    At a child's or woman's pitch LPC locks onto harmonics (F1 errors up to ~15 %), so the
    filter is also measured at f0 = 90 Hz, the reference protocol of the body's Praat test.
    """
    from babbler.mouth import HLParams

    params = HLParams.from_mapping(hl)
    return {"natural_f0": _praat(params, voice), "f0_90": _praat(params.replace(f0=90.0), voice)}


def _praat(params: Any, voice: str) -> list[float]:
    import parselmouth

    from babbler.mouth import render

    audio = render(params, voice, sample_rate=11025, duration=1.0, seed=0)
    formant = parselmouth.Sound(audio.astype(np.float64), sampling_frequency=11025).to_formant_burg(
        time_step=0.01, max_number_of_formants=4 if voice == "child" else 5, maximum_formant=5500,
        window_length=0.025, pre_emphasis_from=50)
    times = [formant.get_time_from_frame_number(i + 1) for i in range(formant.get_number_of_frames())]
    central = times[len(times) // 10 : len(times) - len(times) // 10]
    return [float(np.nanmedian([formant.get_value_at_time(n, t) for t in central])) for n in (1, 2, 3)]


def _summarise(results: list[dict[str, Any]], vowels: list[str]) -> list[dict[str, Any]]:
    rows = []
    for teacher in dict.fromkeys(r["teacher"] for r in results):
        for error in dict.fromkeys(r["error"] for r in results):
            cell = [r for r in results if r["teacher"] == teacher and r["error"] == error]
            for vowel in vowels:
                ticks = [r["vowels"][vowel]["converged_at"] for r in cell]
                done = [t for t in ticks if t is not None]
                recent = [r["vowels"][vowel]["recent_ratio"] for r in cell]
                heard = [x for x in recent if x is not None]
                rows.append({"teacher": teacher, "error": error, "vowel": vowel, "runs": len(ticks),
                             "converged": len(done), "median": float(np.median(done)) if done else None,
                             "mean": float(np.mean(done)) if done else None, "ticks": ticks,
                             "recent_ratio": float(np.median(heard)) if heard else None, "recent_ratios": recent})
    return rows


def run(args: argparse.Namespace) -> int:
    from babbler.cli import UsageError

    try:
        teachers = [t for t in args.teachers.split(",") if t]
        errors = [float(e) for e in args.errors.split(",") if e]
    except ValueError as error:
        raise UsageError(str(error)) from None
    vowels = [v for v in args.vowels.split(",") if v]
    if not 0.0 <= args.abstain <= 1.0:
        raise UsageError(f"--abstain must be in [0, 1], got {args.abstain}")
    cells = [{"teacher": t, "error": e, "abstain": args.abstain, "seed": s, "vowels": vowels,
              "learner": args.learner, "voice": args.voice,
              "max_ticks": args.max_ticks, "praat": args.praat}
             for t in teachers for e in errors for s in range(args.seeds)]
    with ProcessPoolExecutor(max_workers=max(1, args.jobs)) as pool:
        results = list(tqdm(pool.map(_one, cells), total=len(cells), desc="training runs", file=sys.stderr))
    summary = _summarise(results, vowels)
    print(f"{'teacher':10} {'error':>5} {'vowel':>5} {'converged':>9} {'median':>8} {'mean':>8} {'recent':>7}")
    for row in summary:
        median = "-" if row["median"] is None else f"{row['median']:.0f}"
        mean = "-" if row["mean"] is None else f"{row['mean']:.0f}"
        recent = "-" if row["recent_ratio"] is None else f"{row['recent_ratio']:.3f}"
        print(f"{row['teacher']:10} {row['error']:5.2f} {row['vowel']:>5} {row['converged']:>4}/{row['runs']:<4} "
              f"{median:>8} {mean:>8} {recent:>7}")
    if args.praat:
        from babbler.mouth import vowel_target

        print("\nlearned vowels, Praat F1/F2/F3 (Hz) at the robot's pitch | re-rendered at f0 = 90 | target, seed 0, error 0:")
        for r in results:
            if r["seed"] == 0 and r["error"] == 0:
                for vowel, measured in r["praat"].items():
                    target = vowel_target(vowel, args.voice)
                    cells = [", ".join(f"{f:.0f}" for f in measured[k]) for k in ("natural_f0", "f0_90")]
                    print(f"  {r['teacher']:10} /{vowel}/ {cells[0]:>16} | {cells[1]:>16} | "
                          f"{target.f1:.0f}, {target.f2:.0f}, {target.f3:.0f}")
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps({"summary": summary, "runs": results}, indent=1))
    return 0
