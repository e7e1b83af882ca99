"""Teachers: who labels the robot's utterances Good / None / Bad.

- :class:`TriStateJudge` (``judge.py``): the exact bar/prev labelling rule on a distance.
- :class:`NoisyChannel` (``channel.py``): label errors and abstentions.
- ST-1 (``st1.py``): the synthetic teacher of the Table 6.1 benchmark —
  :func:`draw_episode`, :class:`ST1Teacher`, :func:`drive`, :func:`run_episode`.
- The teacher family (``family.py``): percept x rule x channel judges under registry names
  (:func:`teacher_names`, :func:`make_teacher`); :func:`run_teacher_episode` (``episode.py``)
  runs one box episode of any learner under any of them; :func:`check_teacher` (``check.py``)
  checks a registered teacher against the :class:`~babbler.teachers.port.Judge` contract.

The family's names are imported on first use: they need the mouth and the ear (scipy.signal),
which ST-1 alone does not.
"""

import importlib
from typing import Any

from babbler.teachers.channel import NoisyChannel
from babbler.teachers.judge import TriStateJudge
from babbler.teachers.st1 import (
    CONVERGENCE_FACTOR,
    DEFAULT_CAP,
    PLACEMENT_CODES,
    TABLE_PLACEMENTS,
    EpisodeDraw,
    EpisodeResult,
    Response,
    ST1Teacher,
    draw_episode,
    draw_target,
    drive,
    euclidean,
    run_episode,
)

__all__ = [
    "CONVERGENCE_FACTOR", "DEFAULT_CAP", "PLACEMENT_CODES", "TABLE_PLACEMENTS", "EpisodeDraw", "EpisodeResult",
    "NoisyChannel", "Response", "ST1Teacher", "Teacher", "TeacherEpisode", "TriStateJudge", "check_teacher",
    "draw_episode", "draw_target", "drive", "euclidean", "make_teacher", "run_episode", "run_teacher_episode",
    "teacher_names",
]

# name -> (module, attribute), imported lazily by __getattr__.
_LAZY: dict[str, tuple[str, str]] = {
    "Teacher": ("babbler.teachers.family", "Teacher"),
    "make_teacher": ("babbler.teachers.family", "make_teacher"),
    "teacher_names": ("babbler.teachers.family", "names"),
    "TeacherEpisode": ("babbler.teachers.episode", "TeacherEpisode"),
    "run_teacher_episode": ("babbler.teachers.episode", "run_teacher_episode"),
    "check_teacher": ("babbler.teachers.check", "check_teacher"),
}


def __getattr__(name: str) -> Any:
    if name not in _LAZY:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    module_name, attribute = _LAZY[name]
    return getattr(importlib.import_module(module_name), attribute)
