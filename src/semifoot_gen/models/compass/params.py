"""Parameters of the compass-like biped with semicircular feet (Fig. 1, Table I)."""

from __future__ import annotations

import dataclasses
import math
from typing import ClassVar

from semifoot_gen.models.params_base import Params


@dataclasses.dataclass(frozen=True)
class CompassParams(Params):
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
    lists every problem, unknown field names included.
    """

    UNITS: ClassVar[dict] = {"m_H": "kg", "m": "kg", "l": "m", "a": "m", "R": "m", "g": "m/s^2", "gamma": "rad",
                             "I": "kg m^2"}

    m_H: float = 10.0
    m: float = 5.0
    l: float = 1.0
    a: float = 0.5
    R: float = 0.0
    g: float = 9.81
    gamma: float = 0.0
    I: float = 0.0

    @property
    def b(self) -> float:
        """Leg mass position from the hip, l - a [m]."""
        return self.l - self.a

    @property
    def M(self) -> float:
        """Total mass m_H + 2 m [kg]."""
        return self.m_H + 2.0 * self.m


CompassParams.RULES = (
    (("m_H",), lambda p: p.m_H > 0, "m_H={m_H} must be > 0 kg"),
    (("m",), lambda p: p.m >= 0, "m={m} must be >= 0 kg"),
    (("l",), lambda p: p.l > 0, "l={l} must be > 0 m"),
    (("a", "l"), lambda p: 0 < p.a < p.l, "a={a} must lie in (0, l={l}) m"),
    (("R", "l"), lambda p: 0 <= p.R <= p.l, "R={R} must lie in [0, l={l}] m"),
    (("g",), lambda p: p.g > 0, "g={g} must be > 0 m/s^2"),
    (("gamma",), lambda p: -math.pi / 4 < p.gamma < math.pi / 4, "gamma={gamma} must lie in (-pi/4, pi/4) rad"),
    (("I",), lambda p: p.I >= 0, "I={I} must be >= 0 kg m^2"),
)
