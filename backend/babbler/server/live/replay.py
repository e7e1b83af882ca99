"""A robot's brain from the store, for the server: the tick loop's one resume path.

:meth:`babbler.brain.session.TeachingSession.resume` loads the newest checkpoint (any of
its shapes, :mod:`babbler.brain.checkpoint`) and replays the events logged after it: tick
rows on their logged ear and time, reward rows from the log, undo events ignored (the
learner keeps what it learned; see :mod:`babbler.server.live.session`). A mismatch between
a recomputed tick or reward and the log is counted (``mismatches``) and logged, never fatal:
the robot opens with the recomputed brain and the server checkpoints it at once.
"""

from __future__ import annotations

from babbler.brain.session import Pacing, TeachingSession
from babbler.store import Store
from babbler.teachers.robot import DEFAULT_VOICE_RMS

__all__ = ["restore_brain"]


def restore_brain(store: Store, robot_id: int, voice_rms: float = DEFAULT_VOICE_RMS,
                  pacing: Pacing | None = None) -> TeachingSession:
    """Robot ``robot_id``'s tick loop where its log ends (``brain``, ``utterance_rows``,
    ``replayed``, ``mismatches``, ``latest``: the newest time in the checkpoint or the log).

    ``pacing``: the robot's when its checkpoint and store session name none.

    Raises:
        NotFoundError: no such robot.
        ValueError: the checkpoint does not hold a valid brain.
    """
    return TeachingSession.resume(store, robot_id, checkpoint_every=0, voice_rms=voice_rms, pacing=pacing)
