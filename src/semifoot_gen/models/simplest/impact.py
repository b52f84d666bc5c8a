"""The simplest walker's leading-order heel-strike and its dissipation matrix N(alpha).

Derived in derive/models/simplest.py as the m / M -> 0 limit of the compass's
extended-coordinate impact: the new stance rate conserves the hip's angular
momentum about the landing contact, the massless leg's rate keeps its foot
mass's velocity across the leg.  Only the stance rate carries kinetic energy,
so N(alpha) has rank one (sigma2 = 0).
"""

from __future__ import annotations

import math

import numpy as np

from semifoot_gen import _checks
from semifoot_gen.errors import InputError
from semifoot_gen.impact.algebra import HeelStrike
from semifoot_gen.models.simplest.kernels import K

HALF_PI = 0.5 * math.pi


def heel_strike(params, theta, dtheta) -> HeelStrike:
    """The leading-order heel-strike at pre-impact angles theta = [theta1-, theta2-] [rad] and rates [rad/s].

    The impulse field holds minus the ground's impulse on the landing foot, (X, Z) [N s] (no hip rows: the
    massless legs carry no impulse of their own at leading order).
    """
    th, _ = _checks.rows(theta, 2, "theta")
    dth, _ = _checks.rows(dtheta, 2, "dtheta")
    if th.shape[0] != 1 or dth.shape[0] != 1:
        raise InputError(f"heel_strike takes one state: theta and dtheta of shape (2,); got {np.shape(theta)}, {np.shape(dtheta)}")
    _checks.leg_angles(th[0], params.gamma, "theta")
    out = np.empty(len(K.HS_NAMES))
    K.heel_strike(th[0], dth[0], params.vector(), out)
    rates = out[[K.HS_DTHETA1_PLUS, K.HS_DTHETA2_PLUS]].copy()
    return HeelStrike(th[0][::-1].copy(), rates, float(out[K.HS_DELTA_E]), out[[K.HS_CONTACT_X, K.HS_CONTACT_Z]].copy())


def impact_matrix(params, alpha):
    """N(alpha) [kg m^2]: Delta E_hs = -1/2 dtheta^T N dtheta at theta = (gamma + alpha, gamma - alpha).

    alpha (rad, 0 <= alpha < pi/2): a float or an array; the result has shape (2, 2) or alpha.shape + (2, 2).
    """
    p = params.vector()
    al = _checks.angles(alpha, "alpha", 0.0, HALF_PI)
    flat = al.reshape(-1)
    out = np.empty((flat.size, 2, 2))
    for i, a in enumerate(flat):
        K.impact_matrix(float(a), p, out[i])
    return out.reshape(al.shape + (2, 2))


def impact_singular_values(params, alpha):
    """(sigma1, sigma2) of N(alpha) [kg m^2]: (N11, 0), N being diagonal of rank one. Floats for a float alpha."""
    N = impact_matrix(params, alpha)
    s1, s2 = N[..., 0, 0], np.abs(N[..., 1, 1])
    if np.ndim(alpha) == 0:
        return float(s1), float(s2)
    return s1, s2


def sv_sweep(params, R, alpha):
    """sigma1, sigma2 of N on the grid R x alpha [m x rad], shape (len(R), len(alpha))."""
    Rs = _checks.angles(R, "R", 0.0, params.l, hi_open=True)
    al = _checks.angles(alpha, "alpha", 0.0, HALF_PI)
    if Rs.ndim != 1 or al.ndim != 1:
        raise InputError(f"R and alpha must be 1-D arrays; got shapes {Rs.shape} and {al.shape}")
    s1 = np.empty((Rs.size, al.size))
    s2 = np.empty_like(s1)
    for i, r in enumerate(Rs):
        s1[i], s2[i] = impact_singular_values(params.replace(R=float(r)), al)
    return s1, s2


def trailing_foot_velocity(params, theta_minus, dtheta_plus) -> np.ndarray:
    """Velocity (X, Z) [m/s] of the trailing foot centre just after heel-strike (stance frame).

    theta_minus: pre-impact [theta1, theta2]; dtheta_plus: post-impact rates with the legs swapped (Impacts).
    """
    out = np.empty(2)
    K.trailing_foot_velocity(np.ascontiguousarray(theta_minus, dtype=np.float64),
                             np.ascontiguousarray(dtheta_plus, dtype=np.float64), params.vector(), out)
    return out


def capabilities() -> dict:
    return {"heel_strike": heel_strike, "impact_matrix": impact_matrix, "impact_singular_values": impact_singular_values,
            "sv_sweep": sv_sweep, "trailing_foot_velocity": trailing_foot_velocity}
