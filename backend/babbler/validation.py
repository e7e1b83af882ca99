"""The checks of values that come from outside: one function per kind of value, used at the edges.

Each check returns the value in its canonical type (a ``float``, an ``int``, the stripped text)
or raises :class:`~babbler.errors.InvalidInput` (:class:`~babbler.errors.WrongType` for a value
of the wrong type, :class:`~babbler.errors.TooLarge` for one over a size limit) with a message
that names the value (``name``) and says what it must be. Pure functions: no state, no I/O.

The REST and WebSocket models (pydantic) call these from their validators; the store, the
teachers, the mouth and the server's settings call them on their inputs. Registries stay with
their owners: a vowel key is checked against :data:`babbler.mouth.vowels.VOWEL_KEYS`, a voice
against :data:`babbler.mouth.voices.VOICE_NAMES`.
"""

from __future__ import annotations

import json
import math
import numbers
import unicodedata
from collections.abc import Collection
from typing import Any

import numpy as np

from babbler.errors import InvalidInput, TooLarge, WrongType

__all__ = [
    "MAX_NAME_CHARS",
    "audio",
    "finite",
    "integer",
    "json_size",
    "name_text",
    "one_of",
    "rate",
    "sample_rate",
    "shown_text",
    "text",
    "voice",
    "vowel",
]

MAX_NAME_CHARS = 100
"""The longest robot name (and any other short text a person types and others see)."""

# Controls (C0, C1 such as U+0085), format characters (bidi overrides such as U+202E, zero-width
# characters), surrogates, private-use and unassigned code points, line and paragraph separators.
_UNSHOWN_CATEGORIES = frozenset({"Cc", "Cf", "Cs", "Co", "Cn", "Zl", "Zp"})


def _is_real(value: Any) -> bool:
    return isinstance(value, numbers.Real) and not isinstance(value, (bool, np.bool_))


def finite(value: Any, name: str, low: float | None = None, high: float | None = None, *,
           low_open: bool = False, high_open: bool = False) -> float:
    """``value`` as a finite float, within ``[low, high]`` when given (open ends with ``low_open`` /
    ``high_open``); booleans are refused."""
    if not _is_real(value):
        raise WrongType(f"{name} must be a number, got {type(value).__name__}")
    number = float(value)
    if not math.isfinite(number):
        raise InvalidInput(f"{name} must be a finite number, got {value!r}")
    below = low is not None and (number <= low if low_open else number < low)
    above = high is not None and (number >= high if high_open else number > high)
    if below or above:
        raise InvalidInput(f"{name} must be {_interval(low, high, low_open, high_open)}, got {value!r}")
    return number


def _interval(low: float | None, high: float | None, low_open: bool, high_open: bool) -> str:
    def shown(bound: float) -> str:
        return f"{bound:g}" if isinstance(bound, float) else str(bound)

    if high is None:
        return f"{'>' if low_open else '>='} {shown(low)}"  # type: ignore[arg-type]
    if low is None:
        return f"{'<' if high_open else '<='} {shown(high)}"
    return f"in {'(' if low_open else '['}{shown(low)}, {shown(high)}{')' if high_open else ']'}"


def rate(value: Any, name: str) -> float:
    """A probability or fraction: a float in [0, 1]."""
    if not _is_real(value):
        raise WrongType(f"{name} must be a probability (a number), got {type(value).__name__}")
    if not 0.0 <= float(value) <= 1.0:  # NaN fails too
        raise InvalidInput(f"{name} must be a probability in [0, 1], got {value!r}")
    return float(value)


def integer(value: Any, name: str, low: int | None = 1, high: int | None = None) -> int:
    """``value`` as an int in ``[low, high]`` (``None``: unbounded on that side); booleans and floats
    are refused, numpy integers accepted."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Integral):
        raise WrongType(f"{name} must be an integer, got {type(value).__name__}")
    number = int(value)
    if (low is not None and number < low) or (high is not None and number > high):
        raise InvalidInput(f"{name} must be an integer {_interval(low, high, False, False)}, got {value!r}")
    return number


def text(value: Any, name: str) -> str:
    """A non-empty string."""
    if not isinstance(value, str):
        raise WrongType(f"{name} must be a str, got {type(value).__name__}")
    if not value:
        raise InvalidInput(f"{name} must not be empty")
    return value


def shown_text(value: str, name: str) -> str:
    """Text that people see as written: no character that is invisible, reorders what follows, breaks a
    line, or is no character at all (a lone surrogate); the message names the first one."""
    for index, char in enumerate(value):
        if unicodedata.category(char) in _UNSHOWN_CATEGORIES:
            raise InvalidInput(f"{name} may not hold U+{ord(char):04X} (character {index + 1}): it is not shown "
                               "as written (a control, an invisible or direction-changing character)")
    return value


def name_text(value: Any, name: str, max_chars: int = MAX_NAME_CHARS) -> str:
    """A name people read (a robot's): non-empty text of at most ``max_chars`` characters, each shown
    as written (:func:`shown_text`). Returned as given: callers decide about surrounding spaces."""
    text(value, name)
    if len(value) > max_chars:
        raise TooLarge(f"{name} is {len(value)} characters long, over the limit of {max_chars}")
    return shown_text(value, name)


def one_of(value: Any, name: str, choices: Collection[Any]) -> Any:
    """``value`` when it is one of ``choices``, else a message listing them."""
    try:
        if value in choices:
            return value
    except TypeError:  # an unhashable value is in no set of names
        pass
    raise InvalidInput(f"unknown {name} {value!r} (choose one of {', '.join(map(str, choices))})")


def vowel(key: Any) -> str:
    """A vowel key of :data:`babbler.mouth.vowels.VOWEL_KEYS` ("a", "e", "i", "ae", "u", …)."""
    from babbler.mouth.vowels import VOWEL_KEYS  # the registry reads the shared data on import

    return one_of(key, "vowel", VOWEL_KEYS)


def voice(name: Any) -> str:
    """A voice of :data:`babbler.mouth.voices.VOICE_NAMES` ("man", "woman", "child")."""
    from babbler.mouth.voices import VOICE_NAMES

    return one_of(name, "voice", VOICE_NAMES)


def sample_rate(value: Any, low: int, high: int, name: str = "sample_rate") -> int:
    """A sample rate: an integer number of Hz in ``[low, high]``."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Integral):
        raise WrongType(f"{name} must be an integer number of Hz, got {value!r}")
    if not low <= value <= high:
        raise InvalidInput(f"{name}={value} Hz is outside [{low}, {high}] Hz")
    return int(value)


def audio(samples: Any, name: str = "audio", max_samples: int | None = None) -> np.ndarray:
    """Mono audio: a finite 1-D float array of at most ``max_samples`` samples, as float64 ``(n,)``."""
    try:
        array = np.asarray(samples, dtype=np.float64)
    except (TypeError, ValueError):
        raise WrongType(f"{name} must be an array of numbers") from None
    if array.ndim != 1:
        raise InvalidInput(f"{name} must be a 1-D array of samples, got shape {array.shape}")
    if max_samples is not None and array.size > max_samples:
        raise TooLarge(f"{name} has {array.size} samples, more than {max_samples}")
    if not np.all(np.isfinite(array)):
        raise InvalidInput(f"{name} holds {int(np.sum(~np.isfinite(array)))} NaN or infinite samples")
    return array


def json_size(value: Any, name: str, max_bytes: int) -> int:
    """The size of ``value`` as compact JSON (bytes), at most ``max_bytes``."""
    try:
        size = len(json.dumps(value, separators=(",", ":"), allow_nan=False).encode("utf-8"))
    except (TypeError, ValueError) as error:
        raise InvalidInput(f"{name} must be plain JSON: {error}") from None
    if size > max_bytes:
        raise TooLarge(f"{name} is {size} bytes of JSON, over the limit of {max_bytes}")
    return size
