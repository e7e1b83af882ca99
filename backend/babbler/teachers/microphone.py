"""What the robot last heard the teacher say: the microphone stream as a context.

Design (human teacher mode). The page streams its microphone as binary frames of kind 2,
at any rate and chunk size; they go through the streaming ear
(:class:`babbler.ear.FrameQueue`, resampled to 11025 Hz, 55 cepstral frames kept). The
robot answers **what it last heard the teacher say**: each chunk whose RMS reaches the
voice threshold (:attr:`babbler.server.settings.Settings.voice_rms`, -40 dBFS by default)
snapshots the queue's newest second, and that snapshot is the context's ear input until
the teacher speaks again. Silence after speech does not erase it, so a tick that falls in
a pause still answers the last vowel; before the teacher has said anything the ear input
is one second of silence. An utterance counts once it has lasted
:data:`MIN_VOICED_SECONDS` of voiced chunks, or when it ends (the next chunk is not voice)
if it is shorter: a tick that falls in the first instants of a vowel still answers the
vowel before, instead of a few frames of onset (docs/decisions/one-vowel-one-context.md).

Cost. Chunks are only *queued* when they arrive (a finiteness and rate check and their RMS,
in the socket's audio worker thread: :class:`babbler.server.ws._AudioLane`); the ear runs when the robot needs its input (:meth:`MicrophoneContext.ear`,
once per tick, in the tick's worker thread): the queued chunks go through the ear in as few
pushes as the voiced chunk and rate changes allow — the stream up to the last voiced chunk,
a snapshot, then the rest. That is the same stream, cut differently (the frames agree to
round-off), at a fraction of the cost of ten small pushes a second. At most
:data:`MAX_PENDING_SECONDS` of audio waits (a paused robot's page keeps streaming): beyond,
the queue is heard at once.

Echo. The page must not let the robot hear itself as the teacher: while it plays the
robot's voice it either sends nothing or sends its frames *flagged* — a kind-2 frame whose
header's utterance-id field is not 0 names the utterance that was playing. Flagged frames
keep the stream's timeline (they are heard as silence) but never count as voice.
"""

from __future__ import annotations

import threading

import numpy as np

from babbler.ear import FrameQueue
from babbler.ear.resample import validate_sample_rate

__all__ = ["MAX_PENDING_SECONDS", "MIN_VOICED_SECONDS", "MicrophoneContext"]

MAX_PENDING_SECONDS = 2.0
MIN_VOICED_SECONDS = 0.15


class MicrophoneContext:
    """The teacher's voice as the robot's ear input.

    Args:
        silence: (715,) the ear vector of silence (the body's ``silence_features``).
        voice_rms: RMS (full scale 1.0) from which a chunk counts as voice.

    Thread safety: :meth:`push` (a socket's audio thread; several pages may push at once) and
    :meth:`ear` (the tick's worker thread) may run at the same time.
    """

    def __init__(self, silence: np.ndarray, voice_rms: float) -> None:
        self._silence = np.asarray(silence, dtype=np.float64)
        self.voice_rms = float(voice_rms)
        self._lock = threading.Lock()  # the chunks waiting, and the counters
        self._hearing = threading.Lock()  # one pass of the ear at a time (the queue and the voice)
        self._chunks: list[tuple[int, np.ndarray, bool]] = []  # (rate, samples, voiced), oldest first
        self._pending_seconds = 0.0
        self._queue: FrameQueue | None = None
        self._voice: np.ndarray | None = None
        self._candidate: np.ndarray | None = None  # the newest second of an utterance too short to count yet
        self._utterance_seconds = 0.0  # voiced seconds of the utterance being heard
        self._voice_heard = False
        self.chunks_heard = 0
        self.voiced_chunks = 0

    @property
    def has_voice(self) -> bool:
        """Whether the teacher has been heard since the session opened."""
        return self._voice_heard

    def push(self, samples: np.ndarray, sample_rate: int, echo: bool = False) -> bool:
        """Hear one chunk (n,) float at ``sample_rate`` Hz; returns whether it counted as voice.

        A change of rate restarts the stream. ``echo`` marks a chunk recorded while the
        robot's voice played: heard as silence. Raises ValueError (nothing changed) for a
        rate the ear refuses or samples that are not finite.
        """
        samples = np.asarray(samples, dtype=np.float64)
        if samples.size == 0:
            return False
        if samples.ndim != 1:
            raise ValueError(f"microphone chunks must be 1-D, got shape {samples.shape}")
        if not np.all(np.isfinite(samples)):
            raise ValueError("microphone samples must be finite")
        rate = validate_sample_rate(sample_rate)  # 4000-384000 Hz, as the ear takes
        if echo:
            samples = np.zeros_like(samples)
        voiced = not echo and float(np.sqrt(np.mean(samples * samples))) >= self.voice_rms
        with self._lock:
            self._chunks.append((rate, samples, voiced))
            self._pending_seconds += samples.size / rate
            self.chunks_heard += 1
            if voiced:
                self.voiced_chunks += 1
                self._voice_heard = True
            overdue = self._pending_seconds > MAX_PENDING_SECONDS
        if overdue:
            self._hear_pending()
        return voiced

    def ear(self) -> np.ndarray:
        """(715,) float64: the newest second that held the teacher's voice, or silence."""
        self._hear_pending()
        voice = self._voice
        return (self._silence if voice is None else voice).copy()

    def _hear_pending(self) -> None:
        with self._hearing:
            with self._lock:
                chunks, self._chunks = self._chunks, []
                self._pending_seconds = 0.0
            done = 0
            for index, snapshot in self._snapshot_points(chunks):
                self._stream(chunks[done : index + 1])
                done = index + 1
                assert self._queue is not None
                heard = self._queue.latest_second()
                if snapshot:
                    self._voice, self._candidate = heard, None
                else:
                    self._candidate = heard
            self._stream(chunks[done:])

    def _snapshot_points(self, chunks: list[tuple[int, np.ndarray, bool]]) -> list[tuple[int, bool]]:
        """Where the ear's newest second must be read: (chunk index, True to make it the voice now /
        False to keep it as the candidate of an utterance still under MIN_VOICED_SECONDS).

        Also publishes a candidate whose utterance an unvoiced chunk has ended, and keeps the
        running utterance's voiced seconds.
        """
        points: list[tuple[int, bool]] = []
        for index, (rate, samples, voiced) in enumerate(chunks):
            if not voiced:
                if points and not points[-1][1]:
                    points[-1] = (points[-1][0], True)
                elif not points and self._candidate is not None:
                    self._voice, self._candidate = self._candidate, None
                self._utterance_seconds = 0.0
                continue
            self._utterance_seconds += samples.size / rate
            long_enough = self._utterance_seconds >= MIN_VOICED_SECONDS
            last_of_stretch = index + 1 == len(chunks) or not chunks[index + 1][2]
            if not long_enough or last_of_stretch:
                # A later point supersedes: a voice, every earlier one; a candidate, earlier candidates.
                points = [] if long_enough else [p for p in points if p[1]]
                points.append((index, long_enough))
        return points

    def _stream(self, chunks: list[tuple[int, np.ndarray, bool]]) -> None:
        """Push ``chunks`` through the ear, one push per run of equal rate (a new rate restarts it)."""
        start = 0
        while start < len(chunks):
            rate = chunks[start][0]
            stop = start
            while stop < len(chunks) and chunks[stop][0] == rate:
                stop += 1
            if self._queue is None or self._queue.sample_rate != rate:
                self._queue = FrameQueue(rate)
            self._queue.push(np.concatenate([samples for _, samples, _ in chunks[start:stop]]))
            start = stop
