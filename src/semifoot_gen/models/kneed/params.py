"""Parameters of the kneed biped with semicircular feet (Fig. 2), validated once at construction."""

from __future__ import annotations

import dataclasses
import math
from typing import ClassVar

from semifoot_gen.models.compass.params import CompassParams
from semifoot_gen.models.params_base import Params


@dataclasses.dataclass(frozen=True)
class KneedParams(Params):
    """Kneed biped with semicircular feet (Sec. II-C, Fig. 2).

    Field   default  unit     valid range           meaning
    m_H     10.0     kg       > 0                   hip point mass (Table I)
    m2      3.5      kg       >= 0                  thigh point mass
    m3      1.5      kg       > 0                   shank point mass (foot included)
    l2      0.5      m        > 0                   thigh length (hip to knee)
    l3      0.5      m        > 0                   shank length (knee to the shank's lower end)
    b2      0.25     m        0 <= b2 <= l2         thigh mass position from the hip
    b3      0.25     m        0 < b3 <= l3          shank mass position from the knee
    R       0.0      m        0 <= R <= l3          foot radius; the foot circle is centred on
                                                    the shank at R from its lower end
    g       9.81     m/s^2    > 0                   gravity
    gamma   0.0      rad      -pi/4 < gamma < pi/4  ground slope, downhill towards +X

    The stance leg is the locked swing leg (legs swap at every heel-strike), so
    its parameters follow from the fields above rather than being set apart:
    ``m1 = m2 + m3``, ``a1`` = the locked leg's centre of mass measured from its
    lower end, ``I1`` = its moment of inertia about that centre,
    ``m2 m3 / (m2 + m3) (l2 - b2 + b3)^2`` (two point masses), ``l1 = l2 + l3``.

    Origin of the defaults: the paper omits the kneed parameters ("the
    physical parameter settings are omitted").  m_H = 10 kg, m2 + m3 = 5 kg
    and l1 = 1 m are Table I's compass values (Fig. 4 keeps m2 + m3 = 5 kg);
    the thigh and shank masses sit at their links' midpoints; the split
    m2 = 3.5 kg, m3 = 1.5 kg follows the paper's advice that the shank be
    "sufficiently lighter than the thigh" for foot clearance, and is chosen
    here (not from the paper).  R = 0 by default like CompassParams; Fig. 3
    uses R = 0.4 m.

    Construction raises one :class:`ParameterError` (a ``ValueError``) that
    lists every problem, unknown field names included.
    """

    UNITS: ClassVar[dict] = {"m_H": "kg", "m2": "kg", "m3": "kg", "l2": "m", "l3": "m", "b2": "m", "b3": "m", "R": "m",
                             "g": "m/s^2", "gamma": "rad"}

    m_H: float = 10.0
    m2: float = 3.5
    m3: float = 1.5
    l2: float = 0.5
    l3: float = 0.5
    b2: float = 0.25
    b3: float = 0.25
    R: float = 0.0
    g: float = 9.81
    gamma: float = 0.0

    # ---------------------------------------------------------------- derived
    @property
    def l1(self) -> float:
        """Leg length l2 + l3 [m] (stance leg, and swing leg with the knee extended)."""
        return self.l2 + self.l3

    @property
    def m1(self) -> float:
        """Stance-leg mass m2 + m3 [kg]."""
        return self.m2 + self.m3

    @property
    def a1(self) -> float:
        """Locked leg's centre of mass from its lower end [m]."""
        return (self.m2 * (self.l1 - self.b2) + self.m3 * (self.l3 - self.b3)) / self.m1

    @property
    def I1(self) -> float:
        """Locked leg's moment of inertia about its centre of mass [kg m^2]."""
        d = self.l2 - self.b2 + self.b3  # distance between the thigh and shank masses
        return self.m2 * self.m3 / self.m1 * d * d

    @property
    def M(self) -> float:
        """Total mass m_H + m1 + m2 + m3 [kg]."""
        return self.m_H + self.m1 + self.m2 + self.m3

    def heel_strike_params(self) -> CompassParams:
        """The two-link model of Sec. III (both knees locked) as compass parameters.

        m = m1, l = l1, a = a1, I = I1 (the paper's M_i33 with the leg inertia
        I), same R, g, gamma.  With th3 = th2 the kneed model is exactly this
        compass model (tests/test_kneed.py checks it).
        """
        return CompassParams(m_H=self.m_H, m=self.m1, l=self.l1, a=self.a1, R=self.R, g=self.g, gamma=self.gamma, I=self.I1)


_LINKS = ("m2", "m3", "l2", "l3", "b2", "b3")


def _links_ok(p) -> bool:
    return p.m2 >= 0 and p.m3 > 0 and p.l2 > 0 and p.l3 > 0 and 0 <= p.b2 <= p.l2 and 0 < p.b3 <= p.l3


KneedParams.RULES = (
    (("m_H",), lambda p: p.m_H > 0, "m_H={m_H} must be > 0 kg"),
    (("m2",), lambda p: p.m2 >= 0, "m2={m2} must be >= 0 kg"),
    (("m3",), lambda p: p.m3 > 0, "m3={m3} must be > 0 kg (a massless shank makes the free-knee inertia matrix singular)"),
    (("l2",), lambda p: p.l2 > 0, "l2={l2} must be > 0 m"),
    (("l3",), lambda p: p.l3 > 0, "l3={l3} must be > 0 m"),
    (("b2", "l2"), lambda p: 0 <= p.b2 <= p.l2, "b2={b2} must lie in [0, l2={l2}] m"),
    (("b3", "l3"), lambda p: 0 < p.b3 <= p.l3, "b3={b3} must lie in (0, l3={l3}] m"),
    (("R", "l3"), lambda p: 0 <= p.R <= p.l3, "R={R} must lie in [0, l3={l3}] m (the foot sits on the shank)"),
    (("g",), lambda p: p.g > 0, "g={g} must be > 0 m/s^2"),
    (("gamma",), lambda p: -math.pi / 4 < p.gamma < math.pi / 4, "gamma={gamma} must lie in (-pi/4, pi/4) rad"),
    # derived from the link fields: checked only once they are all valid
    (_LINKS, lambda p: not _links_ok(p) or 0 < p.a1 < p.l1,
     "the leg's centre of mass a1 from its lower end must lie in (0, l1 = l2 + l3) m"),
)
