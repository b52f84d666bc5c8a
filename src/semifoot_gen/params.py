"""Physical parameters of the walkers, validated once at construction."""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from semifoot_gen.errors import ParameterError


@dataclasses.dataclass(frozen=True)
class CompassParams:
    """Compass-like biped with semicircular feet (Fig. 1), defaults from Table I.

    Field   default  unit     valid range           meaning
    m_H     10.0     kg       > 0                   hip point mass
    m       5.0      kg       >= 0                  point mass of each leg (0 with R = l:
                                                    McGeer's synthetic wheel)
    l       1.0      m        > 0                   leg length (lower end to hip)
    a       0.5      m        0 < a < l             leg mass position from the leg's lower end
    R       0.0      m        0 <= R <= l           foot radius (0: point feet)
    g       9.81     m/s^2    > 0                   gravity
    gamma   0.0      rad      -pi/4 < gamma < pi/4  ground slope, downhill towards +X
    I       0.0      kg m^2   >= 0                  each leg's moment of inertia about its mass

    b = l - a is the leg mass position from the hip (Table I: a = b = 0.5 m).
    Construction raises one :class:`ParameterError` (a ``ValueError``) that
    lists every problem.
    """

    m_H: float = 10.0
    m: float = 5.0
    l: float = 1.0
    a: float = 0.5
    R: float = 0.0
    g: float = 9.81
    gamma: float = 0.0
    I: float = 0.0

    def __post_init__(self):
        validate(self, _compass_problems)

    @property
    def b(self) -> float:
        """Leg mass position from the hip, l - a [m]."""
        return self.l - self.a

    @property
    def M(self) -> float:
        """Total mass m_H + 2 m [kg]."""
        return self.m_H + 2.0 * self.m

    def replace(self, **changes) -> "CompassParams":
        """A copy with some fields changed (validated again)."""
        return dataclasses.replace(self, **changes)

    def vector(self) -> np.ndarray:
        """Kernel parameter vector [m_H, m, l, a, R, g, gamma, I]."""
        return np.array([self.m_H, self.m, self.l, self.a, self.R, self.g, self.gamma, self.I])

    def as_dict(self) -> dict:
        return dataclasses.asdict(self)


def validate(params, physical_problems) -> None:
    """Coerce every field of a frozen parameter dataclass to float, then check it.

    Collects every problem (not numeric, not finite, then the model's physical
    ranges from ``physical_problems(params)``) into one ParameterError.
    """
    problems = []
    for f in dataclasses.fields(params):
        v = getattr(params, f.name)
        try:
            if isinstance(v, bool):
                raise TypeError
            fv = float(v)
        except (TypeError, ValueError):
            problems.append(f"{f.name}={v!r} is not a number")
            continue
        if not math.isfinite(fv):
            problems.append(f"{f.name}={v!r} is not finite")
            continue
        object.__setattr__(params, f.name, fv)
    if not problems:
        problems = physical_problems(params)
    if problems:
        raise ParameterError(f"invalid {type(params).__name__}: " + "; ".join(problems))


def _compass_problems(p: CompassParams) -> list[str]:
    problems = []
    if p.m_H <= 0:
        problems.append(f"m_H={p.m_H} must be > 0 kg")
    if p.m < 0:
        problems.append(f"m={p.m} must be >= 0 kg")
    if p.l <= 0:
        problems.append(f"l={p.l} must be > 0 m")
    if not 0 < p.a < p.l:
        problems.append(f"a={p.a} must lie in (0, l={p.l}) m")
    if not 0 <= p.R <= p.l:
        problems.append(f"R={p.R} must lie in [0, l={p.l}] m")
    if p.g <= 0:
        problems.append(f"g={p.g} must be > 0 m/s^2")
    if not -math.pi / 4 < p.gamma < math.pi / 4:
        problems.append(f"gamma={p.gamma} must lie in (-pi/4, pi/4) rad")
    if p.I < 0:
        problems.append(f"I={p.I} must be >= 0 kg m^2")
    return problems
