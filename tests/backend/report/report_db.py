"""Report test data: databases written with the Store API alone, so the tests do not depend on the learners.

A synthetic robot answers each vowel from its own context: the first answer is the voice's
rest posture, each later one moves a fixed fraction of the way to the target, except every
fourth, a detour halfway back to the rest posture (all convex combinations of feasible
points, so always feasible, and real postures: rendered, they sound like the rest posture
at first and like the vowel in the end, so a vowel is learned at a real tick). Rewards follow
the distance (Good when it shrank below the best so far, Bad otherwise); a silent tick (a new
context) precedes each context.
"""

from __future__ import annotations

import numpy as np
from babbler.body import Body
from babbler.store import Store, TickRecord

VOICE = "child"


def _context(rng: np.random.Generator) -> np.ndarray:
    return rng.standard_normal(725).astype(np.float32)


def write_robot(
    store: Store,
    *,
    vowels: tuple[str, ...] = ("i", "a"),
    answers: int = 30,
    step: float = 0.2,
    human: bool = False,
    tagged: bool = False,
    name: str = "Ada",
) -> int:
    """Create a robot taught ``vowels`` (``answers`` each, interleaved) and return its id.

    ``human``: a human teacher: no distance is logged, rewards alternate Good, None, Good, Bad, and
    the target only when ``tagged`` (the teacher tagged the vowel it wanted).
    """
    body = Body(VOICE)
    rng = np.random.default_rng(7)
    robot = store.create_robot(name, "default", VOICE, {"seed": 0})
    teacher = "web" if human else "stage2"
    session = store.start_session(robot, teacher, {} if human else {"vowels": list(vowels)}, started_at=0.0)
    tick = 0
    for number, vowel in enumerate(vowels):
        store.record_tick(TickRecord(session, robot, tick, number, True, _context(rng), None, None, teacher,
                                     None, None, float(tick)))
        tick += 1
    actions = {vowel: body.rest_action.copy() for vowel in vowels}
    previous = {vowel: np.inf for vowel in vowels}
    human_labels = ("good", "none", "good", "bad")
    for answer in range(answers):
        for number, vowel in enumerate(vowels):
            target = body.target_action(vowel)
            detour = answer % 4 == 3 and answer < answers - 1  # a worse probe now and then, rewarded Bad
            action = actions[vowel] + 0.5 * (body.rest_action - actions[vowel]) if detour else actions[vowel]
            distance = float(np.linalg.norm(action - target))
            row = store.record_tick(TickRecord(
                session, robot, tick, number, False, _context(rng), action, body.hl_values(action), teacher,
                vowel if tagged or not human else None, None if human else distance, float(tick),
            ))
            if human:
                label = human_labels[answer % len(human_labels)]
            else:
                label = "good" if distance < previous[vowel] else "bad"
            if answer < answers - 1:  # the newest answer is still waiting for its reward
                store.record_reward(row, label, teacher, float(tick) + 1.0, True)
            if not detour:
                previous[vowel] = distance
                actions[vowel] = action + step * (target - action)
            tick += 1
    store.update_robot_stats(robot, ticks=tick, contexts=len(vowels))
    return robot

