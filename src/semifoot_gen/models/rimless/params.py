"""Parameters of the rimless wheel with arc-ended spokes (McGeer 1990; Byl and Tedrake 2009)."""

from __future__ import annotations

import dataclasses
import math
from typing import ClassVar

from semifoot_gen.models.params_base import Params


@dataclasses.dataclass(frozen=True)
class RimlessParams(Params):
    """A rimless wheel: n spokes on a hub, each ending in an arc of radius R, rolling down the slope gamma.

    Field   default  unit     valid range           meaning
    n       8        -        whole number >= 3     number of spokes (half inter-spoke angle alpha = pi / n)
    l       1.0      m        > 0                   spoke length (hub to the spoke's end)
    M       1.0      kg       > 0                   hub mass (the wheel's whole mass)
    I       0.0      kg m^2   >= 0                  the wheel's moment of inertia about the hub
    R       0.0      m        0 <= R <= l           radius of the arc each spoke ends in (its centre on the
                                                    spoke at l - R from the hub): 0 the point-spoke wheel,
                                                    l a round wheel (rolls without loss)
    g       9.81     m/s^2    > 0                   gravity
    gamma   0.1      rad      -pi/4 < gamma < pi/4  ground slope, downhill towards +X

    The defaults are McGeer's point-spoke wheel with a point mass: on 0.1 rad
    its steady rolling has the post-impact rate
    cot(2 alpha) sqrt(4 (g / l) sin(alpha) sin(gamma)) = 1.22 rad/s and the
    multiplier cos^2(2 alpha) = 0.5.  Construction raises one
    :class:`ParameterError` (a ``ValueError``) that lists every problem,
    unknown field names included.
    """

    UNITS: ClassVar[dict] = {"n": "", "l": "m", "M": "kg", "I": "kg m^2", "R": "m", "g": "m/s^2", "gamma": "rad"}
    INTEGER_FIELDS: ClassVar[tuple] = ("n",)

    n: float = 8
    l: float = 1.0
    M: float = 1.0
    I: float = 0.0
    R: float = 0.0
    g: float = 9.81
    gamma: float = 0.1

    @property
    def alpha(self) -> float:
        """Half the angle between neighbouring spokes, pi / n [rad]."""
        return math.pi / self.n


RimlessParams.RULES = (
    (("n",), lambda p: p.n >= 3, "n={n} must be a whole number >= 3 (spokes)"),
    (("l",), lambda p: p.l > 0, "l={l} must be > 0 m"),
    (("M",), lambda p: p.M > 0, "M={M} must be > 0 kg"),
    (("I",), lambda p: p.I >= 0, "I={I} must be >= 0 kg m^2"),
    (("R", "l"), lambda p: 0 <= p.R <= p.l, "R={R} must lie in [0, l={l}] m"),
    (("g",), lambda p: p.g > 0, "g={g} must be > 0 m/s^2"),
    (("gamma",), lambda p: -math.pi / 4 < p.gamma < math.pi / 4, "gamma={gamma} must lie in (-pi/4, pi/4) rad"),
)
