"""The page's microphone as the robot's context: see :mod:`babbler.teachers.microphone`."""

from babbler.teachers.microphone import MAX_PENDING_SECONDS, MicrophoneContext

__all__ = ["MAX_PENDING_SECONDS", "MicrophoneContext"]
