"""Headless training: a new robot, a synthetic teacher, a session, and what was learned.

Used by ``babbler train`` and the benchmarks. Convergence per vowel is the ST-1 criterion
in the teacher's own metric: the first tick at which an answer to that vowel comes within
1/20 of the start distance (the robot's rest posture to the vowel's target) — unit-HL
distance for stage 1 and 2, cepstral distance for the listening teacher
(:class:`~babbler.teachers.vowel_teachers.Judgement`).

How close each vowel got is reported too, as fractions of that start distance in the same
metric: ``recent_ratio``, the median over the vowel's last :data:`RECENT_ANSWERS` answers (what
the robot says now), and ``closest_ratio``, its best single answer.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from tqdm import tqdm

from babbler.acoustics import measure_formants
from babbler.brain.brain import Brain, BrainConfig
from babbler.brain.session import Pacing, TeachingSession
from babbler.store import Store, open_store
from babbler.teachers.robot import build_teacher

# The closing distance is the median over this many of a vowel's last answers: one answer's distance carries
# the rendering's own noise (for the listening teacher 0.19-0.32 cepstral units at the target).
RECENT_ANSWERS = 50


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
    robot_id = store.create_robot(request.name or f"{request.teacher}-{request.learner}-{request.seed}",
                                  learner=request.learner, voice=request.voice, config=config.to_dict())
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


def train(request: TrainingRequest, progress: bool = True, resume_robot: int | None = None) -> dict[str, Any]:
    """Run a training session (or resume robot ``resume_robot``'s); returns ``babbler train --json``'s summary."""
    request.db.parent.mkdir(parents=True, exist_ok=True)
    with open_store(request.db) as store:
        session = open_session(request, store) if resume_robot is None else reopen_session(store, resume_robot)
        converged_at: dict[str, int | None] = {v: None for v in request.vowels}
        last_action: dict[str, Any] = {}
        last_utterance: dict[str, int] = {}
        recent: dict[str, deque[float]] = {v: deque(maxlen=RECENT_ANSWERS) for v in request.vowels}
        closest: dict[str, float] = {}
        bar = tqdm(total=request.max_ticks, desc="training", unit="tick", disable=not progress, leave=False)
        bar.update(session.brain.tick_count)
        while session.brain.tick_count < request.max_ticks:
            report = session.step()
            bar.update(1)
            judgement = report.judgement
            if judgement is not None:
                last_action[judgement.vowel] = report.result.action
                last_utterance[judgement.vowel] = report.result.utterance_id
                ratio = judgement.judged_distance / session.teacher.start_distance(judgement.vowel)
                recent[judgement.vowel].append(ratio)
                closest[judgement.vowel] = min(ratio, closest.get(judgement.vowel, np.inf))
                if judgement.converged and converged_at[judgement.vowel] is None:
                    converged_at[judgement.vowel] = report.result.tick
                    bar.set_postfix_str(f"{sum(t is not None for t in converged_at.values())}/{len(converged_at)} vowels")
            if request.stop_when_converged and all(t is not None for t in converged_at.values()):
                break
        bar.close()
        session.checkpoint()
        store.end_session(session.session_id)
        body = session.brain.body
        vowels: dict[str, Any] = {}
        for vowel in request.vowels:
            action = last_action.get(vowel)
            if action is None:
                vowels[vowel] = {"converged_at": None, "hl": None, "formants": [None, None, None],
                                 "recent_ratio": None, "closest_ratio": None}
                continue
            audio = body.utter(action, seed=last_utterance[vowel])
            vowels[vowel] = {
                "converged_at": converged_at[vowel],
                "hl": body.hl_values(action),
                "formants": measure_formants(audio, body.sample_rate, count=3),
                "recent_ratio": float(np.median(recent[vowel])),
                "closest_ratio": closest[vowel],
            }
        return {"robot": session.robot_id, "ticks": session.brain.tick_count, "vowels": vowels}
