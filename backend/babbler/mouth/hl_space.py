"""The robot's motor space: ten HL (high-level, HLsyn-style) controls and the unit action box.

Controls, in this fixed order (the order of every 10-vector in Babbler):

======  =======  ===============  ========  ==================================================
name    unit     range            default   meaning
======  =======  ===============  ========  ==================================================
f0      Hz       [50, 500]        120       fundamental frequency before the ps adjustment
f1      Hz       [180, 1300]      500       1st natural frequency of the closed vocal tract
f2      Hz       [550, 3300]      1500      2nd natural frequency
f3      Hz       [1200, 4800]     2500      3rd natural frequency
f4      Hz       [2400, 4990]     3500      4th natural frequency
ag      mm²      [0, 40]          4         area of the membranous (vibrating) glottis
ap      mm²      [0, 15]          0         area of the posterior glottal chink
ps      cm H2O   [0, 20]          8         subglottal pressure
al      mm²      [0, 100]         100       lip opening area
an      mm²      [0, 100]         0         velopharyngeal (nasal) port area
======  =======  ===============  ========  ==================================================

Ranges follow [SB91]/[HS02] and the KLSYN88 formant limits [KK90]; the f2 ceiling is raised
from 3000 to 3300 Hz [ours] so that Peterson & Barney's children's /i/ (F2 = 3200 Hz) fits.
Defaults are the reference (man's) posture of synth.md §1; per-voice defaults live in
``shared/vowels.json`` (see :mod:`babbler.mouth.voices`). The remaining HLsyn controls are
pinned: ab = 100 mm², ue = 0 cm³/s, dc = 0 %.

Inter-dependency [ours]: formants must rise with a minimum spacing,
``f(k+1) - f(k) >= FORMANT_SPACING_HZ = 200``. Two cascade resonances closer than about
200 Hz merge into one spectral peak at vowel bandwidths (B2..B4 ≈ 80-250 Hz), so the robot
could not hear them apart, and no natural vowel needs them closer: the tightest pair among
the Peterson & Barney means is /ɝ/'s F2-F3 (340 Hz, men).

The action space is the unit box [0, 1]^10, mapped linearly onto the ranges (``to_unit`` /
``from_unit``). A point of the box is *feasible* when its formants obey the spacing.
:func:`repair` is the Euclidean projection onto the feasible set (in unit coordinates).

Silence is an action: with ps = 0 there is no airflow, so the synthesizer's output is exactly
zero whatever the other controls. :data:`SILENCE` is the reference posture with ps = 0 and
:func:`silenced` turns any action into its silent twin. (Any ps below the phonation threshold
also stops voicing; see :mod:`babbler.mouth.hl_to_kl`.)
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from babbler.errors import InvalidInput

__all__ = [
    "CONTROLS",
    "CONTROL_NAMES",
    "FORMANT_SPACING_HZ",
    "N_CONTROLS",
    "SILENCE",
    "Control",
    "HLParams",
    "from_unit",
    "is_feasible",
    "repair",
    "silenced",
    "to_unit",
]


@dataclass(frozen=True, slots=True)
class Control:
    """One HL control: its name, unit, closed range ``[low, high]`` and reference default."""

    name: str
    unit: str
    low: float
    high: float
    default: float
    description: str

    @property
    def span(self) -> float:
        """``high - low``, in the control's unit."""
        return self.high - self.low

    def describe_range(self) -> str:
        """The range as text, e.g. ``'[180, 1300] Hz'``."""
        return f"[{self.low:g}, {self.high:g}] {self.unit}"


CONTROLS: tuple[Control, ...] = (
    Control("f0", "Hz", 50.0, 500.0, 120.0, "fundamental frequency (before the ps adjustment)"),
    Control("f1", "Hz", 180.0, 1300.0, 500.0, "first natural frequency of the vocal tract"),
    Control("f2", "Hz", 550.0, 3300.0, 1500.0, "second natural frequency of the vocal tract"),
    Control("f3", "Hz", 1200.0, 4800.0, 2500.0, "third natural frequency of the vocal tract"),
    Control("f4", "Hz", 2400.0, 4990.0, 3500.0, "fourth natural frequency of the vocal tract"),
    Control("ag", "mm²", 0.0, 40.0, 4.0, "area of the vibrating (membranous) glottis"),
    Control("ap", "mm²", 0.0, 15.0, 0.0, "area of the posterior glottal chink"),
    Control("ps", "cmH2O", 0.0, 20.0, 8.0, "subglottal pressure"),
    Control("al", "mm²", 0.0, 100.0, 100.0, "lip opening area"),
    Control("an", "mm²", 0.0, 100.0, 0.0, "velopharyngeal (nasal) port area"),
)
CONTROL_NAMES: tuple[str, ...] = tuple(control.name for control in CONTROLS)
N_CONTROLS = len(CONTROLS)
FORMANT_SPACING_HZ = 200.0

_FORMANT_SLICE = slice(1, 5)
_LOW = np.array([c.low for c in CONTROLS])
_SPAN = np.array([c.span for c in CONTROLS])
# |u| beyond this is limited before the formant projection, so the arithmetic stays finite.
_FAR = 1e6
# Slack for round-off when a value computed from the unit box is checked against a bound (Hz, mm², …).
_TOLERANCE = 1e-6

# Plain floats for the formant projection: on four numbers, Python arithmetic beats numpy calls.
_F_LOW = [c.low for c in CONTROLS[_FORMANT_SLICE]]
_F_SPAN = [c.span for c in CONTROLS[_FORMANT_SLICE]]
_F_WEIGHT = [1.0 / span**2 for span in _F_SPAN]
# In shifted coordinates y_k = f_k - k·spacing the spacing constraint becomes y_1 <= … <= y_4.
_Y_LOW = [c.low - k * FORMANT_SPACING_HZ for k, c in enumerate(CONTROLS[_FORMANT_SLICE])]
_Y_HIGH = [c.high - k * FORMANT_SPACING_HZ for k, c in enumerate(CONTROLS[_FORMANT_SLICE])]


@dataclass(frozen=True, slots=True)
class HLParams:
    """A feasible HL setting (physical units; see the module table).

    Construction validates: every control inside its range and rising formants with at least
    :data:`FORMANT_SPACING_HZ` between neighbours. A violation raises ``ValueError`` whose
    one-line message names every offending control and its range.
    """

    f0: float
    f1: float
    f2: float
    f3: float
    f4: float
    ag: float
    ap: float
    ps: float
    al: float
    an: float

    def __post_init__(self) -> None:
        problems = _problems(self.as_tuple())
        if problems:
            raise InvalidInput("; ".join(problems))

    @classmethod
    def default(cls) -> HLParams:
        """The reference (man's) posture of synth.md §1."""
        return cls(*(c.default for c in CONTROLS))

    @classmethod
    def from_mapping(cls, values: Mapping[str, float], *, base: HLParams | None = None) -> HLParams:
        """Build from ``{name: value}``; unnamed controls come from ``base`` (default: :meth:`default`).

        Raises ``ValueError`` for an unknown name (listing the valid ones) or an infeasible result.
        """
        unknown = sorted(set(values) - set(CONTROL_NAMES))
        if unknown:
            raise InvalidInput(f"unknown HL control(s) {', '.join(unknown)}; controls are {', '.join(CONTROL_NAMES)}")
        start = base if base is not None else cls.default()
        return dataclasses.replace(start, **{name: float(value) for name, value in values.items()})

    def replace(self, **changes: float) -> HLParams:
        """A copy with some controls changed (validated again)."""
        return dataclasses.replace(self, **changes)

    def as_tuple(self) -> tuple[float, ...]:
        """The ten values in :data:`CONTROL_NAMES` order."""
        return (self.f0, self.f1, self.f2, self.f3, self.f4, self.ag, self.ap, self.ps, self.al, self.an)

    def as_dict(self) -> dict[str, float]:
        """``{name: value}`` in :data:`CONTROL_NAMES` order."""
        return dict(zip(CONTROL_NAMES, self.as_tuple(), strict=True))

    def as_array(self) -> np.ndarray:
        """(10,) float64 array in physical units."""
        return np.array(self.as_tuple(), dtype=np.float64)


def _problems(values: tuple[float, ...]) -> list[str]:
    problems = []
    for control, value in zip(CONTROLS, values, strict=True):
        if not math.isfinite(value):
            problems.append(f"{control.name}={value} is not a finite number")
        elif not control.low - _TOLERANCE <= value <= control.high + _TOLERANCE:
            problems.append(f"{control.name}={value:g} {control.unit} is outside its range {control.describe_range()}")
    formants = values[_FORMANT_SLICE]
    for k in range(1, 4):
        lower, upper = formants[k - 1], formants[k]
        if math.isfinite(lower) and math.isfinite(upper) and upper - lower < FORMANT_SPACING_HZ - _TOLERANCE:
            problems.append(
                f"f{k + 1}={upper:g} Hz must be at least {FORMANT_SPACING_HZ:g} Hz above f{k}={lower:g} Hz "
                f"(formants rise: f1 < f2 < f3 < f4; f{k} range {CONTROLS[k].describe_range()}, "
                f"f{k + 1} range {CONTROLS[k + 1].describe_range()})"
            )
    return problems


def _as_unit_vector(u: np.ndarray | list[float] | tuple[float, ...], caller: str) -> np.ndarray:
    array = np.asarray(u, dtype=np.float64)
    if array.shape != (N_CONTROLS,):
        raise InvalidInput(f"{caller}: expected a unit vector of shape ({N_CONTROLS},), got shape {array.shape}")
    if not np.isfinite(array).all():
        bad = [CONTROL_NAMES[i] for i in np.flatnonzero(~np.isfinite(array))]
        raise InvalidInput(f"{caller}: non-finite value(s) for {', '.join(bad)}")
    return array


def to_unit(hl: HLParams) -> np.ndarray:
    """Map an HL setting to the unit box: (10,) float64, ``u = (value - low) / (high - low)``."""
    return np.clip((hl.as_array() - _LOW) / _SPAN, 0.0, 1.0)


def from_unit(u: np.ndarray | list[float] | tuple[float, ...]) -> HLParams:
    """Map a feasible point of the unit box (shape (10,)) to its HL setting.

    Raises ``ValueError`` if ``u`` has the wrong shape, is not finite, leaves the box or
    violates the formant spacing; call :func:`repair` first on raw proposals.
    """
    array = _as_unit_vector(u, "from_unit")
    outside = [CONTROL_NAMES[i] for i in np.flatnonzero((array < 0.0) | (array > 1.0))]
    if outside:
        raise InvalidInput(f"from_unit: {', '.join(outside)} outside [0, 1]; call repair() first")
    return HLParams(*(_LOW + array * _SPAN).tolist())


def _formants_feasible(formants_hz: list[float]) -> bool:
    return all(formants_hz[k] - formants_hz[k - 1] >= FORMANT_SPACING_HZ - _TOLERANCE for k in range(1, 4))


def is_feasible(u: np.ndarray | list[float] | tuple[float, ...]) -> bool:
    """True if ``u`` (shape (10,), finite) lies in [0, 1]^10 and its formants obey the spacing."""
    array = _as_unit_vector(u, "is_feasible")
    if ((array < 0.0) | (array > 1.0)).any():
        return False
    return _formants_feasible([lo + x * s for lo, x, s in zip(_F_LOW, array[_FORMANT_SLICE].tolist(), _F_SPAN)])


def _project_formants(unit_formants: list[float]) -> list[float]:
    """Weighted isotonic regression with bounds (pool-adjacent-violators).

    Minimises ``sum_k ((f_k - g_k) / span_k)²`` over ``f`` inside the formant ranges with
    ``f_(k+1) - f_k >= spacing`` (``g`` = requested Hz). In ``y_k = f_k - k·spacing`` this is
    a bounded isotonic regression with weights ``1 / span_k²``; PAVA is exact for separable
    convex losses on a chain (Best, Chakravarti & Ubhaya 2000), and a pooled block's optimum
    is its weighted mean clipped to the block's tightest bounds.
    """
    y = [lo + x * s - k * FORMANT_SPACING_HZ for k, (lo, x, s) in enumerate(zip(_F_LOW, unit_formants, _F_SPAN))]
    # Each block: [weight, weighted sum, lower bound, upper bound, size, value]
    blocks: list[list[float]] = []
    for k in range(4):
        w = _F_WEIGHT[k]
        block = [w, w * y[k], _Y_LOW[k], _Y_HIGH[k], 1.0, min(max(y[k], _Y_LOW[k]), _Y_HIGH[k])]
        while blocks and blocks[-1][5] > block[5]:
            previous = blocks.pop()
            weight = previous[0] + block[0]
            total = previous[1] + block[1]
            low = max(previous[2], block[2])
            high = min(previous[3], block[3])
            block = [weight, total, low, high, previous[4] + block[4], min(max(total / weight, low), high)]
        blocks.append(block)
    projected = [value for *_, size, value in blocks for _ in range(int(size))]
    return [
        min(max((value + k * FORMANT_SPACING_HZ - lo) / s, 0.0), 1.0)
        for k, (value, lo, s) in enumerate(zip(projected, _F_LOW, _F_SPAN))
    ]


def repair(u: np.ndarray | list[float] | tuple[float, ...]) -> np.ndarray:
    """Nearest feasible action: the Euclidean projection of ``u`` onto the feasible set.

    Parameters
    ----------
    u : array_like [shape=(10,)]
        Any finite point; values outside [0, 1] are allowed (they are projected too; formant
        coordinates beyond ±1e6 are first limited to ±1e6 so the arithmetic stays finite).

    Returns
    -------
    np.ndarray [shape=(10,), float64]
        ``argmin ||v - u||`` over feasible ``v`` (unit coordinates). Non-formant controls are
        clipped to [0, 1]; the four formants are projected jointly (:func:`_project_formants`).
        A feasible ``u`` is returned unchanged (as a copy), so ``repair(repair(u)) == repair(u)``.

    Raises
    ------
    ValueError
        If ``u`` has the wrong shape or contains NaN/Inf: a non-finite proposal is a bug in the
        caller, not a point to be moved.
    """
    array = _as_unit_vector(u, "repair")
    values = array.tolist()
    formants = [min(max(x, -_FAR), _FAR) for x in values[_FORMANT_SLICE]]
    in_box = all(0.0 <= x <= 1.0 for x in values)
    if in_box and _formants_feasible([lo + x * s for lo, x, s in zip(_F_LOW, formants, _F_SPAN)]):
        return array.copy()
    repaired = [min(max(x, 0.0), 1.0) for x in values]
    repaired[_FORMANT_SLICE] = _project_formants(formants)
    return np.array(repaired)


def silenced(u: np.ndarray | list[float] | tuple[float, ...]) -> np.ndarray:
    """A copy of the action ``u`` (shape (10,)) with ps = 0: the same posture, no breath, no sound."""
    array = _as_unit_vector(u, "silenced").copy()
    array[CONTROL_NAMES.index("ps")] = 0.0
    return array


SILENCE: np.ndarray = silenced(to_unit(HLParams.default()))
"""(10,) unit vector: the reference posture with ps = 0, i.e. no airflow and exact digital silence."""
SILENCE.setflags(write=False)
