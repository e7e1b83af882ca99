"""Learners: ask/tell searchers of the unit action box driven by Good / None / Bad.

Public entry points (stable, for outside harnesses too)::

    from babbler import learners
    learners.names()                                   # ("preference", "pbr", "dudc", "hcgs", ...)
    learner = learners.create("default", dim=10, start=x0, seed=0, repair=None)   # the project's default
    x = learner.propose(); learner.feedback("good")    # see babbler.learners.base
    state = learner.state_dict(); same = learners.restore(state)

Implementations are imported lazily, so importing this package stays cheap. A new learner is
usable by every harness once :func:`babbler.learners.check.check_learner` passes on it; optional
abilities are declared as Protocols in :mod:`babbler.learners.abilities`.
"""

from __future__ import annotations

import importlib
from typing import Any

import numpy as np

from babbler.learners.base import LABELS, Label, Learner, ProtocolError, Repair

__all__ = ["DEFAULT", "LABELS", "Label", "Learner", "ProtocolError", "Repair", "create", "is_known", "names", "resolve", "resolve_saved",
           "restore"]

# registry name -> "module:class"; the first is the project's default (see DEFAULT).
_REGISTRY: dict[str, str] = {
    "preference": "babbler.learners.preference.learner:PreferenceLearner",
    "pbr": "babbler.learners.pbr:PBRLearner",
    "dudc": "babbler.learners.dudc:DUDC",
    "hcgs": "babbler.learners.hcgs:HCGS",
    "cmaes": "babbler.learners.cmaes:CMAES",
}
DEFAULT = next(iter(_REGISTRY))
# "default" names the project's default learner when creating one. In a saved state it is the
# name PBR carried while it was the default, so a state saved then restores as PBR.
_LEGACY_STATE_NAMES = {"default": "pbr"}


def resolve(name: str) -> str:
    """The registry name ``name`` stands for: ``"default"`` is :data:`DEFAULT`, any other is itself."""
    return DEFAULT if name == "default" else name


def resolve_saved(name: str) -> str:
    """The registry name a *saved* learner name stands for (``"default"`` saved before PBR was replaced is PBR)."""
    return _LEGACY_STATE_NAMES.get(name, name)


def is_known(name: str) -> bool:
    """Whether ``name`` is a registry name or ``"default"``."""
    return resolve(name) in _REGISTRY


def names() -> tuple[str, ...]:
    """Registry names of every learner, :data:`DEFAULT` first."""
    return tuple(_REGISTRY)


def _learner_class(name: str) -> type[Learner]:
    name = resolve(name)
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
    state = {**state, "name": resolve_saved(str(state.get("name")))}
    cls = _learner_class(str(state["name"]))
    learner = cls(dim=int(state["dim"]), start=np.asarray(state["start"]), seed=int(state["seed"]), repair=repair,
                  **state.get("options", {}))
    learner.load_state_dict(state)
    return learner
