"""The hip-torque laws of the controllers, compiled once for every model (controllers.py packs their vectors).

A model supplies what the law reads, its CoM velocity dX_g/dt and the hip
rate dtheta_H = dtheta1 - dtheta2, with their derivatives; the law and its
chain rule are written here only.  UVPDW (Sec. II-B, eq. 4):

    u_H = G dX_g/dt / dtheta_H,  G = M g tan(phi)  (the controller's gain, c[C_GAIN]),

so dE/dt = dtheta_H u_H = G dX_g/dt (eq. 2).  The law is singular at
dtheta_H = 0: below the threshold c[C_SINGULAR] it returns NaN and the
model's rhs stops the run with ABORT_SINGULAR.
"""

from __future__ import annotations

import math

import numba as nb

from semifoot_gen.hybrid import layout as L


@nb.njit(cache=True, nogil=True, inline="always")
def reads_com_velocity(c) -> bool:
    """True when the law needs dX_g/dt (UVPDW): a model computes it only then."""
    return c[L.C_KIND] == L.KIND_UVPDW


@nb.njit(cache=True, nogil=True, inline="always")
def hip_torque(c, x_dot, dth_h):
    """u_H [N m] of the controller vector c: 0 (passive), the constant (KIND_TORQUE), or eq. (4); NaN where singular.

    x_dot: dX_g/dt [m/s] (read by UVPDW only); dth_h: dtheta1 - dtheta2 [rad/s].
    """
    kind = c[L.C_KIND]
    if kind == L.KIND_PASSIVE:
        return 0.0
    if kind == L.KIND_TORQUE:
        return c[L.C_GAIN]
    if abs(dth_h) < c[L.C_SINGULAR]:
        return math.nan
    return c[L.C_GAIN] * x_dot / dth_h


@nb.njit(cache=True, nogil=True, inline="always")
def partials(c, x_dot, dth_h):
    """(du/d x_dot, du/d dth_h, du/d gain) of hip_torque at a regular point; all zero for the passive law.

    A state or parameter derivative follows by the chain rule:
    du = a d(x_dot) + b d(dth_h) (+ g d(gain) for the gain column).
    """
    kind = c[L.C_KIND]
    if kind == L.KIND_UVPDW:
        G = c[L.C_GAIN]
        return G / dth_h, -G * x_dot / (dth_h * dth_h), x_dot / dth_h
    if kind == L.KIND_TORQUE:
        return 0.0, 0.0, 1.0
    return 0.0, 0.0, 0.0


@nb.njit(cache=True, nogil=True, inline="always")
def state_gradient(c, x_dot, dth_h, dx_dy, w1, w2, du):
    """du[j] = d u_H / d y_j from dx_dy[j] = d(dX_g/dt)/d y_j (j < len(dx_dy)); dth_h's rates at w1, w2.

    Entries of du past len(dx_dy) are left alone.
    """
    a, b, _ = partials(c, x_dot, dth_h)
    for j in range(dx_dy.shape[0]):
        du[j] = a * dx_dy[j]
    du[w1] += b
    du[w2] -= b


@nb.njit(cache=True, nogil=True, inline="always")
def parameter_gradient(c, x_dot, dth_h, dx_dp, du, at, gain_col):
    """du[at + k] = d u_H / d p_k from dx_dp[k] = d(dX_g/dt)/d p_k, and du[gain_col] = d u_H / d gain."""
    a, _, g = partials(c, x_dot, dth_h)
    for k in range(dx_dp.shape[0]):
        du[at + k] = a * dx_dp[k]
    du[gain_col] = g
