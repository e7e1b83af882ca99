"""Headless training: a new robot, a synthetic teacher, a session, and what was learned.

Used by ``babbler train`` and the benchmarks. Whether a vowel is learned is the one criterion of
:mod:`babbler.perceived_vowel`, on the sound of each answer: within 1 Bark (mean over F1-F3) of
the vowel's target in the robot's voice and identified as that vowel. Per vowel the summary gives
``learned_at`` (the first tick an answer was learned), ``answers_to_learn`` (the teacher's
judgements of that vowel up to and including it), and over the vowel's answers in the last
:data:`~babbler.perceived_vowel.HOLD_TICKS` ticks, ``recent_bark`` (their median distance) and ``recent_learned`` (the share
learned); ``hl`` is the last answer's HL setting; ``held`` is true when every one of them was
learned. With ``stop_when_converged`` a run
stops as soon as every vowel is held (learned, and learned in every answer of the last
:data:`HOLD_TICKS` ticks).
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from tqdm import tqdm

from babbler.brain.brain import Brain, BrainConfig
from babbler.brain.session import Pacing, TeachingSession
from babbler.perceived_vowel import HOLD_TICKS, hear
from babbler.store import Store, open_store
from babbler.teachers.robot import build_teacher



@dataclass(frozen=True)
class TrainingRequest:
    """Everything ``babbler train`` takes (see its ``--help`` for the meaning of each)."""

    vowels: tuple[str, ...] = ("a", "e", "i", "ae", "u")
    teacher: str = "stage1"
    learner: str = "default"
    voice: str = "child"
    error: float = 0.0
    abstain: float = 0.0
    delay: float = 0.0
    pacing: str = "continuous"
    tick_seconds: float = 1.0
    realtime: bool = False
    max_ticks: int = 3000
    stop_when_converged: bool = True
    seed: int = 0
    db: Path = Path("data/babbler.sqlite3")
    name: str | None = None

    def __post_init__(self) -> None:
        if self.max_ticks < 1:
            raise ValueError(f"max_ticks must be >= 1, got {self.max_ticks}")


def open_session(request: TrainingRequest, store: Store) -> TeachingSession:
    """Create the robot, its brain, the teacher and a logged session."""
    config = BrainConfig(learner=request.learner, voice=request.voice, seed=request.seed)
    brain = Brain.create(config)
    options = {"vowels": list(request.vowels), "seed": request.seed, "error": request.error,
               "abstain": request.abstain, "delay": request.delay}
    teacher = build_teacher(request.teacher, brain.body, options)
    robot_id = store.create_robot(request.name or f"{request.teacher}-{config.learner}-{request.seed}",
                                  learner=config.learner, voice=request.voice, config=config.to_dict())
    session_id = store.start_session(robot_id, teacher=request.teacher, config={
        "vowels": list(request.vowels), "error": request.error, "abstain": request.abstain,
        "delay": request.delay, "pacing": request.pacing, "tick_seconds": request.tick_seconds,
    })
    pacing = Pacing(mode=request.pacing, tick_seconds=request.tick_seconds, realtime=request.realtime)
    return TeachingSession(brain, teacher, store, robot_id, session_id, pacing, teacher_options=options)


def reopen_session(store: Store, robot_id: int) -> TeachingSession:
    """The robot's newest session, rebuilt from its checkpoint and the events logged after it.

    Raises
    ------
    ValueError
        the robot has no session or no checkpoint to resume from.
    RuntimeError
        the recomputed ticks disagree with the log (the run is not reproducible).
    """
    if not store.list_sessions(robot_id) or store.latest_checkpoint(robot_id) is None:
        raise ValueError(f"robot {robot_id} has no session with a checkpoint to resume")
    session = TeachingSession.resume(store, robot_id)
    if session.mismatches:
        raise RuntimeError(f"resuming robot {robot_id} diverged from its log at {session.mismatches} events: "
                           "the run is not reproducible")
    return session


@dataclass(frozen=True)
class _Heard:
    """One answer as the criterion hears it: its Hearing, the distance to the wanted vowel, whether learned."""

    formants: tuple[float, float, float] | None
    heard_as: str | None
    bark: float
    ok: bool


def _recent(answers: list[tuple[int, _Heard]], last_tick: int) -> list[_Heard]:
    """The answers of the last :data:`HOLD_TICKS` ticks up to ``last_tick`` (``answers`` in tick order)."""
    # From the end: the stop test runs on every answered tick, and a scan of all answers made it quadratic.
    recent = []
    for tick, heard in reversed(answers):
        if tick <= last_tick - HOLD_TICKS:
            break
        recent.append(heard)
    return recent[::-1]


def _held(answers: list[tuple[int, _Heard]], last_tick: int) -> bool:
    """Learned in every answer of the last :data:`HOLD_TICKS` ticks, which began after the first answer."""
    if not answers or answers[0][0] > last_tick - HOLD_TICKS:
        return False
    recent = _recent(answers, last_tick)
    return bool(recent) and all(h.ok for h in recent)


def _vowel_summary(answers: list[tuple[int, _Heard]], first: tuple[int, int] | None, last_tick: int) -> dict[str, Any]:
    """Summary of one vowel from its answers ``[(tick, Hearing)]`` and its first learned ``(tick, answer)``."""
    if not answers:
        return {"learned_at": None, "answers_to_learn": None, "answers": 0, "formants": [None, None, None],
                "heard_as": None, "bark": None, "recent_bark": None, "recent_learned": None, "held": False}
    recent = _recent(answers, last_tick) or [answers[-1][1]]
    return {
        "learned_at": None if first is None else first[0],
        "answers_to_learn": None if first is None else first[1],
        "answers": len(answers),
        "formants": [None, None, None] if recent[-1].formants is None else [round(f, 1) for f in recent[-1].formants],
        "heard_as": recent[-1].heard_as,
        "bark": recent[-1].bark,
        "recent_bark": float(np.median([h.bark for h in recent])),
        "recent_learned": float(np.mean([h.ok for h in recent])),
        "held": _held(answers, last_tick),
    }


def _hear_answer(audio: np.ndarray | None, sample_rate: int, voice: str, vowel: str) -> _Heard:
    hearing = hear(audio, sample_rate, voice, (vowel,))
    distance = hearing.distance_to(vowel)
    return _Heard(hearing.formants, hearing.heard_as, float("inf") if distance is None else round(distance, 4),
                  hearing.learned(vowel))


def train(request: TrainingRequest, progress: bool = True, resume_robot: int | None = None) -> dict[str, Any]:
    """Run a training session (or resume robot ``resume_robot``'s); returns ``babbler train --json``'s summary.

    ``silent`` in the summary counts the answers in which nothing vowel-like was heard.
    """
    request.db.parent.mkdir(parents=True, exist_ok=True)
    with open_store(request.db) as store:
        session = open_session(request, store) if resume_robot is None else reopen_session(store, resume_robot)
        body, voice = session.brain.body, session.brain.config.voice
        answers: dict[str, list[tuple[int, _Heard]]] = {v: [] for v in request.vowels}
        last_hl: dict[str, dict[str, float] | None] = {v: None for v in request.vowels}
        first: dict[str, tuple[int, int] | None] = {v: None for v in request.vowels}
        bar = tqdm(total=request.max_ticks, desc="training", unit="tick", disable=not progress, leave=False)
        bar.update(session.brain.tick_count)
        while session.brain.tick_count < request.max_ticks:
            report = session.step()
            bar.update(1)
            judgement = report.judgement
            if judgement is None or judgement.vowel not in answers:
                continue
            heard = _hear_answer(report.result.audio, body.sample_rate, voice, judgement.vowel)
            answers[judgement.vowel].append((report.result.tick, heard))
            last_hl[judgement.vowel] = report.result.hl
            if heard.ok and first[judgement.vowel] is None:
                first[judgement.vowel] = (report.result.tick, len(answers[judgement.vowel]))
                bar.set_postfix_str(f"{sum(f is not None for f in first.values())}/{len(first)} vowels learned")
            if request.stop_when_converged and all(_held(answers[v], report.result.tick) for v in request.vowels):
                break
        bar.close()
        session.checkpoint()
        store.end_session(session.session_id)
        last_tick = session.brain.tick_count - 1
        vowels = {v: {**_vowel_summary(answers[v], first[v], last_tick), "hl": last_hl[v]} for v in request.vowels}
        silent = sum(1 for v in request.vowels for _, h in answers[v] if h.formants is None)
        return {"robot": session.robot_id, "ticks": session.brain.tick_count, "voice": voice,
                "learner": session.brain.config.learner, "silent": silent,
                "answers": sum(len(a) for a in answers.values()), "vowels": vowels}
