"""The kneed biped's flow core, shared by the model (model.py) and its exact derivatives (jac.py).

Indices and codes of the model, the hip torque u_H of the controller vector
and the accelerations of the free (3 dof) and locked (th3 = th2 imposed)
phases; see kneed.py for the model itself.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from semifoot_gen.models.kneed.kernels import K
from semifoot_gen.hybrid import control as CL
from semifoot_gen.hybrid import layout as L

NP = K.N_PARAMS  # the engine vector is [params (NP), two-link impact params (KC.N_PARAMS)]
FREE, LOCKED = 0, 1
TH1, TH2, TH3 = K.X_THETA1, K.X_THETA2, K.X_THETA3
W1, W2, W3 = K.X_DTHETA1, K.X_DTHETA2, K.X_DTHETA3
RESET_SINGULAR = -2


@nb.njit(cache=True, nogil=True, inline="always")
def hip_torque(y, p, c):
    """u_H [N m] of the controller (hybrid/control.py: 0, a constant, or eq. 4 with the kneed CoM)."""
    vx = K.com_x_dot(y[TH1 : TH3 + 1], y[W1 : W3 + 1], p) if CL.reads_com_velocity(c) else 0.0
    return CL.hip_torque(c, vx, y[W1] - y[W2])


@nb.njit(cache=True, nogil=True, inline="always")
def solve3(M, r, out):
    """out = M^-1 r for a symmetric positive definite 3 x 3 M (Cramer)."""
    a, b, c = M[0, 0], M[0, 1], M[0, 2]
    d, e, f = M[1, 1], M[1, 2], M[2, 2]
    A = d * f - e * e
    B = c * e - b * f
    C = b * e - c * d
    det = a * A + b * B + c * C
    D = a * f - c * c
    E = b * c - a * e
    F = a * d - b * b
    out[0] = (A * r[0] + B * r[1] + C * r[2]) / det
    out[1] = (B * r[0] + D * r[1] + E * r[2]) / det
    out[2] = (C * r[0] + E * r[1] + F * r[2]) / det


@nb.njit(cache=True, nogil=True)
def accel(mode, y, p, c, dy):
    """dy of the free (3 dof) or locked (th3 = th2 imposed) phase; 0 or layout.ABORT_SINGULAR."""
    M = np.empty((3, 3))
    b = np.empty(3)
    K.mass_matrix(y[TH1 : TH3 + 1], p, M)
    K.bias(y[TH1 : TH3 + 1], y[W1 : W3 + 1], p, b)
    u = hip_torque(y, p, c)
    if not math.isfinite(u):
        return L.ABORT_SINGULAR
    dy[TH1] = y[W1]
    dy[TH2] = y[W2]
    dy[TH3] = y[W3]
    if mode == FREE:
        r = np.empty(3)
        r[0] = u - b[0]
        r[1] = -u - b[1]
        r[2] = -b[2]
        acc = np.empty(3)
        solve3(M, r, acc)
        dy[W1], dy[W2], dy[W3] = acc[0], acc[1], acc[2]
        return 0
    a00 = M[0, 0]
    a01 = M[0, 1] + M[0, 2]
    a11 = M[1, 1] + 2.0 * M[1, 2] + M[2, 2]
    r0 = u - b[0]
    r1 = -u - b[1] - b[2]
    det = a00 * a11 - a01 * a01
    dy[W1] = (a11 * r0 - a01 * r1) / det
    dy[W2] = (a00 * r1 - a01 * r0) / det
    dy[W3] = dy[W2]
    return 0


@nb.njit(cache=True, nogil=True, inline="always")
def next_free(y, p, c):
    """FREE, or FREE | INSTANT when the straight knee would be pushed into hyperextension; < 0 if singular."""
    if y[TH3] != y[TH2] or y[W3] != y[W2]:
        return FREE
    dy = np.empty(6)
    if accel(FREE, y, p, c, dy) != 0:
        return RESET_SINGULAR
    return FREE | L.INSTANT if dy[W3] - dy[W2] < 0.0 else FREE
