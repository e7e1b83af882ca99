"""``babbler bench contexts``: is one vowel, said again by real voices, one context?

For each source voice (:data:`babbler.teachers.takes.SOURCES`: the synthesizer's man and
woman, espeak-ng's male and female voices) and core vowel it draws ``--takes`` takes
(onset ±150 ms, pitch ±10 %, level ±6 dB: :func:`~babbler.teachers.takes.draw_take`) and
streams them, in a shuffled order, into a fresh robot brain as the page's microphone in
voice mode would (:func:`~babbler.teachers.mic_stream.stream_takes`: room noise, the voice
gate, ticks once a second from a random phase). A take's context is that of the last tick
before the next take. Three experiments, each for the robot as it is (ear view
``voiced-envelope``) and, with ``--compare``, for the robots before it (``voiced-mean``,
δ = 5.5; ``frames``, δ = 3.5) and for the envelope after a speaker warp from F3
(``voiced-envelope-f3``, δ = 7.0, which no robot uses):

- **speaker**: one brain per source. *same*: the share of a vowel's repeats in the context
  of its first take; *apart*: the share of pairs of takes of different vowels in different
  contexts.
- **sex**: one brain per sex hearing every source of that sex; *same* is split into repeats
  by the first take's speaker and by the other speakers of that sex.
- **held**: one brain per source and vowel hearing the vowel held ``--held`` seconds in
  voice mode; the contexts it made (target 1).

It also reports, in the brain's normalised context units, the distance from a plain take
of each vowel to the same take shifted, re-pitched, louder or quieter, said by another
speaker of the same sex, and to the other vowels: why repeats split. Targets: same ≥ 0.90,
apart ≥ 0.95, held = 1. Everything is seeded by ``--seed``; results go to ``--json``.
"""

from __future__ import annotations

import argparse
import itertools
import json
import sys
import time
from collections.abc import Sequence
from typing import Any

import numpy as np

from babbler.brain.brain import Brain, BrainConfig
from babbler.ear.request import CURRENT_VIEW, LEGACY_VIEW, MEAN_VIEW, WARP_VIEW
from babbler.mouth import CORE_VOWELS
from babbler.paths import REPO_ROOT
from babbler.teachers import espeak
from babbler.teachers import takes as take_ranges
from babbler.teachers.mic_stream import hear_take, stream_takes
from babbler.teachers.takes import SOURCES, Take, draw_take, render_take, same_sex, source_sex

DEFAULT_JSON = REPO_ROOT / "results" / "contexts.json"
SAME_TARGET, APART_TARGET, HELD_TARGET = 0.90, 0.95, 1
LEGACY_DELTA = 3.5  # the novelty threshold of the robot that heard raw frames
# The novelty threshold each view's robot was born with; the warp view's is 0.9 × the closest pair of one
# speaker's different vowels in its units on exploratory takes (seed 100: 7.81), as the current view's was.
VIEW_DELTAS = {CURRENT_VIEW: BrainConfig().delta, MEAN_VIEW: 5.5, LEGACY_VIEW: LEGACY_DELTA, WARP_VIEW: 7.0}
FACTORS = {"onset": [{"onset_shift": s} for s in (-0.15, -0.05, 0.05, 0.15)],
           "pitch": [{"pitch": p} for p in (0.9, 1.1)],
           "loudness": [{"gain_db": g} for g in (-6.0, 6.0)]}


def _brain(view: str, seed: int) -> Brain:
    return Brain.create(BrainConfig(seed=seed, delta=VIEW_DELTAS[view]), ear_view=view)


def _stream(view: str, takes: list[Take], seed: int) -> list[int | None]:
    rng = np.random.default_rng(seed)
    order = rng.permutation(len(takes))
    hearings = stream_takes(_brain(view, seed), [(render_take(takes[i]), takes[i].onset_shift) for i in order], rng)
    contexts: list[int | None] = [None] * len(takes)
    for position, index in enumerate(order):
        contexts[index] = hearings[position].context_id
    return contexts


def _shares(takes: list[Take], contexts: list[int | None]) -> dict[str, Any]:
    """Same-context shares of repeats (by the first take's speaker / others) and the apart share."""
    first: dict[str, int] = {}
    for index, take in enumerate(takes):
        first.setdefault(take.vowel, index)
    same: dict[str, list[bool]] = {"same_speaker": [], "other_speaker": []}
    for index, take in enumerate(takes):
        ref = first[take.vowel]
        if index != ref:
            key = "same_speaker" if take.source == takes[ref].source else "other_speaker"
            same[key].append(contexts[index] == contexts[ref])
    apart = [contexts[i] != contexts[j] for i, j in itertools.combinations(range(len(takes)), 2)
             if takes[i].vowel != takes[j].vowel]
    out: dict[str, Any] = {key: _share(values) for key, values in same.items()}
    out["all_repeats"] = _share(same["same_speaker"] + same["other_speaker"])
    out["apart"] = _share(apart)
    out["contexts"] = len({c for c in contexts if c is not None})
    return out


def _share(values: list[bool]) -> dict[str, Any]:
    return {"share": round(float(np.mean(values)), 4) if values else None, "n": len(values)}


def _takes(sources: Sequence[str], vowels: Sequence[str], n: int, rng: np.random.Generator) -> list[Take]:
    return [draw_take(source, vowel, rng) for source in sources for vowel in vowels for _ in range(n)]


def _held(view: str, source: str, vowel: str, seconds: float, seed: int) -> int:
    rng = np.random.default_rng(seed)
    take = Take(source, vowel, held=seconds)
    (hearing,) = stream_takes(_brain(view, seed), [(render_take(take), 0.0)], rng)
    return len(hearing.new_contexts)


def _factors(view: str, sources: Sequence[str], vowels: Sequence[str], seed: int) -> dict[str, Any]:
    """Distances (normalised context units) from a plain take to its variants, other speakers and vowels."""
    brain = _brain(view, seed)
    rng = np.random.default_rng(seed)

    def context(take: Take) -> np.ndarray:
        ear = hear_take(render_take(take), take.onset_shift, brain.body.silence_features, rng)
        return brain.normalizer.normalize(ear, brain.body.rest_action)

    plain = {(s, v): context(Take(s, v)) for s in sources for v in vowels}
    found: dict[str, list[float]] = {name: [] for name in (*FACTORS, "other_speaker", "other_vowel")}
    for (source, vowel), ref in plain.items():
        for name, variants in FACTORS.items():
            found[name] += [float(np.linalg.norm(context(Take(source, vowel, **v)) - ref)) for v in variants]
        found["other_speaker"] += [float(np.linalg.norm(plain[(o, vowel)] - ref)) for o in same_sex(source)[1:]
                                   if (o, vowel) in plain]
        found["other_vowel"] += [float(np.linalg.norm(plain[(source, w)] - ref)) for w in vowels if w != vowel]
    return {name: _summary(values) for name, values in found.items()}


def _summary(values: list[float]) -> dict[str, float | int | None]:
    if not values:
        return {"n": 0, "min": None, "median": None, "p90": None, "max": None}
    x = np.asarray(values)
    return {"n": int(x.size), "min": round(float(x.min()), 2), "median": round(float(np.median(x)), 2),
            "p90": round(float(np.percentile(x, 90)), 2), "max": round(float(x.max()), 2)}


def run_bench(sources: Sequence[str], vowels: Sequence[str], n: int, held_seconds: float, seed: int,
              views: Sequence[str], progress: bool = True) -> dict[str, Any]:
    """Every experiment for every view; the JSON-ready results."""
    from tqdm import tqdm

    sexes = sorted({source_sex(s) for s in sources})
    jobs = [(view, kind, key) for view in views for kind, keys in
            (("factors", ["all"]), ("speaker", list(sources)), ("sex", sexes),
             ("held", [(s, v) for s in sources for v in vowels])) for key in keys]
    results: dict[str, Any] = {view: {"factors": {}, "speaker": {}, "sex": {}, "held": {}} for view in views}
    for number, (view, kind, key) in enumerate(tqdm(jobs, desc="contexts", unit="run", file=sys.stderr,
                                                     disable=not progress)):
        run_seed = seed * 1000 + number
        rng = np.random.default_rng(run_seed)
        if kind == "factors":
            results[view]["factors"] = _factors(view, sources, vowels, run_seed)
        elif kind == "speaker":
            takes = _takes([key], vowels, n, rng)
            results[view]["speaker"][key] = _shares(takes, _stream(view, takes, run_seed))
        elif kind == "sex":
            takes = _takes([s for s in sources if source_sex(s) == key], vowels, n, rng)
            results[view]["sex"][key] = _shares(takes, _stream(view, takes, run_seed))
        else:
            source, vowel = key
            results[view]["held"][f"{source}/{vowel}"] = _held(view, source, vowel, held_seconds, run_seed)
    for view in views:
        results[view]["totals"] = _totals(results[view])
    return results


def _pooled(rows: Sequence[dict[str, Any]], key: str) -> dict[str, Any]:
    n = sum(row[key]["n"] for row in rows)
    hits = sum(row[key]["share"] * row[key]["n"] for row in rows if row[key]["n"])
    return {"share": round(hits / n, 4) if n else None, "n": n}


def _totals(result: dict[str, Any]) -> dict[str, Any]:
    speaker, sex = list(result["speaker"].values()), list(result["sex"].values())
    held = list(result["held"].values())
    return {"speaker_same": _pooled(speaker, "all_repeats"), "speaker_apart": _pooled(speaker, "apart"),
            "sex_same": _pooled(sex, "all_repeats"), "sex_same_other_speaker": _pooled(sex, "other_speaker"),
            "sex_apart": _pooled(sex, "apart"),
            "held_one_context": round(float(np.mean([h == HELD_TARGET for h in held])), 4) if held else None,
            "held_max": max(held) if held else None}


def _fmt(cell: dict[str, Any]) -> str:
    return "   -  " if cell["share"] is None else f"{cell['share']:6.3f}"


def format_report(results: dict[str, Any]) -> str:
    """The printed tables: per source and sex, the factor distances, and the totals against the targets."""
    lines = []
    for view, result in results.items():
        lines.append(f"ear view {view!r}")
        lines.append(f"  {'run':<16} {'same':>6} {'(spk)':>6} {'(other)':>7} {'apart':>6} {'ctx':>4}")
        for kind in ("speaker", "sex"):
            for key, row in result[kind].items():
                lines.append(f"  {kind + ' ' + key:<16} {_fmt(row['all_repeats'])} {_fmt(row['same_speaker'])} "
                             f"{_fmt(row['other_speaker']):>7} {_fmt(row['apart'])} {row['contexts']:>4}")
        held = result["held"]
        lines.append("  held vowel, contexts made: " + " ".join(f"{k}={v}" for k, v in held.items()))
        lines.append(f"  {'distance from a plain take to':<30} {'min':>6} {'median':>7} {'p90':>6} {'max':>6}")
        for name, s in result["factors"].items():
            if s["n"]:
                lines.append(f"  {name:<30} {s['min']:6.2f} {s['median']:7.2f} {s['p90']:6.2f} {s['max']:6.2f}")
        t = result["totals"]
        lines.append(f"  totals: same speaker {_fmt(t['speaker_same'])} (target {SAME_TARGET}), "
                     f"apart {_fmt(t['speaker_apart'])} (target {APART_TARGET}); same sex {_fmt(t['sex_same'])}, "
                     f"other speaker {_fmt(t['sex_same_other_speaker'])}, apart {_fmt(t['sex_apart'])}; "
                     f"held vowels in one context {t['held_one_context']} (max {t['held_max']})")
    return "\n".join(lines)


def _choose(text: str, known: Sequence[str], what: str) -> list[str]:
    chosen = [item.strip() for item in text.split(",") if item.strip()]
    unknown = [item for item in chosen if item not in known]
    if unknown or not chosen:
        raise argparse.ArgumentTypeError(f"{what}: choose from {', '.join(known)}")
    return chosen


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser("contexts", help="one vowel, one context: repeats by real voices",
                                   description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--sources", type=lambda t: _choose(t, tuple(SOURCES), "--sources"), default=None,
                        help=f"comma-separated source voices (default: all, {','.join(SOURCES)})")
    parser.add_argument("--vowels", type=lambda t: _choose(t, CORE_VOWELS, "--vowels"), default=list(CORE_VOWELS),
                        help="comma-separated vowels (default: the five core vowels)")
    parser.add_argument("--takes", type=int, default=8, help="takes per source and vowel (default 8)")
    parser.add_argument("--held", type=float, default=2.0, help="seconds a held vowel lasts (default 2)")
    parser.add_argument("--seed", type=int, default=0, help="seed of every draw (default 0)")
    parser.add_argument("--compare", action="store_true",
                        help="also run the robots of the voiced-mean and raw-frames ears and the F3-warped envelope")
    parser.add_argument("--json", type=argparse.FileType("w"), default=None, metavar="PATH",
                        help="write the results here (default results/contexts.json)")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from babbler.cli import UsageError

    sources = args.sources or list(SOURCES)
    if any(source in espeak.ESPEAK_VOICES for source in sources) and not espeak.available():
        raise UsageError("espeak-ng is not installed (make install), or pass --sources man,woman")
    if args.takes < 2 or not 0.5 <= args.held <= 10.0 or args.seed < 0:
        raise UsageError("--takes must be >= 2, --held in [0.5, 10] s and --seed >= 0")
    # The warp view last: each run's seed is its place in the job list, so the others' runs stay as they were.
    views = [CURRENT_VIEW, MEAN_VIEW, LEGACY_VIEW, WARP_VIEW] if args.compare else [CURRENT_VIEW]
    began = time.perf_counter()
    results = run_bench(sources, args.vowels, args.takes, args.held, args.seed, views, not args.no_progress)
    seconds = time.perf_counter() - began
    print(format_report(results))
    print(f"{seconds:.0f} s")
    config = {"sources": {s: SOURCES[s] for s in sources}, "vowels": list(args.vowels), "takes": args.takes,
              "held_seconds": args.held, "seed": args.seed, "views": views, "seconds": round(seconds, 1),
              "delta": {view: VIEW_DELTAS[view] for view in views},
              "targets": {"same": SAME_TARGET, "apart": APART_TARGET, "held_contexts": HELD_TARGET},
              "take_ranges": {"onset_shift_s": take_ranges.ONSET_SHIFT_SECONDS, "pitch": take_ranges.PITCH_RANGE,
                              "level_db": take_ranges.LEVEL_RANGE_DB, "speech_dbfs": take_ranges.SPEECH_DBFS}}
    text = json.dumps({"config": config, "results": results}, indent=1) + "\n"
    if args.json is not None:
        args.json.write(text)
        args.json.close()
    else:
        DEFAULT_JSON.parent.mkdir(parents=True, exist_ok=True)
        DEFAULT_JSON.write_text(text)
    return 0
