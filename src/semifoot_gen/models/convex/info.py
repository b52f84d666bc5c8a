"""Search starts, anchors, walk problems and capabilities of the convex-foot model (model.py)."""

from __future__ import annotations

import math

import numpy as np

from semifoot_gen.models.convex import impact as IC
from semifoot_gen.models._starts import TABLE_I_STARTS, section_starts
from semifoot_gen.impact.algebra import trailing_foot_velocity
from semifoot_gen.models.base import FootShape

UNBOUNDED = dict(psi_heel=-0.5 * math.pi, psi_toe=0.5 * math.pi)


def delta(params) -> float:
    """Offset angle of an offset arc, atan2(e, l - rho0) [rad]: the heel-strike is at theta1 + theta2 = 2 (gamma + delta)."""
    return math.atan2(params.e, params.l - params.rho0)


def guesses(params, controller) -> list:
    """Post-impact section points (theta1+, dtheta1+, dtheta2+) near the compass gaits of Table I, shifted by delta."""
    return section_starts(params.gamma + delta(params), TABLE_I_STARTS, params.g, params.l)


def anchors(params, controller) -> list:
    """The paper's foot (e = rho1 = rho2 = 0, unbounded sole) whose gaits the guesses find, to continue from."""
    from semifoot_gen.controllers import UVPDW

    paper = params.replace(e=0.0, rho1=0.0, rho2=0.0, **UNBOUNDED)
    if controller.name == "uvpdw":
        c = UVPDW(phi=0.02, singular_threshold=controller.singular_threshold)
        return [(paper.replace(rho0=min(0.3, params.l), gamma=0.0), c), (paper.replace(gamma=0.0), c)]
    return [(paper, controller), (paper.replace(rho0=0.0), controller),
            (paper.replace(rho0=0.0, gamma=math.radians(3.0)), controller)]


def walk_problems(params) -> list:
    problems = []
    if params.m == 0.0 and params.I == 0.0:
        problems.append("walking needs massive legs (m > 0 or I > 0): the stance dynamics and the heel-strike are singular otherwise")
    if params.rho0 == params.l and params.e == 0.0 and params.rho1 == 0.0 and params.rho2 == 0.0:
        problems.append("rho0 = l with e = 0 is a sole centred on the hip: the swing foot never leaves the ground")
    return problems


def landmarks(th, p):
    """(points, X_g, Z_g) at leg angles th: the rolling kernels, or the pivot ones past a sole end."""
    from semifoot_gen.models.convex.kernels import K

    psi = th[0] - p[K.P_GAMMA]
    c1 = min(p[K.P_PSI_TOE], max(p[K.P_PSI_HEEL], psi))
    P = np.empty((K.N_POINTS, 2))
    if c1 == psi:
        K.points(th, p, P)
        return P, K.com_x(th, p), K.com_z(th, p)
    K.points_pivot(th, c1, p, P)
    return P, K.com_x_pivot(th, c1, p), K.com_z_pivot(th, c1, p)


def _kernels():
    from semifoot_gen.models.convex.kernels import K

    return K


def _default_shape_params():
    from semifoot_gen.models.convex.params import ConvexFootParams

    return ConvexFootParams(rho0=0.4)


def _plot_soles(feet, stem, title=""):
    from semifoot_gen.models.convex.sole_figure import plot_soles

    return plot_soles(feet, stem, title)


SHAPE = FootShape(("e", "rho0", "rho1", "rho2", "psi_toe"), _default_shape_params,
                  lambda p: p.replace(e=0.0, rho1=0.0, rho2=0.0, **UNBOUNDED), _plot_soles)


def capabilities() -> dict:
    return {
        "foot_shape": SHAPE,
        "heel_strike": IC.heel_strike,
        "impact_matrix": IC.impact_matrix,
        "impact_singular_values": IC.impact_singular_values,
        "strike_configuration": IC.strike_configuration,
        "sv_sweep": IC.sv_sweep,
        "heel_strike_contacts": IC.heel_strike_contacts,
        "trailing_foot_velocity": lambda params, th, dthp: trailing_foot_velocity(params, th, dthp, _kernels()),
        "contact_force": ("rolling",),  # the pivot modes have their own kernel, not wired into contact_forces
        "clearance": True,
    }
