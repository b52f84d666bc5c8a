"""Planar mechanics shared by every model script in derive/models/.

Slope frame: the ground is inclined by gamma (downhill towards +X); T_DIR runs
along it downhill, N_DIR is its outward normal.  Angles are from the true
vertical, positive when a link's upper end is ahead (+X) of its lower end
(docs/paper-notes.md).
"""

from __future__ import annotations

import sympy as sp

gamma = sp.Symbol("gamma", real=True)
T_DIR = sp.Matrix([sp.cos(gamma), -sp.sin(gamma)])
N_DIR = sp.Matrix([sp.sin(gamma), sp.cos(gamma)])


def unit(th):
    """Unit vector from a link's lower end to its upper end at angle th from the vertical."""
    return sp.Matrix([sp.sin(th), sp.cos(th)])


def vel(p, q, dq):
    """Velocity of the point p(q) for rates dq."""
    return p.jacobian(q) * dq


def kinetic_energy(masses, q, dq):
    """1/2 sum m_i |v_i|^2 of point masses [(m_i, r_i(q))]."""
    return sum(mi * (vel(p, q, dq).T * vel(p, q, dq))[0] for mi, p in masses) / 2


def christoffel(M, q, dq):
    """C(q, dq) dq of the Lagrangian equations from the inertia matrix M(q)."""
    n = len(q)
    return sp.Matrix(
        [
            sum(
                (sp.diff(M[i, j], q[k]) - sp.diff(M[j, k], q[i]) / 2) * dq[j] * dq[k]
                for j in range(n)
                for k in range(n)
            )
            for i in range(n)
        ]
    )


def contact_force(masses, q, dq, ddq, grav):
    """Ground reaction on the stance foot [N]: [along the slope (downhill), along its normal].

    Newton for the whole robot, whose only external forces are gravity and the
    contact force: F = sum_i m_i (a_i + grav z-hat), a_i = J_i ddq + (dJ_i/dt) dq.
    A gait is realisable only while F_n > 0 and |F_t| / F_n stays below the
    friction coefficient.
    """
    F = sp.zeros(2, 1)
    for mi, r in masses:
        J = r.jacobian(q)
        a = J * ddq + (J * dq).jacobian(q) * dq
        F += mi * (a + sp.Matrix([0, grav]))
    return sp.Matrix([(T_DIR.T * F)[0], (N_DIR.T * F)[0]]).applyfunc(sp.expand)


def com(masses):
    """(X_g, Z_g) of point masses [(m_i, r_i)]."""
    total = sum(mi for mi, _ in masses)
    return sum(mi * p[0] for mi, p in masses) / total, sum(mi * p[1] for mi, p in masses) / total
