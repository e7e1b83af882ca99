"""Live robots: real-time ticks for connected pages (one session per robot).

- :mod:`.session` — :class:`LiveSession`: peers, locks, threads, broadcasting the robot's tick loop;
- :mod:`.hub` — :class:`LiveHub`: opens a robot for its first page, closes it after its last;
- :mod:`.replay` — the robot's loop from the store (:meth:`TeachingSession.resume`);
- :mod:`.microphone` — :class:`MicrophoneContext`: what the robot last heard the teacher say;
- :mod:`.views` — PCA coordinates, formants, log spectrum and the teacher's aim shown per tick.
"""

from babbler.brain.checkpoint import checkpoint_tree
from babbler.server.live.hub import LiveHub
from babbler.server.live.microphone import MicrophoneContext
from babbler.server.live.replay import restore_brain
from babbler.server.live.session import LiveSession, Peer, RobotClock

__all__ = ["LiveHub", "LiveSession", "MicrophoneContext", "Peer", "RobotClock", "checkpoint_tree", "restore_brain"]
