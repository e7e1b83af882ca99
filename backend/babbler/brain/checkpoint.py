"""The one checkpoint shape of a teaching session, and the reading of older ones.

A checkpoint tree is ``{"brain": <Brain.state_dict()>, "loop": <loop state>}``, the loop
state holding everything else a resumed session needs (all plain values):

======================  ==============================================================
``now``                 when the next tick is due (s, the session's clock)
``clock``               the newest time the session had seen (a live robot's clock floor)
``air``, ``air_is_self``, ``air_cue``
                        what fills the coming second: audio (n,) float32 or None, whether
                        it is the robot's own voice, the ear cue (715,) or None
``utterance_rows``      [[brain utterance id, store row id], ...], oldest first
``awaiting``, ``turn``  turn-taking: the utterance whose reward is awaited; whether the
                        robot's turn has just begun (its reward ended the wait)
``session_id``          the store session
``pacing``              {"mode", "tick_seconds", "turn_timeout"}
``teacher``             {"name", "options", "state"}: the registry name, the options it
                        was built with, its ``state_dict()`` (None: rebuild it fresh)
======================  ==============================================================

Two older shapes still restore (:func:`read_checkpoint` migrates them):
``{"brain", "teacher", "session", "session_id"}`` written by ``babbler train`` (the
scheduled rewards then lived in ``session``), and ``{"brain", "live"}`` written by the live
server (no teacher state: the server built a fresh teacher on every opening anyway).
"""

from __future__ import annotations

from typing import Any

__all__ = ["checkpoint_tree", "read_checkpoint"]


def checkpoint_tree(brain_state: dict[str, Any], loop_state: dict[str, Any] | None = None) -> dict[str, Any]:
    """The checkpoint tree of a brain state and a loop state ({} for a brain that never ticked in a loop)."""
    return {"brain": brain_state, "loop": loop_state or {}}


def read_checkpoint(tree: Any) -> tuple[dict[str, Any], dict[str, Any]]:
    """(brain state, loop state) of a checkpoint tree of any shape; missing loop keys are left out.

    Raises
    ------
    ValueError
        The tree holds no brain, or its loop part is not a mapping.
    """
    if not isinstance(tree, dict) or not isinstance(tree.get("brain"), dict):
        raise ValueError("a checkpoint must hold a 'brain' mapping")
    if "loop" in tree:
        if not isinstance(tree["loop"], dict):
            raise ValueError("a checkpoint's 'loop' must be a mapping")
        return tree["brain"], tree["loop"]
    if isinstance(tree.get("session"), dict):
        return tree["brain"], _from_training(tree)
    if isinstance(tree.get("live"), dict):
        return tree["brain"], _from_live(tree["live"])
    return tree["brain"], {}


def _from_training(tree: dict[str, Any]) -> dict[str, Any]:
    session = tree["session"]
    loop = {key: session[key] for key in ("now", "air", "air_is_self", "air_cue", "utterance_rows") if key in session}
    loop["clock"] = session.get("now", 0.0)
    loop["session_id"] = tree.get("session_id")
    teacher_state = tree.get("teacher")
    if isinstance(teacher_state, dict):
        # The rewards the teacher had scheduled were the session's; they are the teacher's own now.
        teacher_state = {**teacher_state, "scheduled": session.get("rewards", []),
                         "reward_seq": session.get("reward_seq", len(session.get("rewards", [])))}
    loop["teacher"] = {"name": None, "options": None, "state": teacher_state}
    return loop


def _from_live(live: dict[str, Any]) -> dict[str, Any]:
    loop: dict[str, Any] = {"utterance_rows": live.get("utterance_rows") or []}
    if "clock" in live:
        loop["clock"] = live["clock"]
    if "pacing" in live or "tick_seconds" in live:
        loop["pacing"] = {key: value for key, value in
                          (("mode", live.get("pacing")), ("tick_seconds", live.get("tick_seconds"))) if value is not None}
    if "teacher" in live:
        loop["teacher"] = {"name": live["teacher"], "options": live.get("teacher_options"), "state": None}
    return loop
