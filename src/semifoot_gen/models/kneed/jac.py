"""Exact derivatives of the kneed biped: flow_jac, jump_jac and section_jac of hybrid/layout.py.

The derivation's kernels (derive/models/kneed.py: eom_jacobian, knee_strike_partials and the
gradients of the CoM velocity) combined by the chain rule; z = [p, c] with
p = [kneed params (NP), two-link impact params] and, of c, only C_GAIN
differentiable (the rest are switches and thresholds):

* free flow, M ddtheta = S u_H - b (S = [1, -1, 0]):
  d ddtheta = M^-1 (S du - dr), r = M ddtheta + b at the flow's ddtheta;
* locked flow, ddtheta = S_k w', S_k^T M S_k w' = S_k^T (S u_H - b):
  d ddtheta = S_k (S_k^T M S_k)^-1 S_k^T (S du - dr) at the same ddtheta;
* knee-strike (guard th3 - th2): th+ = [th1, th2, th2] (the projection),
  S_k^T M(th+) S_k w+ = S_k^T M(th+) dtheta^-; a zero-length free phase
  (the entry or heel-strike reset flags INSTANT) has G = 0, as its
  knee-strike time does not move with the state;
* heel-strike (guard 2 gamma - th1 - th2): two_link.heel_strike_jac with the
  impact parameters p[NP:]; the legs swap and th3+ = th2+, dth3+ = dth2+.

Two variants (hybrid/layout.py): flow_jac and jump_jac fill the state columns
only (Newton's exact Jacobian; they compile no parameter kernel),
flow_jac_wide and jump_jac_wide also the parameter columns and the energy
change's row; section_jac (linear maps, constant parameter columns) serves both.
"""

from __future__ import annotations

import numba as nb
import numpy as np

from semifoot_gen.models.kneed.kernels import K
from semifoot_gen.hybrid import control as CL
from semifoot_gen.hybrid import layout as L
from semifoot_gen.hybrid import small as SM
from semifoot_gen.hybrid import variational as V
from semifoot_gen.models.kneed import knee_strike as ks
from semifoot_gen.models.compass import impact as two_link
from semifoot_gen.models.kneed.flow import FREE, NP, TH1, TH2, TH3, W1, W2, W3, accel, next_free

N = K.N_STATE
N_DU = 2 * K.N_DOF + NP + 1  # d u_H / d[theta, dtheta, p[:NP], C_GAIN]


# ------------------------------------------------------------------ flow
@nb.njit(cache=True, nogil=True, inline="always")
def torque_gradient(y, p, c, du):
    """du[:N] = d u_H/d[theta (3), dtheta (3)] of the controller (hybrid/control.py); the rest of du zeroed."""
    SM.fill(du, 0.0)
    if CL.reads_com_velocity(c):
        th, dth = y[TH1 : TH3 + 1], y[W1 : W3 + 1]
        gs = np.empty(N)
        K.com_x_dot_jacobian(th, dth, p, gs)
        CL.state_gradient(c, K.com_x_dot(th, dth, p), y[W1] - y[W2], gs, W1, W2, du)


@nb.njit(cache=True, nogil=True, inline="always")
def torque_parameter_gradient(y, p, c, du):
    """du[N:] = d u_H/d[p[:NP] (NP), C_GAIN] of the controller (the parameter columns)."""
    th, dth = y[TH1 : TH3 + 1], y[W1 : W3 + 1]
    gp = np.zeros(NP)
    vx = 0.0
    if CL.reads_com_velocity(c):
        K.com_x_dot_parameter_jacobian(th, dth, p, gp)
        vx = K.com_x_dot(th, dth, p)
    CL.parameter_gradient(c, vx, y[W1] - y[W2], gp, du, N, N_DU - 1)


@nb.njit(cache=True, nogil=True, inline="always")
def flow_solver(mode, M, Q):
    """Q with d ddtheta = Q (S du - dr): M^-1 (free) or S_k (S_k^T M S_k)^-1 S_k^T (locked); both symmetric."""
    if mode == FREE:
        a, b, c = M[0, 0], M[0, 1], M[0, 2]
        d, e, f = M[1, 1], M[1, 2], M[2, 2]
        A = d * f - e * e
        B = c * e - b * f
        C = b * e - c * d
        det = a * A + b * B + c * C
        Q[0, 0], Q[0, 1], Q[0, 2] = A / det, B / det, C / det
        Q[1, 1], Q[1, 2], Q[2, 2] = (a * f - c * c) / det, (b * c - a * e) / det, (a * d - b * b) / det
        Q[1, 0], Q[2, 0], Q[2, 1] = Q[0, 1], Q[0, 2], Q[1, 2]
        return
    a00 = M[0, 0]
    a01 = M[0, 1] + M[0, 2]
    a11 = M[1, 1] + 2.0 * M[1, 2] + M[2, 2]
    det = a00 * a11 - a01 * a01
    i00, i01, i11 = a11 / det, -a01 / det, a00 / det
    Q[0, 0] = i00
    Q[0, 1] = Q[0, 2] = Q[1, 0] = Q[2, 0] = i01
    Q[1, 1] = Q[1, 2] = Q[2, 1] = Q[2, 2] = i11


@nb.njit(cache=True, nogil=True, inline="always")
def _acc_column(J, w, col, Q, du_j, er0, er1, er2):
    """Column col of the rate rows of J: Q (S du_j - dr_j), S = [1, -1, 0]."""
    v0, v1, v2 = du_j - er0, -du_j - er1, -er2
    J[W1 * w + col] = Q[0, 0] * v0 + Q[0, 1] * v1 + Q[0, 2] * v2
    J[W2 * w + col] = Q[1, 0] * v0 + Q[1, 1] * v1 + Q[1, 2] * v2
    J[W3 * w + col] = Q[2, 0] * v0 + Q[2, 1] * v1 + Q[2, 2] * v2


@nb.njit(cache=True, nogil=True, inline="always")
def flow_state(mode, y, p, c, F, Q, du):
    """f and the state columns of J (F = [f (N); J (N rows of width w)], J zeroed first); 0 or the rhs code.

    Q (3 x 3) and du (N_DU) are left holding flow_solver's matrix and d u_H/dy for flow_parameters.
    """
    w = F.shape[0] // N - 1
    code = accel(mode, y, p, c, F[:N])
    if code != 0:
        return code
    J = F[N:]
    th = y[TH1 : TH3 + 1]
    dd = F[W1 : W3 + 1].copy()  # locked: dd = S_k w'
    M = np.empty((3, 3))
    K.mass_matrix(th, p, M)
    flow_solver(mode, M, Q)
    Er = np.empty((3, N))
    K.eom_jacobian(th, y[W1 : W3 + 1], dd, p, Er)
    torque_gradient(y, p, c, du)
    SM.fill(J, 0.0)
    J[TH1 * w + W1] = 1.0
    J[TH2 * w + W2] = 1.0
    J[TH3 * w + W3] = 1.0
    for j in range(N):
        _acc_column(J, w, j, Q, du[j], Er[0, j], Er[1, j], Er[2, j])
    return 0


@nb.njit(cache=True, nogil=True, inline="always")
def flow_parameters(mode, y, p, c, F, Q, du):
    """The parameter columns of J (width w > N) after flow_state(mode, y, p, c, F, Q, du) returned 0."""
    w = F.shape[0] // N - 1
    J = F[N:]
    torque_parameter_gradient(y, p, c, du)
    Ep = np.empty((3, NP))
    K.eom_parameter_jacobian(y[TH1 : TH3 + 1], y[W1 : W3 + 1], F[W1 : W3 + 1].copy(), p, Ep)
    for k in range(NP):  # the impact parameters p[NP:] do not enter the flow
        _acc_column(J, w, N + k, Q, du[N + k], Ep[0, k], Ep[1, k], Ep[2, k])
    _acc_column(J, w, N + p.shape[0] + L.C_GAIN, Q, du[N_DU - 1], 0.0, 0.0, 0.0)


def flow_jac(mode, t, y, p, c, F):
    """flow_jac of hybrid/layout.py, the state columns only (w = n; a wider F gets J all NaN)."""
    code = flow_state(mode, y, p, c, F, np.empty((3, 3)), np.empty(N_DU))
    if code == 0:
        V.state_only_flow(F, N)
    return code


def flow_jac_wide(mode, t, y, p, c, F):
    """flow_jac of hybrid/layout.py with the parameter columns when F is wider than the state's."""
    Q, du = np.empty((3, 3)), np.empty(N_DU)
    code = flow_state(mode, y, p, c, F, Q, du)
    if code == 0 and F.shape[0] > N * (N + 1):
        flow_parameters(mode, y, p, c, F, Q, du)
    return code


# ------------------------------------------------------------------ events
@nb.njit(cache=True, nogil=True, inline="always")
def _ks_column(D, w, col, ai, r0, r1):
    """Column col of the knee-strike's rate rows from the residual partials (r0, r1): dw+ = -A^-1 dr."""
    i00, i01, i11 = ai
    D[W1 * w + col] = -(i00 * r0 + i01 * r1)
    D[W2 * w + col] = -(i01 * r0 + i11 * r1)
    D[W3 * w + col] = D[W2 * w + col]


@nb.njit(cache=True, nogil=True, inline="always")
def knee_strike_setup(y, q):
    """(theta+ (knee projected), dtheta^-, dtheta+, M(theta+), A^-1 as (i00, i01, i11)) of the knee-strike at y.

    q: the kneed parameters p[:NP]; A = S_k^T M S_k.
    """
    th = y[TH1 : TH3 + 1].copy()
    th[2] = th[1]  # the reset's projection onto the locked knee
    dthm = y[W1 : W3 + 1].copy()
    dthp, _, _ = ks.knee_strike_core(th, dthm, q)
    M = np.empty((3, 3))
    K.mass_matrix(th, q, M)
    a00 = M[0, 0]
    a01 = M[0, 1] + M[0, 2]
    a11 = M[1, 1] + 2.0 * M[1, 2] + M[2, 2]
    det = a00 * a11 - a01 * a01
    return th, dthm, dthp, M, (a11 / det, -a01 / det, a00 / det)


@nb.njit(cache=True, nogil=True, inline="always")
def knee_strike_jac(y, p, w, D):
    """D's state columns of the knee-strike's state rows at the pre-impact state y (D zeroed by the caller)."""
    q = p[:NP]
    th, dthm, dthp, M, ai = knee_strike_setup(y, q)
    _knee_strike_state_columns(D, w, th, dthm, dthp, M, ai, q)
    return 0


@nb.njit(cache=True, nogil=True, inline="always")
def _knee_strike_state_columns(D, w, th, dthm, dthp, M, ai, q):
    """knee_strike_jac's columns from knee_strike_setup's values."""
    Kj = np.empty((2, 3))
    K.knee_strike_jacobian(th, dthm, dthp, q, Kj)
    D[TH1 * w + TH1] = 1.0
    D[TH2 * w + TH2] = 1.0
    D[TH3 * w + TH2] = 1.0
    _ks_column(D, w, TH1, ai, Kj[0, 0], Kj[1, 0])
    _ks_column(D, w, TH2, ai, Kj[0, 1] + Kj[0, 2], Kj[1, 1] + Kj[1, 2])
    for j in range(3):  # d/d dtheta^-: A^-1 S_k^T M
        _ks_column(D, w, W1 + j, ai, -M[0, j], -(M[1, j] + M[2, j]))


@nb.njit(cache=True, nogil=True)
def knee_strike_jac_wide(y, p, w, D):
    """knee_strike_jac with the energy change's row and, when w > N, the kneed parameters' columns."""
    q = p[:NP]
    th, dthm, dthp, M, ai = knee_strike_setup(y, q)
    _knee_strike_state_columns(D, w, th, dthm, dthp, M, ai, q)
    Eg = np.empty(3 + NP)
    K.knee_strike_energy_gradient(th, dthm, dthp, q, Eg)
    D[N * w + TH1] = Eg[0]
    D[N * w + TH2] = Eg[1] + Eg[2]
    for j in range(3):  # d Delta E/d dtheta^- = (dtheta+ - dtheta^-)^T M
        D[N * w + W1 + j] = (dthp[0] - dthm[0]) * M[0, j] + (dthp[1] - dthm[1]) * M[1, j] + (dthp[2] - dthm[2]) * M[2, j]
    if w > N:
        Kp = np.empty((2, NP))
        K.knee_strike_parameter_jacobian(th, dthm, dthp, q, Kp)
        for k in range(NP):
            _ks_column(D, w, N + k, ai, Kp[0, k], Kp[1, k])
            D[N * w + N + k] = Eg[3 + k]
    return 0


@nb.njit(cache=True, nogil=True, inline="always")
def heel_strike_rows(D, w, Jh):
    """D of the heel-strike reset from two_link's Jacobian Jh of the impact parameters' map (D zeroed by the caller).

    The legs swap and the new swing knee is straight (th3+ = th2+ = th1-); the rates' rows, and Jh's
    energy row and impact-parameter columns when Jh has them (heel_strike_jac_wide).
    """
    D[TH1 * w + TH2] = 1.0
    D[TH2 * w + TH1] = 1.0
    D[TH3 * w + TH1] = 1.0
    two_link.place_rows(D, w, Jh, ((W1, 0), (W2, 1), (W3, 1), (N, 2)), (TH1, TH2, W1, W2), N + NP)


@nb.njit(cache=True, nogil=True, inline="always")
def jump_start(mode, y, p, c, G, D):
    """G and D zeroed, then the entry's identity (returns 1) or the mode's guard gradient in the state (0); or next_free's code (< 0)."""
    w = G.shape[0]
    SM.fill(G, 0.0)
    SM.fill(D, 0.0)
    if mode == L.ENTRY:
        for i in range(N):
            D[i * w + i] = 1.0
        return 1
    if mode == FREE:
        nxt = next_free(y, p, c)
        if nxt < 0:
            return nxt
        if not nxt & L.INSTANT:  # guard th3 - th2
            G[TH3] = 1.0
            G[TH2] = -1.0
        return 0
    G[TH1] = -1.0  # guard 2 gamma - th1 - th2
    G[TH2] = -1.0
    return 0


def jump_jac(mode, t, y, p, c, G, D):
    """jump_jac of hybrid/layout.py, the state columns only (w = n); D's energy row NaN (all of D if w > n)."""
    w = G.shape[0]
    code = jump_start(mode, y, p, c, G, D)
    if code == 0 and mode == FREE:
        knee_strike_jac(y, p, w, D)
    elif code == 0:
        heel_strike_rows(D, w, two_link.heel_strike_jac(y[TH1 : TH2 + 1].copy(), y[W1 : W2 + 1].copy(), p[NP:])[2])
    V.state_only_jump(G, D, N)
    return min(code, 0)


def jump_jac_wide(mode, t, y, p, c, G, D):
    """jump_jac of hybrid/layout.py with the energy row, and the parameter columns when G is wider than the state."""
    w = G.shape[0]
    code = jump_start(mode, y, p, c, G, D)
    if code != 0:
        return min(code, 0)
    if mode == FREE:
        return knee_strike_jac_wide(y, p, w, D)
    if w > N:
        G[N + K.P_GAMMA] = 2.0
    heel_strike_rows(D, w, two_link.heel_strike_jac_wide(y[TH1 : TH2 + 1].copy(), y[W1 : W2 + 1].copy(), p[NP:])[2])
    return 0


# ------------------------------------------------------------------ section
def section_jac(x, y, p, F, S):
    """section_jac of hybrid/layout.py (both variants: its parameter columns, theta2 = theta3 = 2 gamma - theta1, are constants)."""
    d = 3
    wf = F.shape[0] // N
    ws = S.shape[0] // d
    SM.fill(F, 0.0)
    SM.fill(S, 0.0)
    F[TH1 * wf + 0] = 1.0
    F[TH2 * wf + 0] = -1.0
    F[TH3 * wf + 0] = -1.0
    if wf > d:
        F[TH2 * wf + d + K.P_GAMMA] = 2.0
        F[TH3 * wf + d + K.P_GAMMA] = 2.0
    F[W1 * wf + 1] = 1.0
    F[W2 * wf + 2] = 1.0
    F[W3 * wf + 2] = 1.0
    S[0 * ws + TH1] = 1.0
    S[1 * ws + W1] = 1.0
    S[2 * ws + W2] = 1.0
    return 0
