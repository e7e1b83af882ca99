"""``babbler bench page``: the perceptual listener teaches vowels through the page, in headless Chromium.

It starts ``python -m babbler serve`` (a temporary database, a free loopback port, the built page
from ``frontend/dist``), opens Debian's ``/usr/bin/chromium`` headless with Playwright and, per
vowel, a fresh browser context in which :func:`babbler.bench.pageloop.teach_vowel` creates a robot
through the page and teaches it as a person would: hearing what the page plays, pressing Good /
None / Bad a moment after each sound. It prints a table per vowel (time to the first utterance
within 1 Bark, the last minute's shares within 1 Bark and heard as itself) and writes every
utterance (time, Bark distance heard, nearest vowel, label, ack) to ``--out``.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from babbler.bench._common import free_port
from babbler.bench.server_process import start_server, stop_server
from babbler.bench.pageloop import HOLD_SHARE, Manner, PagePacing, teach_vowel
from babbler.paths import FRONTEND_DIST, REPO_ROOT

CHROMIUM = "/usr/bin/chromium"
CHROMIUM_FLAGS = ["--disable-gpu", "--no-first-run", "--disable-background-networking", "--disable-component-update",
                  "--disable-sync", "--autoplay-policy=no-user-gesture-required"]
DEFAULT_VOWELS = ("a", "i", "u")
DEFAULT_OUT = REPO_ROOT / "results" / "bench_page.json"


def register(benchmarks: argparse._SubParsersAction) -> None:
    parser = benchmarks.add_parser("page", help="the perceptual listener teaches /a/, /i/, /u/ through the page in "
                                   "headless Chromium (time to 1 Bark, held in the last minute)")
    parser.add_argument("--vowels", default=",".join(DEFAULT_VOWELS), help="comma-separated (default a,i,u)")
    parser.add_argument("--seconds", type=float, default=300.0, help="teaching time per vowel (default 300)")
    parser.add_argument("--pacing", choices=("continuous", "turn-taking"), default=None,
                        help="choose this pacing in the page (default: the page's own)")
    parser.add_argument("--tick", type=float, default=1.0, help="tick seconds with --pacing (default 1)")
    parser.add_argument("--jnd", type=float, default=Manner.jnd, help=f"Bark (default {Manner.jnd})")
    parser.add_argument("--hesitation", type=float, nargs=2, default=Manner.hesitation, metavar=("MIN", "MAX"),
                        help="seconds from a sound's end to the press (default 0.5 1.0)")
    parser.add_argument("--undecided", type=float, default=Manner.undecided,
                        help=f"share of None pressed whatever was heard (default {Manner.undecided})")
    parser.add_argument("--seed", type=int, default=0, help="the listener's hesitations and undecided presses")
    parser.add_argument("--out", type=Path, default=DEFAULT_OUT, help="JSON of every utterance and the summaries")
    parser.add_argument("--json", action="store_true", help="print the summaries as JSON")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    vowels = [v.strip() for v in args.vowels.split(",") if v.strip()]
    manner = Manner(jnd=args.jnd, hesitation=tuple(args.hesitation), undecided=args.undecided)
    pacing = None if args.pacing is None else PagePacing(args.pacing, args.tick)
    result = bench_page(vowels, args.seconds, manner, pacing, args.seed)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(result, indent=1) + "\n")
    summaries = [r["summary"] for r in result["vowels"]]
    print(json.dumps(summaries, indent=1) if args.json else table(summaries))
    print(f"bench page: wrote {args.out}", file=sys.stderr)
    return 0


def bench_page(vowels: list[str], seconds: float, manner: Manner, pacing: PagePacing | None,
               seed: int) -> dict[str, Any]:
    """Teach each of ``vowels`` to its own robot for ``seconds``; ``{"config", "vowels": [VowelRun.to_dict()]}``."""
    from playwright.sync_api import sync_playwright
    from tqdm import tqdm

    if not (FRONTEND_DIST / "index.html").is_file():
        raise RuntimeError(f"{FRONTEND_DIST}/index.html is missing: build the page (cd frontend && npm run build)")
    if not os.access(CHROMIUM, os.X_OK):
        raise RuntimeError(f"{CHROMIUM} is missing: apt-get install chromium")
    rng = np.random.default_rng(seed)
    runs = []
    with tempfile.TemporaryDirectory(prefix="babbler-bench-page-") as folder:
        port = free_port()
        process, _ = start_server(Path(folder), port, None, str(Path(folder) / "page.sqlite3"), "page",
                                  env={"BABBLER_FRONTEND_DIST": str(FRONTEND_DIST)})
        try:
            with sync_playwright() as playwright, tqdm(total=round(seconds * len(vowels)), unit="s",
                                                       desc="bench page", file=sys.stderr) as bar:
                browser = playwright.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_FLAGS)
                for k, vowel in enumerate(vowels):
                    context = browser.new_context(base_url=f"http://127.0.0.1:{port}",
                                                  viewport={"width": 1920, "height": 1080})

                    def advance(press: Any, k: int = k) -> None:
                        bar.n = min(round(seconds * (k + 1)), round(seconds * k + max(0.0, press.t)))
                        bar.set_postfix_str(f"/{vowel}/ {press.distance:.1f} Bark, {press.label}", refresh=False)
                        bar.refresh()

                    try:
                        runs.append(teach_vowel(context.new_page(), vowel, seconds, manner, rng, pacing, advance))
                    finally:
                        context.close()
                    bar.n = round(seconds * (k + 1))
                    bar.refresh()
                browser.close()
        finally:
            stop_server(process)
    config = {"seconds": seconds, "pacing": "default" if pacing is None else pacing.text(), "seed": seed,
              "manner": {"jnd": manner.jnd, "hesitation": list(manner.hesitation), "undecided": manner.undecided},
              "hold_share": HOLD_SHARE}
    return {"config": config, "vowels": [r.to_dict() for r in runs]}


def table(summaries: list[dict[str, Any]]) -> str:
    """One line per vowel: first within 1 Bark, the last minute's shares, held or missed."""
    def seconds(value: float | None) -> str:
        return "never" if value is None else f"{value:.0f} s"

    lines = [f"{'vowel':>5}  {'utt':>4}  {'first <=1 Bark':>14}  {'as itself':>9}  {'best':>5}  "
             f"{'last min <=1':>12}  {'as itself':>9}  {'median':>6}  result"]
    for s in summaries:
        within, itself = s["last_minute_within"], s["last_minute_as_itself"]
        lines.append(f"{'/' + s['vowel'] + '/':>5}  {s['utterances']:>4}  {seconds(s['first_within_s']):>14}  "
                     f"{seconds(s['first_within_as_itself_s']):>9}  {s['best_bark'] or float('nan'):>5.2f}  "
                     f"{(within or 0) * 100:>11.0f}%  {(itself or 0) * 100:>8.0f}%  "
                     f"{s['last_minute_median_bark'] or float('nan'):>6.2f}  {'held' if s['held'] else 'missed'}")
    return "\n".join(lines)
