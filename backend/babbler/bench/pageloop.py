"""A person teaching through the page: the listener hears what the page plays and presses its buttons.

Shared by ``babbler bench page`` (:mod:`babbler.bench.page`) and the end-to-end test
``tests/e2e/test_listener_teaches.py``. Given a Playwright page on the real server, :func:`teach_vowel`

1. installs :data:`EAR_SCRIPT` before the page loads: it wraps ``AudioBufferSourceNode.start`` and
   ``stop`` and keeps a copy of every buffer the page hands its AudioContext, with
   ``performance.now()`` when it started and ended and how much of it played (a newer sound cuts
   the one before). That is the harness's ear: the PCM the page really played, not the server's copy;
2. creates a robot with the page's form (its default learner and voice), turns the microphone off,
   chooses the vowel in *Teaching*, presses *Hear the target* and takes the sound the page plays
   as the listener's target (the vowel in the robot's own voice: the tracker's bias cancels,
   :meth:`~babbler.teachers.listener.ListenerPercept.from_audio`), then presses *Start teaching*;
3. for every robot utterance the page plays to its end: tracks its formants
   (:class:`~babbler.teachers.listener.ListenerPercept`, Bark F1-F3; it never sees HL parameters),
   names the nearest vowel (:func:`babbler.perceived_vowel.nearest_vowel` on the heard F1, F2), and
   a :class:`Manner` turns the distance into a label — comparative with a JND
   (:class:`~babbler.teachers.rules.ComparativeRule`), sometimes an undecided None — pressed on
   the page's Good / None / Bad button a hesitation after the sound ended.

The page is opened with ``?probe`` only to log what it acknowledged (which utterance a press
named, its status); the listener decides on the captured sound alone.
"""

from __future__ import annotations

import base64
import re
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from babbler.ear.resample import TARGET_RATE, get_resampler
from babbler.perceived_vowel import hear
from babbler.teachers.listener import ListenerPercept
from babbler.teachers.port import Utterance
from babbler.teachers.rules import ComparativeRule

#: The rate the listener hears at (Hz): the robot's own, for which the formant tracker's LPC order is set.
LISTEN_RATE = TARGET_RATE
#: Bark: within this of the target the vowel is "within 1 Bark" (the page's "close" band).

#: A vowel is held when at least this share of the last minute's utterances is within 1 Bark / heard as itself.
HOLD_SHARE = 0.8
HOLD_WINDOW_S = 60.0

EAR_SCRIPT = r"""
(() => {
  const heard = [];
  const proto = AudioBufferSourceNode.prototype;
  const start = proto.start;
  const stop = proto.stop;
  proto.start = function (...args) {
    const buffer = this.buffer;
    if (buffer !== null) {
      const ctx = this.context;
      const sound = { seq: heard.length, rate: buffer.sampleRate, data: buffer.getChannelData(0).slice(),
                      startedAt: performance.now(), from: ctx.currentTime, endedAt: null, played: 0 };
      const end = () => {
        if (sound.endedAt !== null) return;
        sound.endedAt = performance.now();
        sound.played = Math.min(buffer.length, Math.round((ctx.currentTime - sound.from) * buffer.sampleRate));
      };
      this.addEventListener('ended', end);
      this.__babblerEnd = end;
      heard.push(sound);
    }
    return start.apply(this, args);
  };
  proto.stop = function (...args) {
    if (this.__babblerEnd) this.__babblerEnd();
    return stop.apply(this, args);
  };
  const base64 = (floats) => {
    const bytes = new Uint8Array(floats.buffer, floats.byteOffset, floats.byteLength);
    let text = '';
    for (let i = 0; i < bytes.length; i += 0x8000) text += String.fromCharCode(...bytes.subarray(i, i + 0x8000));
    return btoa(text);
  };
  // Ended sounds from seq `from` on (each handed over once, then dropped), and the page's clock.
  window.__babblerEar = (from) => {
    const out = [];
    for (const s of heard.slice(from)) {
      if (s.endedAt === null) break;
      if (s.data !== null) {
        out.push({ seq: s.seq, rate: s.rate, startedAt: s.startedAt, endedAt: s.endedAt, full: s.data.length,
                   pcm: base64(s.data.subarray(0, s.played)) });
        s.data = null;
      }
    }
    return { now: performance.now(), started: heard.length, sounds: out };
  };
})();
"""


@dataclass(frozen=True)
class Sound:
    """One buffer the page played: ``audio`` (n,) float32 at :data:`LISTEN_RATE` (the part that played);
    page-clock times in ms."""

    seq: int
    audio: np.ndarray
    started_at: float
    ended_at: float
    cut: bool  # a newer sound (or a stop) ended it before its last sample


def _to_listen_rate(samples: np.ndarray, rate: int) -> np.ndarray:
    """The page's samples at the listener's rate, by the ear's own resampler."""
    if rate == LISTEN_RATE or samples.size == 0:
        return samples
    return get_resampler(int(rate)).resample(np.asarray(samples, dtype=np.float64)).astype(np.float32)


class PageEar:
    """Reads what :data:`EAR_SCRIPT` captured in ``page`` (install it with :meth:`install` before ``goto``)."""

    def __init__(self, page: Any) -> None:
        self.page = page
        self.next_seq = 0
        self.started = 0
        self.offset_ms = 0.0  # page clock minus this process's monotonic clock

    @staticmethod
    def install(page: Any) -> "PageEar":
        page.add_init_script(EAR_SCRIPT)
        return PageEar(page)

    def poll(self) -> list[Sound]:
        """The sounds that ended since the last poll, oldest first."""
        got = self.page.evaluate(f"window.__babblerEar({self.next_seq})")
        self.offset_ms = float(got["now"]) - time.monotonic() * 1000.0
        self.started = int(got["started"])
        sounds = []
        for s in got["sounds"]:
            pcm = np.frombuffer(base64.b64decode(s["pcm"]), dtype="<f4")
            sounds.append(Sound(int(s["seq"]), _to_listen_rate(pcm, int(s["rate"])), float(s["startedAt"]),
                                float(s["endedAt"]), pcm.size < int(s["full"]) - 1))
            self.next_seq = int(s["seq"]) + 1
        return sounds

    def page_now(self) -> float:
        """The page's ``performance.now()`` (ms), from the offset seen at the last poll."""
        return time.monotonic() * 1000.0 + self.offset_ms

    def next_sound(self, timeout_s: float = 15.0) -> Sound:
        """The next sound that ends (RuntimeError after ``timeout_s``)."""
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            sounds = self.poll()
            if sounds:
                return sounds[0]
            time.sleep(0.05)
        raise RuntimeError(f"the page played nothing to its end within {timeout_s} s")


@dataclass(frozen=True)
class Manner:
    """How the person presses: a comparative rule with a JND, hesitation, and sometimes undecided.

    Attributes
    ----------
    jnd : float, Bark
        Better than the previous utterance by more than this: Good; worse by more: Bad; else None.
    hesitation : (float, float), s
        A press comes uniformly this long after the sound ended.
    undecided : float in [0, 1]
        Probability of pressing None whatever was heard.
    """

    jnd: float = 0.3
    hesitation: tuple[float, float] = (0.5, 1.0)
    undecided: float = 0.1


@dataclass(frozen=True)
class Judged:
    """What the listener made of one sound."""

    distance: float  # the listener's own: Bark F1-F3 to the target (listener.SILENT_DISTANCE when nothing was heard)
    formants: tuple[float, float, float] | None  # Hz, the heard F1-F3
    nearest: str | None  # the vowel it sounds like (babbler.perceived_vowel, in the robot's voice)
    nearest_bark: float | None  # the one criterion's distance to that vowel (mean Bark over F1-F3)
    learned: bool  # learned as the taught vowel by the one criterion (babbler.perceived_vowel)
    label: str


class PageListener:
    """The perceptual listener of the teacher family with a person's :class:`Manner`.

    Parameters
    ----------
    vowel : str
        The vowel taught (what "learned" is judged against).
    target : Sound
        The target vowel as the page played it (*Hear the target*).
    voice : str
        The robot's voice (the nearest vowel is named among that voice's targets).
    manner : Manner
    rng : numpy.random.Generator
        Hesitations and undecided presses.
    """

    def __init__(self, vowel: str, target: Sound, voice: str, manner: Manner, rng: np.random.Generator) -> None:
        self.percept = ListenerPercept.from_audio(target.audio, LISTEN_RATE)
        self.vowel, self.voice, self.manner, self.rng = vowel, voice, manner, rng
        self.rule: ComparativeRule | None = None

    def judge(self, sound: Sound) -> Judged:
        """Hear ``sound``: its distance, nearest vowel and the label to press."""
        distance = self.percept.distance(Utterance(sound.seq, np.empty(0), sound.audio, LISTEN_RATE))
        hearing = hear(sound.audio, LISTEN_RATE, self.voice)
        heard, match = hearing.formants, hearing.vowel
        if self.rule is None:
            self.rule = ComparativeRule(distance, jnd=self.manner.jnd, absolute=True)
        label = self.rule.judge(distance)
        if self.rng.random() < self.manner.undecided:
            label = "none"
        return Judged(round(float(distance), 3), None if heard is None else tuple(round(float(f), 1) for f in heard),
                      match, None if match is None else round(hearing.distances[match], 3),
                      hearing.learned(self.vowel), label)

    def hesitation(self) -> float:
        """Seconds from the end of a sound to the press."""
        low, high = self.manner.hesitation
        return float(self.rng.uniform(low, high))


@dataclass(frozen=True)
class Press:
    """One utterance heard and the press it got; ``t`` is seconds from Start to the sound's end."""

    t: float
    distance: float
    nearest: str | None
    nearest_bark: float | None
    label: str
    formants: tuple[float, float, float] | None
    cut: bool
    learned: bool = False  # learned as the taught vowel (babbler.perceived_vowel)
    page_bark: float | None = None  # what the page's progress tile showed for it ("now", Bark from the vowel)
    heard_id: int | None = None  # the utterance the page said it played (probe), when matched
    named_id: int | None = None  # the utterance the page's click named
    status: str | None = None  # the server's ack ("applied", "late", …), None if none came


@dataclass
class VowelRun:
    """One robot taught one vowel through the page."""

    vowel: str
    voice: str
    robot_id: int
    seconds: float
    target_formants: tuple[float, float, float]
    pacing: str
    presses: list[Press] = field(default_factory=list)
    strip: dict[str, float | None] = field(default_factory=dict)  # the page's progress tile: now / best (Bark)

    def summary(self) -> dict[str, Any]:
        """Time to the first utterance learned (:mod:`babbler.perceived_vowel`: within 1 Bark of the vowel and
        heard as it), and the last minute's shares learned and heard as itself (see :data:`HOLD_SHARE`)."""
        within = [p for p in self.presses if p.learned]
        itself = within
        last = [p for p in self.presses if p.t >= self.seconds - HOLD_WINDOW_S]
        share_within = _share(last, lambda p: p.learned)
        share_itself = _share(last, lambda p: p.nearest == self.vowel)
        labels = {label: sum(p.label == label for p in self.presses) for label in ("good", "none", "bad")}
        return {
            "vowel": self.vowel, "voice": self.voice, "robot_id": self.robot_id, "pacing": self.pacing,
            "seconds": self.seconds, "utterances": len(self.presses), "presses": labels,
            "first_within_s": within[0].t if within else None,
            "first_within_as_itself_s": itself[0].t if itself else None,
            "best_bark": min((p.distance for p in self.presses), default=None),
            "last_minute_utterances": len(last),
            "last_minute_median_bark": None if not last else round(float(np.median([p.distance for p in last])), 3),
            "last_minute_within": share_within,
            "last_minute_as_itself": share_itself,
            "last_minute_heard_as": _counts(p.nearest for p in last),
            "held": share_within is not None and share_itself is not None
                    and share_within >= HOLD_SHARE and share_itself >= HOLD_SHARE,
            "acks": _counts(p.status for p in self.presses),
            "named_other": sum(p.named_id is not None and p.heard_id is not None and p.named_id != p.heard_id
                               for p in self.presses),
            "page_strip": self.strip,
        }

    def to_dict(self) -> dict[str, Any]:
        return {"summary": self.summary(), "target_formants": self.target_formants,
                "utterances": [asdict(p) for p in self.presses]}


def _share(presses: list[Press], test: Callable[[Press], bool]) -> float | None:
    return None if not presses else round(sum(map(test, presses)) / len(presses), 3)


def _counts(values: Any) -> dict[str, int]:
    out: dict[str, int] = {}
    for value in values:
        out[str(value)] = out.get(str(value), 0) + 1
    return out


@dataclass(frozen=True)
class PagePacing:
    """A pacing chosen in the page's session panel (None in :func:`teach_vowel`: the page's default)."""

    mode: str  # "continuous" or "turn-taking"
    tick_seconds: float

    def text(self) -> str:
        """As the page shows it (``data-testid="pacing"``)."""
        return f"{self.mode}, {self.tick_seconds:g} s"


_PROBE = "window.babblerProbe.teaching"
_TILE_NUMBER = r"(\d+(?:\.\d+)?)"


def _create_robot(page: Any, name: str) -> tuple[int, str]:
    from playwright.sync_api import expect

    page.get_by_test_id("robot-name").fill(name)
    page.get_by_test_id("create-robot").click()
    message = page.get_by_test_id("robot-message")
    expect(message).to_contain_text(f"Created {name} (robot ", timeout=30_000)
    # "Created NAME (robot ID, LEARNER, VOICE).": the voice the server gave it (the form's may still be loading)
    voice = message.inner_text().rsplit(",", 1)[1].strip(" .)")
    return int(page.get_by_test_id("robot-select").input_value()), voice


def _hear_target(page: Any, ear: PageEar, vowel: str) -> Sound:
    page.get_by_test_id("teaching-vowel").select_option(vowel)
    page.get_by_test_id("hear-target").click()
    target = ear.next_sound()
    if target.cut:
        raise RuntimeError("the target vowel was cut short while it played")
    return target


def _start(page: Any, pacing: PagePacing | None) -> None:
    from playwright.sync_api import expect

    page.get_by_test_id("start").click()
    expect(page.get_by_test_id("conn-state")).to_have_text("connected", timeout=30_000)
    if pacing is not None:
        page.get_by_test_id("pacing-mode").select_option(pacing.mode)
        page.get_by_test_id("tick-seconds").fill(f"{pacing.tick_seconds:g}")
        page.get_by_test_id("apply-pacing").click()
        expect(page.get_by_test_id("pacing")).to_have_text(pacing.text(), timeout=10_000)


def read_strip(page: Any, vowel: str) -> dict[str, float | None]:
    """The page's progress tile for ``vowel``: ``{"now", "best"}`` in Bark as shown (None where absent)."""
    tile = page.get_by_test_id(f"progress-{vowel}")
    if tile.count() == 0:
        return {"now": None, "best": None}
    out: dict[str, float | None] = {}
    for part in ("now", "best"):
        found = re.search(_TILE_NUMBER, tile.locator(f".progress-{part}").inner_text())
        out[part] = None if found is None else float(found.group(1))
    return out


def _attach_page_log(page: Any, presses: list[Press], starts: list[float]) -> list[Press]:
    """Each press with the utterance the page played (by start time), the one its click named and the ack."""
    log = page.evaluate(f"({{ plays: {_PROBE}.plays.filter(p => p.kind === 0 && p.startedAt !== null), "
                        f"clicks: {_PROBE}.clicks, acks: {_PROBE}.acks }})")
    clicks = iter(log["clicks"])
    out = []
    for press, started in zip(presses, starts):
        play = min(log["plays"], key=lambda p: abs(p["startedAt"] - started), default=None)
        heard = None if play is None or abs(play["startedAt"] - started) > 100 else int(play["utteranceId"])
        named = status = None
        if press.label in ("good", "none", "bad"):
            click = next(clicks, None)
            named = None if click is None or click["utteranceId"] is None else int(click["utteranceId"])
            ack = next((a for a in log["acks"] if a["utterance_id"] == named and a["label"] == press.label), None)
            status = None if ack is None else str(ack["status"])
        out.append(Press(**{**asdict(press), "heard_id": heard, "named_id": named, "status": status}))
    return out


def teach_vowel(page: Any, vowel: str, seconds: float, manner: Manner, rng: np.random.Generator,
                pacing: PagePacing | None = None, on_press: Callable[[Press], None] | None = None,
                until: Callable[[Press], bool] | None = None) -> VowelRun:
    """Teach ``vowel`` to a new robot through ``page`` for ``seconds`` (see the module docstring).

    ``page`` is a Playwright page on the server (``base_url`` set), on which :meth:`PageEar.install`
    has not been called yet; ``on_press`` is told of every utterance heard, as it is judged; the
    teaching stops early once ``until(press)`` is true (the run's ``seconds`` are then the time taught).
    """
    ear = PageEar.install(page)
    page.goto("/?probe")
    robot_id, voice = _create_robot(page, f"Listener {vowel} {time.time_ns() % 10**9}")
    page.get_by_test_id("mic-off").click()
    target = _hear_target(page, ear, vowel)
    listener = PageListener(vowel, target, voice, manner, rng)
    ear.poll()
    t0 = ear.page_now()  # from the press on Start: every utterance the page plays from then on is heard
    _start(page, pacing)
    presses: list[Press] = []
    starts: list[float] = []
    done = False
    while not done and ear.page_now() - t0 < seconds * 1000.0:
        sounds = ear.poll()
        for k, sound in enumerate(sounds):
            judged = listener.judge(sound)
            newest = k == len(sounds) - 1
            shown = read_strip(page, vowel)["now"] if newest else None
            if newest:
                time.sleep(max(0.0, sound.ended_at + 1000.0 * listener.hesitation() - ear.page_now()) / 1000.0)
                page.get_by_test_id(f"reward-{judged.label}").click()
            press = Press(round((sound.ended_at - t0) / 1000.0, 3), judged.distance, judged.nearest,
                          judged.nearest_bark, judged.label if newest else "unpressed", judged.formants, sound.cut,
                          judged.learned, shown)
            presses.append(press)
            starts.append(sound.started_at)
            if on_press is not None:
                on_press(press)
            done = done or (until is not None and until(press))
        if not sounds:
            time.sleep(0.03)
    taught = min(float(seconds), (ear.page_now() - t0) / 1000.0)
    page.wait_for_timeout(500)  # the last press's ack
    return VowelRun(vowel, voice, robot_id, round(taught, 3), tuple(round(float(f), 1) for f in listener.percept.target),
                    "default" if pacing is None else pacing.text(), _attach_page_log(page, presses, starts),
                    read_strip(page, vowel))
