"""Teachers: who labels the robot's utterances Good / None / Bad.

- :class:`TriStateJudge` (``judge.py``): the exact bar/prev labelling rule on a distance.
- :class:`NoisyChannel` (``channel.py``): label errors and abstentions.
- ST-1 (``st1.py``): the synthetic teacher of the Table 6.1 benchmark —
  :func:`draw_episode`, :class:`ST1Teacher`, :func:`drive`, :func:`run_episode`.
- The teacher family (``family.py``): percept x rule x channel judges under registry names
  (:func:`teacher_names`, :func:`make_teacher`); :func:`run_teacher_episode` (``episode.py``)
  runs one box episode of any learner under any of them; :func:`check_teacher` (``check.py``)
  checks a registered teacher against the :class:`~babbler.teachers.port.Judge` contract.
"""

from babbler.teachers.channel import NoisyChannel
from babbler.teachers.episode import TeacherEpisode, run_teacher_episode
from babbler.teachers.family import Teacher, make_teacher
from babbler.teachers.family import names as teacher_names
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
    "NoisyChannel", "Response", "ST1Teacher", "Teacher", "TeacherEpisode", "TriStateJudge", "draw_episode",
    "draw_target", "drive", "euclidean", "make_teacher", "run_episode", "run_teacher_episode", "teacher_names",
]
