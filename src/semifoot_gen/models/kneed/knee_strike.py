"""Impacts of the kneed biped (Sec. II-C): knee-strike and heel-strike with the two-link model.

Knee-strike (the swing knee extends, th3 = th2): an inelastic impact locks the
knee while the stance foot keeps rolling.  The knee impulse acts along
J_k = [0, -1, 1] (the knee's relative rate), and the post-impact rates are
dtheta+ = S_k w+ with S_k = [[1, 0], [0, 1], [0, 1]] (generated/kneed.py:
knee_lock_map).  Because S_k^T J_k^T = 0, the momenta S_k^T M dtheta
conjugate to the locked motion are conserved:

    S_k^T M S_k w+ = S_k^T M dtheta^-        (derive/models/kneed.py: knee_strike_blocks)

Physically these are the angular momentum of the whole robot about the
stance contact point and that of the swing leg about the hip (the tests
compute both from point masses).

Heel-strike: the paper's two-link model (both knees locked, Sec. III) with
the leg inertia I in M_i33, i.e. the compass heel-strike of
:func:`semifoot_gen.impact.heel_strike` for
:meth:`KneedParams.heel_strike_params`; afterwards the new swing knee is free,
th3+ = th2+, dth3+ = dth2+.
"""

from __future__ import annotations

from typing import NamedTuple

import numba as nb
import numpy as np

from semifoot_gen import _checks
from semifoot_gen.models.kneed.kernels import K
from semifoot_gen.errors import InputError
from semifoot_gen.hybrid import small as SM
from semifoot_gen.models.compass.impact import HeelStrike, heel_strike_core

KNEE_TOL = 1e-8  # rad (and rad/s, relative to the rates' size): how closely th3 = th2 must hold at an impact


class KneeStrike(NamedTuple):
    """Result of :func:`knee_strike`."""

    theta: np.ndarray  # [theta1, theta2, theta2] [rad] (the knee locked)
    dtheta: np.ndarray  # post-impact rates [dth1+, dth2+, dth2+] [rad/s]
    energy_change: float  # Delta E_ks [J], <= 0
    impulse: float  # knee torque impulse lambda [N m s]: M (dtheta+ - dtheta-) = J_k^T lambda


# ------------------------------------------------------------------ numba cores
@nb.njit(cache=True, nogil=True)
def knee_strike_core(th, dth, p):
    """Post-impact rates (3,), energy change and knee impulse of the knee-strike at th."""
    M = np.empty((3, 3))
    S = np.empty((3, 2))
    K.mass_matrix(th, p, M)
    K.knee_lock_map(p, S)
    ST = SM.transpose(S)
    A = SM.matmul(ST, SM.matmul(M, S))
    b = SM.matvec(ST, SM.matvec(M, dth))
    det = A[0, 0] * A[1, 1] - A[0, 1] * A[1, 0]
    w0 = (A[1, 1] * b[0] - A[0, 1] * b[1]) / det
    w1 = (A[0, 0] * b[1] - A[1, 0] * b[0]) / det
    out = np.empty(3)
    out[0] = w0
    out[1] = w1
    out[2] = w1
    dE = 0.5 * SM.dot(out, SM.matvec(M, out)) - 0.5 * SM.dot(dth, SM.matvec(M, dth))
    lam = SM.matvec(M, out - dth)[2]
    return out, dE, lam


@nb.njit(cache=True)
def kneed_heel_strike_core(th, dth, hp):
    """Two-link heel-strike of the locked kneed biped; hp: the compass vector of heel_strike_params().

    th, dth: (3,) with th3 = th2, dth3 = dth2.  Returns post (theta, dtheta) of
    shape (3,) (legs swapped, new knee free but straight), Delta E and lambda_I.
    """
    th2v = np.empty(2)
    dth2v = np.empty(2)
    th2v[0] = th[0]
    th2v[1] = th[1]
    dth2v[0] = dth[0]
    dth2v[1] = dth[1]
    dthp, dE, lam = heel_strike_core(th2v, dth2v, hp)
    tp = np.empty(3)
    dtp = np.empty(3)
    tp[0] = th[1]
    tp[1] = th[0]
    tp[2] = th[0]
    dtp[0] = dthp[0]
    dtp[1] = dthp[1]
    dtp[2] = dthp[1]
    return tp, dtp, dE, lam


# ------------------------------------------------------------------ public API
def _state(params, theta, dtheta, what):
    th, _ = _checks.rows(theta, 3, "theta")
    dth, _ = _checks.rows(dtheta, 3, "dtheta")
    if th.shape[0] != 1 or dth.shape[0] != 1:
        raise InputError(f"{what} takes one state: theta and dtheta of shape (3,); got {np.shape(theta)}, {np.shape(dtheta)}")
    _checks.leg_angles(th[0], params.gamma, "theta")  # every segment above the slope line
    return th[0], dth[0]


def knee_strike(params, theta, dtheta) -> KneeStrike:
    """Inelastic knee-strike at theta = [th1, th2, th3] with th3 = th2 (within 1e-8 rad).

    dtheta = pre-impact rates [rad/s].  The returned state has the knee locked
    (th3 = th2, dth3 = dth2); energy_change <= 0.
    """
    th, dth = _state(params, theta, dtheta, "knee_strike")
    if abs(th[2] - th[1]) > KNEE_TOL:
        raise InputError(f"knee_strike needs the knee extended, theta3 = theta2; got theta3 - theta2 = {th[2] - th[1]:.3g} rad")
    th = th.copy()
    th[2] = th[1]
    dthp, dE, lam = knee_strike_core(th, dth, params.vector())
    return KneeStrike(th, dthp, float(dE), float(lam))


def kneed_heel_strike(params, theta, dtheta) -> HeelStrike:
    """Heel-strike of the kneed biped with the swing knee locked (Sec. III two-link model).

    theta = [th1-, th2-, th3-] with th3- = th2- and dth3- = dth2- (the knee
    locked by the knee-strike).  Returns the post-impact state with the legs
    swapped, [th2-, th1-, th1-], and the new swing knee free but straight
    (dth3+ = dth2+); energy_change and impulse as for the compass model.
    """
    th, dth = _state(params, theta, dtheta, "heel_strike")
    scale = max(1.0, float(np.max(np.abs(dth))))
    if abs(th[2] - th[1]) > KNEE_TOL or abs(dth[2] - dth[1]) > KNEE_TOL * scale:
        raise InputError(
            "the kneed heel-strike needs the swing knee locked (theta3 = theta2, dtheta3 = dtheta2); got "
            f"theta3 - theta2 = {th[2] - th[1]:.3g} rad, dtheta3 - dtheta2 = {dth[2] - dth[1]:.3g} rad/s"
        )
    tp, dtp, dE, lam = kneed_heel_strike_core(th, dth, params.heel_strike_params().vector())
    return HeelStrike(tp, dtp, float(dE), lam)
