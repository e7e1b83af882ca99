"""Robot names: unique on a server (compared without case), and a friendly one when none is given.

A friendly name is an adjective and an animal ("Sunny Otter"); when every pair is taken a
number follows ("Sunny Otter 2"). Pure functions of the names already taken.
"""

from __future__ import annotations

import random
from collections.abc import Iterable

__all__ = ["friendly_name", "name_taken"]

_ADJECTIVES = ("Sunny", "Brave", "Quiet", "Happy", "Clever", "Gentle", "Lucky", "Swift", "Merry", "Bright",
               "Calm", "Jolly", "Curious", "Kind", "Bold", "Witty")
_ANIMALS = ("Otter", "Robin", "Panda", "Koala", "Fox", "Owl", "Lynx", "Puffin", "Heron", "Badger", "Gecko",
            "Wombat", "Finch", "Seal", "Hare", "Lemur")


def _key(name: str) -> str:
    return " ".join(name.split()).casefold()


def name_taken(name: str, taken: Iterable[str]) -> bool:
    """Whether ``name`` equals one of ``taken`` up to case and repeated spaces."""
    key = _key(name)
    return any(_key(other) == key for other in taken)


def friendly_name(taken: Iterable[str], rng: random.Random | None = None) -> str:
    """An adjective-animal name not in ``taken`` (a number is added once all pairs are used)."""
    rng = rng or random.Random()
    used = {_key(name) for name in taken}
    pairs = [f"{a} {b}" for a in _ADJECTIVES for b in _ANIMALS]
    free = [p for p in pairs if _key(p) not in used]
    if free:
        return rng.choice(free)
    base = rng.choice(pairs)
    number = 2
    while _key(f"{base} {number}") in used:
        number += 1
    return f"{base} {number}"
