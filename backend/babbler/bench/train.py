"""``babbler bench train``: how fast, and how well, the whole robot learns its vowels, over seeds.

Each cell (teacher x error rate x voice x seed) is one ``babbler train`` run (a new robot in a
temporary database), judged by the one criterion of :mod:`babbler.perceived_vowel` (learned =
within 1 Bark of the target, mean over F1-F3, and identified as the vowel against Peterson &
Barney's tokens). Printed per teacher, error rate, voice and vowel: the median and p90 of the
teacher's judgements until the vowel was first learned, how many runs learned it, how many held it
over their last :data:`~babbler.perceived_vowel.HOLD_TICKS` ticks, how many ended heard as the vowel,
and the median distance of the last answers; per cell the share of silent answers. With
``--praat`` also the formants of the learned vowels measured by Praat (parselmouth, a test-time
oracle: GPL, never used by the app) next to their targets.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
from pathlib import Path
from typing import Any

import numpy as np
from tqdm import tqdm

from babbler.bench._common import map_unordered
from babbler.mouth.voices import VOICE_NAMES


def register(benchmarks: argparse._SubParsersAction) -> None:
    parser = benchmarks.add_parser("train", help="judgements until each vowel sounds learned, per teacher, error "
                                   "rate and voice, over seeds")
    parser.add_argument("--teachers", default="listener", help="comma-separated robot teachers")
    parser.add_argument("--errors", default="0")
    parser.add_argument("--abstain", type=float, default=0.0, help="probability that the teacher gives no reward")
    parser.add_argument("--vowels", default="a,e,i,ae,u")
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--learner", default="default")
    parser.add_argument("--voices", default=",".join(VOICE_NAMES), help="comma-separated robot voices")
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
    result = {**cell, "ticks": outcome["ticks"], "answers": outcome["answers"], "silent": outcome["silent"],
              "vowels": outcome["vowels"]}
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


def _percentile(values: list[int], q: float) -> float | None:
    return float(np.percentile(values, q)) if values else None


def _summarise(results: list[dict[str, Any]], vowels: list[str]) -> list[dict[str, Any]]:
    rows = []
    keys = dict.fromkeys((r["teacher"], r["error"], r["voice"]) for r in results)
    for teacher, error, voice in keys:
        cell = [r for r in results if (r["teacher"], r["error"], r["voice"]) == (teacher, error, voice)]
        silent = sum(r["silent"] for r in cell) / max(1, sum(r["answers"] for r in cell))
        for vowel in vowels:
            outcomes = [r["vowels"][vowel] for r in cell]
            needed = [o["answers_to_learn"] for o in outcomes if o["answers_to_learn"] is not None]
            recent = [o["recent_bark"] for o in outcomes if o["recent_bark"] is not None]
            rows.append({
                "teacher": teacher, "error": error, "voice": voice, "vowel": vowel, "runs": len(outcomes),
                "learned": len(needed), "median": _percentile(needed, 50), "p90": _percentile(needed, 90),
                "answers_to_learn": [o["answers_to_learn"] for o in outcomes],
                "held": sum(o["held"] for o in outcomes),
                "identified": sum(o["heard_as"] == vowel for o in outcomes),
                "recent_bark": _percentile(recent, 50), "silent_share": silent,
            })
    return rows


def _print_table(summary: list[dict[str, Any]]) -> None:
    print(f"{'teacher':10} {'error':>5} {'voice':>6} {'vowel':>5} {'learned':>8} {'median':>7} {'p90':>6} "
          f"{'held':>6} {'heard as':>8} {'Bark':>5} {'silent':>7}")
    for row in summary:
        median = "-" if row["median"] is None else f"{row['median']:.0f}"
        p90 = "-" if row["p90"] is None else f"{row['p90']:.0f}"
        bark = "-" if row["recent_bark"] is None else f"{row['recent_bark']:.2f}"
        runs = row["runs"]
        print(f"{row['teacher']:10} {row['error']:5.2f} {row['voice']:>6} {row['vowel']:>5} "
              f"{row['learned']:>3}/{runs:<4} {median:>7} {p90:>6} {row['held']:>3}/{runs:<2} "
              f"{row['identified']:>3}/{runs:<4} {bark:>5} {row['silent_share']:>7.1%}")


def run(args: argparse.Namespace) -> int:
    from babbler.cli import UsageError

    try:
        teachers = [t for t in args.teachers.split(",") if t]
        errors = [float(e) for e in args.errors.split(",") if e]
    except ValueError as error:
        raise UsageError(str(error)) from None
    vowels = [v for v in args.vowels.split(",") if v]
    voices = [v for v in args.voices.split(",") if v]
    unknown = sorted(set(voices) - set(VOICE_NAMES))
    if unknown:
        raise UsageError(f"unknown voice(s) {', '.join(unknown)}; choose from {', '.join(VOICE_NAMES)}")
    if not 0.0 <= args.abstain <= 1.0:
        raise UsageError(f"--abstain must be in [0, 1], got {args.abstain}")
    cells = [{"teacher": t, "error": e, "abstain": args.abstain, "seed": s, "vowels": vowels,
              "learner": args.learner, "voice": voice, "max_ticks": args.max_ticks, "praat": args.praat}
             for t in teachers for e in errors for voice in voices for s in range(args.seeds)]
    results = list(tqdm(map_unordered(_one, cells, max(1, args.jobs)), total=len(cells), desc="training runs",
                        file=sys.stderr))
    # Finished in any order: sort back to the cells' order so the table and the file are stable.
    results.sort(key=lambda r: (teachers.index(r["teacher"]), errors.index(r["error"]), voices.index(r["voice"]),
                                r["seed"]))
    summary = _summarise(results, vowels)
    _print_table(summary)
    if args.praat:
        from babbler.mouth import vowel_target

        print("\nlearned vowels, Praat F1/F2/F3 (Hz) at the robot's pitch | re-rendered at f0 = 90 | target, seed 0, error 0:")
        for r in results:
            if r["seed"] == 0 and r["error"] == 0:
                for vowel, measured in r["praat"].items():
                    target = vowel_target(vowel, r["voice"])
                    cells = [", ".join(f"{f:.0f}" for f in measured[k]) for k in ("natural_f0", "f0_90")]
                    print(f"  {r['teacher']:10} {r['voice']:>6} /{vowel}/ {cells[0]:>16} | {cells[1]:>16} | "
                          f"{target.f1:.0f}, {target.f2:.0f}, {target.f3:.0f}")
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps({"summary": summary, "runs": results}, indent=1))
    return 0
