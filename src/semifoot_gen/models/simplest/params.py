"""Parameters of the simplest walking model (Garcia, Chatterjee, Ruina & Coleman 1998) with round feet."""

from __future__ import annotations

import dataclasses
import math
from typing import ClassVar

from semifoot_gen.models.params_base import Params


@dataclasses.dataclass(frozen=True)
class SimplestParams(Params):
    """The simplest walker: hip mass M, foot masses m with m / M -> 0, feet of radius R, slope gamma.

    Field   default  unit     valid range            meaning
    gamma   0.009    rad      -pi/4 < gamma < pi/4   ground slope, downhill towards +X (passive gaits need > 0)
    R       0.0      m        0 <= R < l             foot radius (0: Garcia's point feet)
    l       1.0      m        > 0                    leg length (foot circle's lowest point to hip)
    g       1.0      m/s^2    > 0                    gravity (g = l = 1: time in units of sqrt(l / g))
    M       1.0      kg       > 0                    hip mass (the whole mass at leading order in m / M)

    The equations are the leading order in beta = m / M of the compass biped
    with its leg masses at the foot centres (derive/models/simplest.py): the
    gaits depend on gamma and R / l only (rates scale with sqrt(g / l), energies
    with M g l).
    """

    UNITS: ClassVar[dict] = {"gamma": "rad", "R": "m", "l": "m", "g": "m/s^2", "M": "kg"}

    gamma: float = 0.009
    R: float = 0.0
    l: float = 1.0
    g: float = 1.0
    M: float = 1.0


SimplestParams.RULES = (
    (("gamma",), lambda p: -math.pi / 4 < p.gamma < math.pi / 4, "gamma={gamma} must lie in (-pi/4, pi/4) rad"),
    (("l",), lambda p: p.l > 0, "l={l} must be > 0 m"),
    (("R", "l"), lambda p: 0 <= p.R < p.l, "R={R} must lie in [0, l={l}) m"),
    (("g",), lambda p: p.g > 0, "g={g} must be > 0 m/s^2"),
    (("M",), lambda p: p.M > 0, "M={M} must be > 0 kg"),
)
