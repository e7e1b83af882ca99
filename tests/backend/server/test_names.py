"""Robot names: unique up to case and spaces; a friendly free one when none is given."""

from __future__ import annotations

import random

from babbler.server.names import friendly_name, name_taken


def test_a_name_is_taken_whatever_its_case_and_spacing() -> None:
    assert name_taken("  sunny   OTTER", ["Sunny Otter"])
    assert not name_taken("Sunny Otters", ["Sunny Otter"])


def test_friendly_names_avoid_every_taken_one_and_number_themselves_when_all_are_used() -> None:
    rng = random.Random(3)
    taken: list[str] = []
    for _ in range(300):
        name = friendly_name(taken, rng)
        assert not name_taken(name, taken)
        taken.append(name)
    assert any(name.split()[-1].isdigit() for name in taken)  # 16 x 16 pairs, then numbers
