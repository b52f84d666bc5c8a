"""Independent numpy/scipy reference for the convex-foot biped (no generated kernel, no derive script).

Positions are written from the model description: leg frame
d = (-sin theta, -cos theta) down the axis, f = (cos theta, -sin theta)
forward; the sole point s(psi) = l d + e f + int_0^psi rho(u)(cos u f - sin u d) du
by numerical quadrature; the stance leg stands on its sole point s(c1) (c1 =
theta1 - gamma when rolling), which lies on the slope at arc(c1) - arc(-gamma)
along it.  Velocities come from instantaneous centres (a rolling or pivoting
stance leg turns about its contact point), and the heel-strike from
conservation of angular momentum (Goswami et al. 1996): of the whole robot
about the new contact point, and of the trailing leg about the hip.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.integrate import quad


def rho(p, u):
    return p.rho0 + p.rho1 * u + p.rho2 * u * u


def sole(p, psi):
    """(f, d) components of s(psi) and its arc length from s(0), by quadrature."""
    sf = p.e + quad(lambda u: rho(p, u) * np.cos(u), 0.0, psi, epsabs=1e-14, epsrel=1e-13)[0]
    sd = p.l - quad(lambda u: rho(p, u) * np.sin(u), 0.0, psi, epsabs=1e-14, epsrel=1e-13)[0]
    return sf, sd, quad(lambda u: rho(p, u), 0.0, psi, epsabs=1e-14, epsrel=1e-13)[0]


def frame(theta):
    return np.array([-np.sin(theta), -np.cos(theta)]), np.array([np.cos(theta), -np.sin(theta)])


def slope(p):
    g = p.gamma
    return np.array([np.cos(g), -np.sin(g)]), np.array([np.sin(g), np.cos(g)])


def _rot(v):
    """Velocity per unit clockwise rate (theta grows clockwise) of the point at offset v from the centre."""
    return np.array([v[1], -v[0]])


def _cross(r, v):
    return r[0] * v[1] - r[1] * v[0]


@dataclass
class Geometry:
    contact1: np.ndarray  # stance contact (instantaneous centre of leg 1)
    hip: np.ndarray
    m1: np.ndarray
    m2: np.ndarray
    foot2: np.ndarray  # leg 2's sole point s(c2)


def geometry(p, th, c1=None, c2=None) -> Geometry:
    t_dir, _ = slope(p)
    c1 = th[0] - p.gamma if c1 is None else c1
    c2 = th[1] - p.gamma if c2 is None else c2
    sf1, sd1, arc1 = sole(p, c1)
    contact = (arc1 - sole(p, -p.gamma)[2]) * t_dir
    d1, f1 = frame(th[0])
    d2, f2 = frame(th[1])
    hip = contact - sf1 * f1 - sd1 * d1
    sf2, sd2, _ = sole(p, c2)
    return Geometry(contact, hip, hip + (p.l - p.a) * d1, hip + (p.l - p.a) * d2, hip + sf2 * f2 + sd2 * d2)


def clearance(p, th, c1=None, c2=None):
    """Height of leg 2's sole point s(c2) over the slope [m]."""
    G = geometry(p, th, c1, c2)
    return float(slope(p)[1] @ G.foot2)


def stance_velocities(G, w):
    """Velocities of hip, m1, m2: leg 1 turning about its contact at rate w[0], leg 2 about the hip at w[1]."""
    v_hip = w[0] * _rot(G.hip - G.contact1)
    return v_hip, w[0] * _rot(G.m1 - G.contact1), v_hip + w[1] * _rot(G.m2 - G.hip)


def kinetic_energy(p, G, w):
    v_hip, v1, v2 = stance_velocities(G, w)
    return 0.5 * (p.m_H * v_hip @ v_hip + p.m * (v1 @ v1 + v2 @ v2) + p.I * (w[0] ** 2 + w[1] ** 2))


def mass_matrix(p, th, c1=None):
    """Stance M(theta) by polarisation of the kinetic energy."""
    G = geometry(p, th, c1)
    E = np.eye(2)
    M = np.empty((2, 2))
    for i in range(2):
        for j in range(2):
            M[i, j] = kinetic_energy(p, G, E[i] + E[j]) - kinetic_energy(p, G, E[i]) - kinetic_energy(p, G, E[j])
    M[0, 0], M[1, 1] = 2 * kinetic_energy(p, G, E[0]), 2 * kinetic_energy(p, G, E[1])
    return M


def potential(p, th, c1=None):
    G = geometry(p, th, c1)
    return p.g * (p.m_H * G.hip[1] + p.m * (G.m1[1] + G.m2[1]))


def momentum_route(p, th, dth, c1=None, c2=None):
    """Post-impact leg rates [leg 1, leg 2] (before the relabelling swap).

    Before: leg 1 turns about its contact s(c1) (rolling or pivoting), leg 2
    swings.  After: leg 2 turns about its landing point P = s(c2), leg 1 swings
    about the hip.  The impulses act at P and (internally) at the hip.
    """
    G = geometry(p, th, c1, c2)
    P = G.foot2

    def post(w):
        v_hip = w[1] * _rot(G.hip - P)
        return v_hip, v_hip + w[0] * _rot(G.m1 - G.hip), w[1] * _rot(G.m2 - P)

    def moments(v, w):
        v_hip, v1, v2 = v
        whole = (
            p.m_H * _cross(G.hip - P, v_hip) + p.m * (_cross(G.m1 - P, v1) + _cross(G.m2 - P, v2)) - p.I * (w[0] + w[1])
        )
        return np.array([whole, p.m * _cross(G.m1 - G.hip, v1) - p.I * w[0]])

    dth = np.asarray(dth, dtype=float)
    target = moments(stance_velocities(G, dth), dth)
    A = np.column_stack([moments(post(w), w) for w in np.eye(2)])
    return np.linalg.solve(A, target)


def post_impact_energy(p, th, w, c1=None, c2=None):
    """Kinetic energy after impact, leg 2 turning about s(c2) at w[1], leg 1 about the hip at w[0]."""
    G = geometry(p, th, c1, c2)
    P = G.foot2
    v_hip = w[1] * _rot(G.hip - P)
    v1 = v_hip + w[0] * _rot(G.m1 - G.hip)
    v2 = w[1] * _rot(G.m2 - P)
    return 0.5 * (p.m_H * v_hip @ v_hip + p.m * (v1 @ v1 + v2 @ v2) + p.I * (w[0] ** 2 + w[1] ** 2))


def hip_height(p, psi):
    """Hip height over the ground of a leg standing on s(psi) at tilt psi [m]."""
    sf, sd, _ = sole(p, psi)
    return sf * np.sin(psi) + sd * np.cos(psi)
