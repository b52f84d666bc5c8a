"""Parameters of the compass biped with general convex feet, validated once at construction."""

from __future__ import annotations

import dataclasses
import math
from typing import ClassVar

from semifoot_gen.models.params_base import Params

HALF_PI = math.pi / 2


@dataclasses.dataclass(frozen=True)
class ConvexFootParams(Params):
    """Compass biped whose feet are the convex soles (derive/models/convex/).

    Field     default  unit      valid range               meaning
    m_H       10.0     kg        > 0                       hip point mass (Table I)
    m         5.0      kg        >= 0                      point mass of each leg, on the leg axis
    l         1.0      m         > 0                       leg length (hip to the leg's lower end l d)
    a         0.5      m         0 < a < l                 leg mass position from the leg's lower end
    e         0.0      m         |e| < l                   offset of the sole point under a vertical leg,
                                                           s(0) = l d + e f (> 0: ahead of the axis)
    rho0      0.0      m         0 <= rho0 <= l            radius of curvature of the sole at psi = 0
    rho1      0.0      m/rad     see below                 rho(psi) = rho0 + rho1 psi + rho2 psi^2
    rho2      0.0      m/rad^2   see below
    psi_heel  -pi/2    rad       [-pi/2, 0)                heel end of the sole (tangent angle)
    psi_toe   pi/2     rad       (0, pi/2]                 toe end of the sole (tangent angle)
    g         9.81     m/s^2     > 0                       gravity
    gamma     0.0      rad       -pi/4 < gamma < pi/4      ground slope, downhill towards +X
    I         0.0      kg m^2    >= 0                      each leg's moment of inertia about its mass

    d is the unit vector down the leg axis from the hip, f the one perpendicular
    to it, forward when the leg is vertical; psi is the sole's tangent angle,
    i.e. the leg's tilt from the ground normal at which s(psi) touches the
    ground.  The sole is s(psi) = l d + e f + int_0^psi rho(u)(cos u f - sin u d) du
    for psi in [psi_heel, psi_toe]; the kernels need a finite vector, so
    "unbounded" is psi_heel = -pi/2, psi_toe = pi/2 (a leg tilted further from
    the ground normal has fallen).

    Rules beyond the ranges above: the sole is convex, rho(psi) > 0 on
    [psi_heel, psi_toe] (checked exactly: the quadratic's minimum over the
    interval), except the point foot rho0 = rho1 = rho2 = 0; every sole point
    lies below the hip or level with it, sole_d(psi) >= 0 (exact: with rho > 0,
    sole_d decreases away from psi = 0, so its minimum is at an end).

    Special cases: e = rho1 = rho2 = 0, rho0 = R is CompassParams(R=R) (the
    defaults are Table I with point feet, as CompassParams()); rho1 = rho2 = 0
    is an offset arc, centre (l - rho0) d + e f.  b = l - a is the leg mass
    position from the hip.  Construction raises one :class:`ParameterError`
    (a ``ValueError``) that lists every problem.
    """

    m_H: float = 10.0
    m: float = 5.0
    l: float = 1.0
    a: float = 0.5
    e: float = 0.0
    rho0: float = 0.0
    rho1: float = 0.0
    rho2: float = 0.0
    psi_heel: float = -HALF_PI
    psi_toe: float = HALF_PI
    g: float = 9.81
    gamma: float = 0.0
    I: float = 0.0

    UNITS: ClassVar[dict] = {"m_H": "kg", "m": "kg", "l": "m", "a": "m", "e": "m", "rho0": "m", "rho1": "m/rad",
                             "rho2": "m/rad^2", "psi_heel": "rad", "psi_toe": "rad", "g": "m/s^2", "gamma": "rad",
                             "I": "kg m^2"}

    def problems(self) -> list[str]:
        return _convex_problems(self)

    @property
    def b(self) -> float:
        """Leg mass position from the hip, l - a [m]."""
        return self.l - self.a

    @property
    def M(self) -> float:
        """Total mass m_H + 2 m [kg]."""
        return self.m_H + 2.0 * self.m

    @property
    def point_foot(self) -> bool:
        """True for rho0 = rho1 = rho2 = 0 (the sole is the single point l d + e f)."""
        return self.rho0 == 0 and self.rho1 == 0 and self.rho2 == 0

    def radius(self, psi):
        """Radius of curvature rho(psi) [m]."""
        return self.rho0 + self.rho1 * psi + self.rho2 * psi * psi


def min_radius(p: ConvexFootParams) -> float:
    """Minimum of rho(psi) over [psi_heel, psi_toe] (exact: ends and the parabola's vertex)."""
    cands = [p.psi_heel, p.psi_toe]
    if p.rho2 > 0:
        vertex = -p.rho1 / (2.0 * p.rho2)
        if p.psi_heel < vertex < p.psi_toe:
            cands.append(vertex)
    return min(p.radius(x) for x in cands)


def sole_depth(p: ConvexFootParams, psi: float) -> float:
    """d-component of the sole point s(psi) [m]: l - int_0^psi rho(u) sin u du (closed form)."""
    s, c = math.sin(psi), math.cos(psi)
    return (
        p.l
        - p.rho0 * (1.0 - c)
        - p.rho1 * (s - psi * c)
        - p.rho2 * (2.0 * psi * s - (psi * psi - 2.0) * c - 2.0)
    )


def _convex_problems(p: ConvexFootParams) -> list[str]:
    problems = []
    if p.m_H <= 0:
        problems.append(f"m_H={p.m_H} must be > 0 kg")
    if p.m < 0:
        problems.append(f"m={p.m} must be >= 0 kg")
    if p.l <= 0:
        problems.append(f"l={p.l} must be > 0 m")
    if not 0 < p.a < p.l:
        problems.append(f"a={p.a} must lie in (0, l={p.l}) m")
    if not abs(p.e) < p.l:
        problems.append(f"e={p.e} must satisfy |e| < l={p.l} m")
    if not 0 <= p.rho0 <= p.l:
        problems.append(f"rho0={p.rho0} must lie in [0, l={p.l}] m")
    sole_ok = True
    if not -HALF_PI <= p.psi_heel < 0:
        problems.append(f"psi_heel={p.psi_heel} must lie in [-pi/2, 0) rad")
        sole_ok = False
    if not 0 < p.psi_toe <= HALF_PI:
        problems.append(f"psi_toe={p.psi_toe} must lie in (0, pi/2] rad")
        sole_ok = False
    if sole_ok and not p.point_foot:
        r = min_radius(p)
        if r <= 0:
            problems.append(
                f"the sole is not convex: rho(psi) = {p.rho0} + {p.rho1} psi + {p.rho2} psi^2 reaches {r:.6g} m "
                f"<= 0 on [psi_heel, psi_toe] = [{p.psi_heel}, {p.psi_toe}] (allowed only for the point foot "
                "rho0 = rho1 = rho2 = 0)"
            )
        else:
            depth = min(sole_depth(p, p.psi_heel), sole_depth(p, p.psi_toe))
            if depth < 0:
                problems.append(f"the sole rises above the hip: its depth below the hip reaches {depth:.6g} m < 0")
    if p.g <= 0:
        problems.append(f"g={p.g} must be > 0 m/s^2")
    if not -math.pi / 4 < p.gamma < math.pi / 4:
        problems.append(f"gamma={p.gamma} must lie in (-pi/4, pi/4) rad")
    if p.I < 0:
        problems.append(f"I={p.I} must be >= 0 kg m^2")
    return problems
