"""Stance dynamics and guard components of the convex-foot model (model.py), shared with its derivatives (jac.py)."""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from semifoot_gen.models.convex.kernels import K
from semifoot_gen.hybrid import control as CL
from semifoot_gen.hybrid import layout as L
from semifoot_gen.models.convex import impact as IC

NP = K.N_PARAMS
HALF_PI = 0.5 * math.pi
TH1, TH2, W1, W2 = K.X_THETA1, K.X_THETA2, K.X_DTHETA1, K.X_DTHETA2
ROLLING, TOE, HEEL = 0, 1, 2
EV_TOE, EV_HEEL, EV_ROLL, EV_ARMED = 3, 4, 5, 6
BELOW_TOL = 1e-9  # [m] a located heel-strike with a more negative reduced clearance is a jump at arming


@nb.njit(cache=True, nogil=True)
def contact_of(mode, y, p):
    """Sole parameter c1 [rad] of the stance contact in this mode."""
    if mode == TOE:
        return p[K.P_PSI_TOE]
    if mode == HEEL:
        return p[K.P_PSI_HEEL]
    return y[TH1] - p[K.P_GAMMA]


@nb.njit(cache=True, nogil=True)
def mode_of(y, p):
    psi = y[TH1] - p[K.P_GAMMA]
    if psi < p[K.P_PSI_HEEL]:
        return HEEL
    if psi > p[K.P_PSI_TOE]:
        return TOE
    return ROLLING


@nb.njit(cache=True, nogil=True)
def hip_torque(mode, y, p, c):
    """u_H [N m] of the controller (hybrid/control.py: 0, a constant, or eq. 4 with this model's X_g in each mode)."""
    vx = 0.0
    if CL.reads_com_velocity(c):
        th, w = y[TH1 : TH2 + 1], y[W1 : W2 + 1]
        vx = K.com_x_dot(th, w, p) if mode == ROLLING else K.com_x_dot_pivot(th, w, contact_of(mode, y, p), p)
    return CL.hip_torque(c, vx, y[W1] - y[W2])


@nb.njit(cache=True, nogil=True)
def accel(mode, y, p, c, dy):
    """dy = f(y) of the mode's stance dynamics; 0 or layout.ABORT_SINGULAR."""
    M = np.empty((2, 2))
    b = np.empty(2)
    th, w = y[TH1 : TH2 + 1], y[W1 : W2 + 1]
    if mode == ROLLING:
        K.mass_matrix(th, p, M)
        K.bias(th, w, p, b)
    else:
        c1 = contact_of(mode, y, p)
        K.mass_matrix_pivot(th, c1, p, M)
        K.bias_pivot(th, w, c1, p, b)
    u = hip_torque(mode, y, p, c)
    if not math.isfinite(u):
        return L.ABORT_SINGULAR
    r0 = u - b[0]
    r1 = -u - b[1]
    det = M[0, 0] * M[1, 1] - M[0, 1] * M[1, 0]
    dy[TH1] = y[W1]
    dy[TH2] = y[W2]
    dy[W1] = (M[1, 1] * r0 - M[0, 1] * r1) / det
    dy[W2] = (M[0, 0] * r1 - M[1, 0] * r0) / det
    return 0


@nb.njit(cache=True, nogil=True)
def strike_gap(mode, y, p, c):
    """The heel-strike component of the guard: reduced clearance [m] when armed, else 1."""
    if y[TH1] - y[TH2] <= 2.0 * c[L.C_MIN_ALPHA]:
        return 1.0
    return IC.reduced_clearance(y[TH1 : TH2 + 1], contact_of(mode, y, p), p)


@nb.njit(cache=True, nogil=True)
def switch_gap(mode, y, p):
    """The sole-end component of the guard [rad] (see the module docstring)."""
    psi = y[TH1] - p[K.P_GAMMA]
    if mode == TOE:
        return psi - p[K.P_PSI_TOE]
    if mode == HEEL:
        return p[K.P_PSI_HEEL] - psi
    return min(p[K.P_PSI_TOE] - psi, psi - p[K.P_PSI_HEEL])
