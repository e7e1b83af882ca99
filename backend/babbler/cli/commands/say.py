"""``babbler say VOWEL -o out.wav``: write a target vowel as a wav file.

The command is built in two steps — *what to say* (an HL setting and a voice) and *how to write
it* (rate, seed, duration, file) — so that another source of HL settings (a robot's learned
vowel, a later ``--robot ID --context VOWEL`` option) only adds a resolver beside
:func:`_target_setting`. ``babbler synth`` reuses the writing half.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from babbler.cli import UsageError
from babbler.mouth import DEFAULT_SAMPLE_RATE, VOICE_NAMES, VOWEL_KEYS, HLParams, get_vowel, render, vowel_target
from babbler.mouth.klsyn import MAX_DURATION


def add_rendering_options(parser: argparse.ArgumentParser, voice_default: str | None = "man") -> None:
    """Options shared by ``say`` and ``synth``: -o, --voice, --sr, --seed, --duration."""
    parser.add_argument("-o", "--output", type=Path, required=True, metavar="OUT.wav", help="wav file to write (16-bit PCM, mono)")
    parser.add_argument("--voice", choices=VOICE_NAMES, default=voice_default,
                        help="speaker type (default: man; with --robot, the robot's own voice)")
    parser.add_argument(
        "--sr", type=int, default=DEFAULT_SAMPLE_RATE, metavar="HZ", help=f"sample rate (default: {DEFAULT_SAMPLE_RATE})"
    )
    parser.add_argument("--seed", type=int, default=0, help="seed of the aspiration noise (default: 0)")
    parser.add_argument(
        "--duration", type=float, default=1.0, metavar="SEC", help=f"length in seconds, up to {MAX_DURATION:g} (default: 1)"
    )


def write_rendering(args: argparse.Namespace, hl: HLParams, description: str) -> int:
    """Render ``hl`` with the parsed rendering options, write the wav, print one summary line."""
    import soundfile

    try:
        audio = render(hl, args.voice, sample_rate=args.sr, duration=args.duration, seed=args.seed)
    except ValueError as error:
        raise UsageError(str(error)) from None
    try:
        soundfile.write(args.output, audio, args.sr, format="WAV", subtype="PCM_16")
    except (OSError, soundfile.LibsndfileError) as error:
        raise UsageError(f"cannot write {args.output}: {error}") from None
    print(f"wrote {args.output}: {description}, {args.voice}, {audio.size / args.sr:g} s at {args.sr} Hz")
    return 0


def register(commands: argparse._SubParsersAction) -> None:
    parser = commands.add_parser(
        "say",
        help="write a target vowel (Peterson & Barney) to a wav file",
        description="Synthesize one of the robot's target vowels: "
        + ", ".join(f"{key} /{get_vowel(key).ipa}/ {get_vowel(key).keyword}" for key in VOWEL_KEYS)
        + ".",
    )
    parser.add_argument("vowel", nargs="?", choices=VOWEL_KEYS, metavar="VOWEL",
                        help=f"one of {', '.join(VOWEL_KEYS)} (the target itself)")
    parser.add_argument("--robot", type=int, default=None, metavar="ID",
                        help="say what robot ID has learned instead of the target (needs --context)")
    parser.add_argument("--context", choices=VOWEL_KEYS, default=None, metavar="VOWEL",
                        help="with --robot: the vowel whose context to replay")
    parser.add_argument("--db", type=Path, default=None, help="SQLite database (default data/babbler.sqlite3)")
    add_rendering_options(parser, voice_default=None)
    parser.set_defaults(func=run)


def _target_setting(args: argparse.Namespace) -> tuple[HLParams, str]:
    vowel = get_vowel(args.vowel)
    return vowel_target(vowel.key, args.voice), f"/{vowel.ipa}/ as in {vowel.keyword!r}"


def _learned_setting(args: argparse.Namespace) -> tuple[HLParams, str]:
    from babbler.brain.replay import learned_action
    from babbler.mouth import from_unit
    from babbler.paths import DEFAULT_DB
    from babbler.store import StoreError, open_store

    db = args.db or DEFAULT_DB
    if not db.is_file():
        raise UsageError(f"no database at {db}")
    try:
        with open_store(db) as store:
            learned = learned_action(store, args.robot, args.context)
    except (LookupError, ValueError, StoreError) as error:
        raise UsageError(str(error)) from None
    args.voice = args.voice or learned.voice
    vowel = get_vowel(args.context)
    return from_unit(learned.action), (f"robot {args.robot}'s /{vowel.ipa}/ (context {learned.context_id}, "
                                       f"found by {learned.found_by})")


def run(args: argparse.Namespace) -> int:
    if args.robot is not None:
        if args.context is None or args.vowel is not None:
            raise UsageError("with --robot, name the vowel with --context VOWEL (and no positional VOWEL)")
        hl, description = _learned_setting(args)
    elif args.vowel is None:
        raise UsageError("name a VOWEL, or --robot ID --context VOWEL")
    else:
        args.voice = args.voice or "man"
        hl, description = _target_setting(args)
    return write_rendering(args, hl, description)
