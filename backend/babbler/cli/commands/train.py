"""``babbler train``: teach a new robot headless with a synthetic teacher."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from babbler.paths import DEFAULT_DB


def _vowel_list(text: str) -> tuple[str, ...]:
    vowels = tuple(v.strip() for v in text.split(",") if v.strip())
    if not vowels:
        raise argparse.ArgumentTypeError("give at least one vowel, e.g. a,e,i,ae,u")
    return vowels


def _vowel_line(vowel: str, result: dict) -> str:
    formants = ", ".join("-" if f is None else f"{f:.0f}" for f in result["formants"])
    heard = "nothing" if result["heard_as"] is None else f"/{result['heard_as']}/"
    if result["learned_at"] is None:
        status = "not learned"
    else:
        status = (f"learned at tick {result['learned_at']} ({result['answers_to_learn']} answers), "
                  + ("held" if result["held"] else f"held in {result['recent_learned']:.0%} of the last answers"))
    distance = "-" if result["bark"] is None else f"{result['bark']:.2f}"
    return f"/{vowel}/ {status}; now {distance} Bark away, heard as {heard}, formants {formants} Hz"


def register(commands: argparse._SubParsersAction) -> None:
    from babbler.teachers.vowel_teachers import TEACHERS

    parser = commands.add_parser(
        "train", help="teach a new robot with a synthetic teacher (fast, headless)",
        description="Create a robot and teach it vowels with a synthetic teacher; prints what it learned.",
    )
    parser.add_argument("--vowels", type=_vowel_list, default=("a", "e", "i", "ae", "u"),
                        help="comma-separated vowels (a,e,i,ae,u; extras iy,uw)")
    parser.add_argument("--teacher", choices=tuple(TEACHERS), default="stage1")
    parser.add_argument("--learner", default="default", help="learner name (see babbler.learners.names())")
    parser.add_argument("--voice", choices=("man", "woman", "child"), default="child", help="the robot's voice")
    parser.add_argument("--error-rate", type=float, default=0.0, help="probability of a wrong reward")
    parser.add_argument("--abstain-rate", type=float, default=0.0, help="probability of no reward")
    parser.add_argument("--delay", type=float, default=0.0, help="seconds from the end of an utterance to its reward")
    parser.add_argument("--pacing", choices=("continuous", "turn-taking"), default="continuous")
    parser.add_argument("--tick", type=float, default=1.0, help="tick length in seconds (0.1-5)")
    parser.add_argument("--realtime", action="store_true", help="wait in real time between ticks")
    parser.add_argument("--max-ticks", type=int, default=3000, help="stop after this many ticks")
    parser.add_argument("--keep-going", action="store_true", help="run all --max-ticks even after every vowel was learned")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--db", type=Path, default=DEFAULT_DB, help="SQLite database (default data/babbler.sqlite3)")
    parser.add_argument("--name", default=None, help="the robot's name")
    parser.add_argument("--resume", type=int, metavar="ROBOT", default=None,
                        help="continue robot ROBOT's last session (after a crash) up to --max-ticks")
    parser.add_argument("--json", action="store_true", help="print the result as one JSON object")
    parser.add_argument("--no-progress", action="store_true", help="hide the progress bar")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from babbler.brain.training import TrainingRequest, train
    from babbler.cli import UsageError

    try:
        request = TrainingRequest(
            vowels=args.vowels, teacher=args.teacher, learner=args.learner, voice=args.voice,
            error=args.error_rate, abstain=args.abstain_rate, delay=args.delay, pacing=args.pacing,
            tick_seconds=args.tick, realtime=args.realtime, max_ticks=args.max_ticks,
            stop_when_converged=not args.keep_going, seed=args.seed, db=args.db, name=args.name,
        )
        outcome = train(request, progress=not args.no_progress, resume_robot=args.resume)
    except ValueError as error:
        raise UsageError(str(error)) from None
    if args.json:
        print(json.dumps(outcome, indent=2))
    else:
        print(f"robot {outcome['robot']}: {outcome['ticks']} ticks, {outcome['silent']} of {outcome['answers']} "
              "answers silent (learned = within 1 Bark of the target and heard as it; docs/learning.md)")
        for vowel, result in outcome["vowels"].items():
            print("  " + _vowel_line(vowel, result))
    return 0
