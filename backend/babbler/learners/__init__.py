"""Learners: ask/tell searchers of the unit action box driven by Good / None / Bad.

Public entry points (stable, for outside harnesses too)::

    from babbler import learners
    learners.names()                                   # ("dudc", "hcgs", "default", ...)
    learner = learners.create("default", dim=10, start=x0, seed=0, repair=None)
    x = learner.propose(); learner.feedback("good")    # see babbler.learners.base
    state = learner.state_dict(); same = learners.restore(state)

Implementations are imported lazily, so importing this package stays cheap.
"""

from __future__ import annotations

import importlib
from typing import Any

import numpy as np

from babbler.learners.base import LABELS, Label, Learner, ProtocolError, Repair

__all__ = ["LABELS", "Label", "Learner", "ProtocolError", "Repair", "create", "names", "restore"]

# registry name -> "module:class"; "default" is the project's own design, the best by `babbler bench table61`.
_REGISTRY: dict[str, str] = {
    "default": "babbler.learners.default:DefaultLearner",
    "dudc": "babbler.learners.dudc:DUDC",
    "hcgs": "babbler.learners.hcgs:HCGS",
    "cmaes": "babbler.learners.cmaes:CMAES",
}


def names() -> tuple[str, ...]:
    """Registry names of every learner, ``"default"`` first."""
    return tuple(_REGISTRY)


def _learner_class(name: str) -> type[Learner]:
    if name not in _REGISTRY:
        raise ValueError(f"unknown learner {name!r}; choose one of {', '.join(_REGISTRY)}")
    module_name, class_name = _REGISTRY[name].split(":")
    return getattr(importlib.import_module(module_name), class_name)


def create(
    name: str,
    dim: int,
    start: np.ndarray,
    seed: int,
    repair: Repair | None = None,
    **options: Any,
) -> Learner:
    """A new learner ``name`` in ``[0,1]^dim`` starting at ``start`` (dim,), seeded by ``seed``.

    ``options`` are the learner's own keyword parameters (validated by it).
    """
    return _learner_class(name)(dim=dim, start=start, seed=seed, repair=repair, **options)


def restore(state: dict[str, Any], repair: Repair | None = None) -> Learner:
    """Rebuild a learner from :meth:`Learner.state_dict`, continuing exactly where it stopped."""
    cls = _learner_class(str(state.get("name")))
    learner = cls(dim=int(state["dim"]), start=np.asarray(state["start"]), seed=int(state["seed"]), repair=repair,
                  **state.get("options", {}))
    learner.load_state_dict(state)
    return learner
