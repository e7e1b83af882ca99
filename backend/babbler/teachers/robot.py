"""Every robot teacher by name: the person at the page and the synthetic vowel teachers.

:func:`build_teacher` is what the tick loop's resume path and the server call to make the
teacher a store session names; the synthetic teachers' own registry is
:data:`babbler.teachers.vowel_teachers.TEACHERS`.
"""

from __future__ import annotations

from typing import Any

from babbler.body import Body
from babbler.teachers.human import HumanTeacher
from babbler.teachers.port import RobotTeacher
from babbler.teachers.vowel_teachers import TEACHERS, create_teacher

__all__ = ["DEFAULT_VOICE_RMS", "ROBOT_TEACHERS", "build_teacher"]

ROBOT_TEACHERS = (HumanTeacher.name, *TEACHERS)
DEFAULT_VOICE_RMS = 0.01  # -40 dBFS (the server's Settings.voice_rms default)
SYNTHETIC_OPTIONS = ("seed", "error", "abstain", "delay")


def build_teacher(name: str, body: Body, options: dict[str, Any], voice_rms: float = DEFAULT_VOICE_RMS
                  ) -> RobotTeacher:
    """The robot teacher ``name`` for ``body``, from a store session's ``options``.

    Parameters
    ----------
    name : str
        One of :data:`ROBOT_TEACHERS`.
    body : Body
        The robot's body (its voice sets the synthetic teachers' targets).
    options : dict
        Synthetic teachers: ``vowels`` (list of str) and optionally ``seed``, ``error``,
        ``abstain``, ``delay`` (s); other keys are ignored. The human teacher takes none.
    voice_rms : float
        The human teacher's voice threshold (RMS, full scale 1.0).

    Raises
    ------
    ValueError
        An unknown name, or options the teacher refuses.
    """
    if name == HumanTeacher.name:
        return HumanTeacher(body.silence_features, voice_rms)
    if name not in TEACHERS:
        raise ValueError(f"unknown teacher {name!r}; choose one of {', '.join(ROBOT_TEACHERS)}")
    if not isinstance(options.get("vowels"), (list, tuple)):
        raise ValueError(f"the {name} teacher needs a list of vowels")
    chosen = {key: options[key] for key in SYNTHETIC_OPTIONS if options.get(key) is not None}
    return create_teacher(name, body, tuple(options["vowels"]), **chosen)
