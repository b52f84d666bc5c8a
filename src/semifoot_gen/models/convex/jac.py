"""Exact derivatives of the convex-foot model (model.py): flow_jac, jump_jac, section_jac of hybrid/layout.py.

Everything is the chain rule over generated kernels (derive/models/convex/jac.py), so
the derivatives are those of the functions the model runs, to rounding:

* flow: M d ddtheta = [1, -1] du_H - dr, r = M ddtheta + b at the actual
  accelerations (kernels stance_jac*, stance_jac_p*); du_H from eq. (4) with
  the mode's dX_g (UVPDW), d u_H/d C_GAIN = 1 (constant torque) or 0 (passive);
* guard: the active component (as reset picks it): a sole-end switch (linear in
  theta1, gamma, psi_heel, psi_toe), the heel-strike's reduced clearance
  (kernel clearance_grad, the contacts' clamps chained), or 0 for the
  "guard_armed" jump (its time does not move with the state);
* heel-strike reset: impact.py: impact_core_jac with the impact half of
  p, the legs swapped; switch and armed events: the identity;
* section: theta2+ of to_full solves the reduced clearance = 0 (solve_theta2),
  differentiated by the implicit-function theorem.

Columns: [y (n), p (the model's 13, then the impact model's 13), c].  Two
variants of each (hybrid/layout.py): flow_jac, jump_jac, section_jac fill the
state columns only (Newton's exact Jacobian; they compile no parameter
kernel; section_jac leaves the parameter columns NaN), flow_jac_wide,
jump_jac_wide, section_jac_wide also the parameter columns (when the matrix is
wider than n) and the energy change's row.
Contacts: a sole parameter is free (theta - gamma, code FREE) or clamped at
an end (HEEL_END: psi_heel, TOE_END: psi_toe); see contact.py.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from semifoot_gen.models.convex.kernels import K
from semifoot_gen.hybrid import control as CL
from semifoot_gen.hybrid import layout as L
from semifoot_gen.hybrid import small as SM
from semifoot_gen.hybrid import variational as V
from semifoot_gen.models.convex import impact as IC
from semifoot_gen.models.convex.contact import (
    chain_contact, chain_contact_p, clamp_code, landing_code, mode_code, reduced_grad, reduced_grad_p,
)
from semifoot_gen.models.convex.flow import (
    BELOW_TOL, NP, ROLLING, TH1, TH2, TOE, W1, W2, accel, contact_of, strike_gap, switch_gap,
)

N_IMPACT = IC.N_STATE_COLS + NP  # impact_core_jac_wide columns: theta1, theta2, dtheta1, dtheta2, c1, c2, p
assert (TH1, TH2, W1, W2) == (0, 1, 2, 3)  # the kernels' state columns are the state's order


# ------------------------------------------------------------------ flow
@nb.njit(cache=True, nogil=True, inline="always")
def stance_partials(mode, y, ddth, p, A):
    """A (3 x 4) = d[r; dX_g]/dy of the mode's stance rows (kernels stance_jac, stance_jac_pivot)."""
    th, dth = y[TH1 : TH2 + 1], y[W1 : W2 + 1]
    if mode == ROLLING:
        K.stance_jac(th, dth, ddth, p, A)
    else:
        K.stance_jac_pivot(th, dth, ddth, contact_of(mode, y, p), p, A)


@nb.njit(cache=True, nogil=True, inline="always")
def stance_partials_p(mode, y, ddth, p, Ap):
    """Ap (3 x NP) = d[r; dX_g]/dp[:NP] of the mode's stance rows (a pivot's c1 chained)."""
    th, dth = y[TH1 : TH2 + 1], y[W1 : W2 + 1]
    if mode == ROLLING:
        K.stance_jac_p(th, dth, ddth, p, Ap)
        return
    B = np.empty((3, NP + 1))
    K.stance_jac_p_pivot(th, dth, ddth, contact_of(mode, y, p), p, B)
    col = K.P_PSI_TOE if mode == TOE else K.P_PSI_HEEL
    for i in range(3):
        for j in range(NP):
            Ap[i, j] = B[i, j]
        Ap[i, col] += B[i, NP]


@nb.njit(cache=True, nogil=True, inline="always")
def uvpdw_terms(mode, y, p):
    """(dX_g, dtheta_H) of the UVPDW law at y (the mode's contact)."""
    th, w = y[TH1 : TH2 + 1], y[W1 : W2 + 1]
    if mode == ROLLING:
        return K.com_x_dot(th, w, p), y[W1] - y[W2]
    return K.com_x_dot_pivot(th, w, contact_of(mode, y, p), p), y[W1] - y[W2]


@nb.njit(cache=True, nogil=True, inline="always")
def torque_jac(mode, y, p, c, A, du):
    """du[:n] = d u_H/dy of hip_torque (hybrid/control.py), from the dX_g row of A (the rest of du untouched)."""
    if not CL.reads_com_velocity(c):
        return  # passive, constant torque: u_H does not depend on the state
    vx, dthH = uvpdw_terms(mode, y, p)
    CL.state_gradient(c, vx, dthH, A[2, : y.shape[0]], W1, W2, du)


@nb.njit(cache=True, nogil=True, inline="always")
def torque_jac_p(mode, y, p, c, Ap, du):
    """du[n:] = d u_H/d[p, c] of hip_torque, from the dX_g row of Ap."""
    n = y.shape[0]
    vx, dthH = uvpdw_terms(mode, y, p) if CL.reads_com_velocity(c) else (0.0, 1.0)
    CL.parameter_gradient(c, vx, dthH, Ap[2, :NP], du, n, n + p.shape[0] + L.C_GAIN)


@nb.njit(cache=True, nogil=True, inline="always")
def _rate_column(J, w, j, M, du_j, d0, d1):
    """Column j of the rate rows of J: M^-1 ([1, -1] du_j - [d0, d1])."""
    r0 = du_j - d0
    r1 = -du_j - d1
    det = M[0, 0] * M[1, 1] - M[0, 1] * M[1, 0]
    J[W1 * w + j] = (M[1, 1] * r0 - M[0, 1] * r1) / det
    J[W2 * w + j] = (M[0, 0] * r1 - M[1, 0] * r0) / det


@nb.njit(cache=True, nogil=True, inline="always")
def flow_state(mode, y, p, c, F, M, du):
    """f = rhs(y) and J's state columns (F = [f (n); J (n rows of width w)], J zeroed first); 0 or the rhs code.

    M (2 x 2) is left holding the mode's mass matrix and du (w, zeros) d u_H/dy, for flow_parameters.
    """
    n = y.shape[0]
    w = F.shape[0] // n - 1
    code = accel(mode, y, p, c, F[:n])
    if code != 0:
        return code
    J = F[n:]
    A = np.empty((3, n))
    stance_partials(mode, y, F[W1 : W2 + 1].copy(), p, A)
    if mode == ROLLING:
        K.mass_matrix(y[TH1 : TH2 + 1], p, M)
    else:
        K.mass_matrix_pivot(y[TH1 : TH2 + 1], contact_of(mode, y, p), p, M)
    torque_jac(mode, y, p, c, A, du)
    SM.fill(J, 0.0)
    J[TH1 * w + W1] = 1.0
    J[TH2 * w + W2] = 1.0
    for j in range(n):
        _rate_column(J, w, j, M, du[j], A[0, j], A[1, j])
    return 0


@nb.njit(cache=True, nogil=True, inline="always")
def flow_parameters(mode, y, p, c, F, M, du):
    """The parameter columns of J (width w > n) after flow_state(mode, y, p, c, F, M, du) returned 0."""
    n = y.shape[0]
    w = F.shape[0] // n - 1
    Ap = np.zeros((3, NP))
    stance_partials_p(mode, y, F[W1 : W2 + 1].copy(), p, Ap)
    torque_jac_p(mode, y, p, c, Ap, du)
    for j in range(n, w):  # the impact half of p and the controller (but C_GAIN) do not enter the flow
        k = j - n
        _rate_column(F[n:], w, j, M, du[j], Ap[0, k] if k < NP else 0.0, Ap[1, k] if k < NP else 0.0)


def flow_jac(mode, t, y, p, c, F):
    """flow_jac of hybrid/layout.py, the state columns only (w = n; a wider F gets J all NaN); 0 or the rhs abort code."""
    n = y.shape[0]
    code = flow_state(mode, y, p, c, F, np.empty((2, 2)), np.zeros(F.shape[0] // n - 1))
    if code == 0:
        V.state_only_flow(F, n)
    return code


def flow_jac_wide(mode, t, y, p, c, F):
    """F = [f (n); J (n x w, flattened)]: f = rhs(y), J = d rhs/d[y, p, c]; w = len(F) // n - 1 (n: state columns only).

    0 or the rhs abort code.
    """
    n = y.shape[0]
    M, du = np.empty((2, 2)), np.zeros(F.shape[0] // n - 1)
    code = flow_state(mode, y, p, c, F, M, du)
    if code == 0 and F.shape[0] > n * (n + 1):
        flow_parameters(mode, y, p, c, F, M, du)
    return code


# ------------------------------------------------------------------ events
@nb.njit(cache=True, nogil=True, inline="always")
def switch_grad(mode, y, p, G):
    """G = d/d[y, p, c] of the sole-end component of the guard that fires (as reset's _switch picks it)."""
    n = y.shape[0]
    psi = y[TH1] - p[K.P_GAMMA]
    if mode == TOE or (mode == ROLLING and p[K.P_PSI_TOE] - psi < psi - p[K.P_PSI_HEEL]):
        sign, col = 1.0, K.P_PSI_TOE  # psi - psi_toe (toe pivot) or -(psi_toe - psi) (rolling)
    else:
        sign, col = -1.0, K.P_PSI_HEEL  # psi_heel - psi (heel pivot) or -(psi - psi_heel) (rolling)
    if mode == ROLLING:
        sign = -sign
    G[TH1] = sign
    if G.shape[0] > n:
        G[n + K.P_GAMMA] = -sign
        G[n + col] = -sign


@nb.njit(cache=True, nogil=True, inline="always")
def strike_grad(mode, y, p, c, G, g, raw):
    """G's state entries of the heel-strike component: the reduced clearance (contact from the mode).

    False (G left 0) while unarmed, where the component is the constant 1; g (2 + NP), raw (4): reduced_grad's.
    """
    if y[TH1] - y[TH2] <= 2.0 * c[L.C_MIN_ALPHA]:
        return False
    th = y[TH1 : TH2 + 1].copy()
    reduced_grad(th, mode_code(mode), landing_code(th, p), p, g, raw)
    G[TH1] = g[0]
    G[TH2] = g[1]
    return True


@nb.njit(cache=True, nogil=True, inline="always")
def strike_grad_p(mode, y, p, G, g, raw):
    """G's parameter entries of the heel-strike component, after strike_grad(mode, y, p, c, G, g, raw) returned True."""
    th = y[TH1 : TH2 + 1].copy()
    reduced_grad_p(th, mode_code(mode), landing_code(th, p), p, g, raw)
    for j in range(NP):
        G[y.shape[0] + j] = g[2 + j]


@nb.njit(cache=True, nogil=True, inline="always")
def impact_rows(mode, D, w, X, k2, params):
    """D zeroed, the legs swapped, then X's rows (IC.impact_core_jac*) as D's rows W1, W2 (and n, X's third row).

    The contacts' columns c1, c2 chained into theta (and, if ``params``, into the impact half of p).
    """
    n = 4
    SM.fill(D, 0.0)
    D[TH1 * w + TH2] = 1.0
    D[TH2 * w + TH1] = 1.0
    for r in range(X.shape[0]):
        o = (W1 if r == 0 else (W2 if r == 1 else n)) * w
        for k in range(n):
            D[o + k] = X[r, k]
        chain_contact(D, o, X[r, 4], mode_code(mode), TH1)
        chain_contact(D, o, X[r, 5], k2, TH2)
        if params:
            chain_contact_p(D, o, X[r, 4], mode_code(mode), n + NP)
            chain_contact_p(D, o, X[r, 5], k2, n + NP)
            for j in range(NP):
                D[o + n + NP + j] += X[r, IC.N_STATE_COLS + j]


@nb.njit(cache=True, nogil=True, inline="always")
def strike_jac(mode, y, p, D, w):
    """D's state columns of the heel-strike reset: impact with the impact half of p, legs swapped; 0 or -1 (singular)."""
    pi = p[NP:]
    th = y[TH1 : TH2 + 1].copy()
    X = np.empty((2, IC.N_STATE_COLS))
    if IC.impact_core_jac(th, y[W1 : W2 + 1].copy(), contact_of(mode, y, pi), pi, X) == 0.0:
        return -1
    impact_rows(mode, D, w, X, landing_code(th, pi), False)
    return 0


@nb.njit(cache=True, nogil=True, inline="always")
def strike_jac_wide(mode, y, p, D, w):
    """strike_jac with the energy change's row and, when w > n, the parameter columns; 0 or -1 (singular)."""
    pi = p[NP:]
    th = y[TH1 : TH2 + 1].copy()
    X = np.empty((3, N_IMPACT))
    if IC.impact_core_jac_wide(th, y[W1 : W2 + 1].copy(), contact_of(mode, y, pi), pi, X) == 0.0:
        return -1
    impact_rows(mode, D, w, X, landing_code(th, pi), w > y.shape[0])
    return 0


@nb.njit(cache=True, nogil=True, inline="always")
def jump_start(mode, y, p, c, G, D):
    """G zeroed, D the identity, then the event at y: True for a heel-strike (still to fill), False when done.

    Done: the entry; a sole-end switch (G of its component); guard_armed (the guard
    jumped at arming: G = 0, the reset the identity).
    """
    n = y.shape[0]
    w = G.shape[0]
    SM.fill(G, 0.0)
    SM.fill(D, 0.0)
    for i in range(n):
        D[i * w + i] = 1.0
    if mode == L.ENTRY:
        return False
    sg = strike_gap(mode, y, p, c)
    if switch_gap(mode, y, p) < sg:
        switch_grad(mode, y, p, G)
        return False
    return sg >= -BELOW_TOL


def jump_jac(mode, t, y, p, c, G, D):
    """jump_jac of hybrid/layout.py, the state columns only (w = n); D's energy row NaN (all of D if w > n); 0 or -1."""
    code = 0
    if jump_start(mode, y, p, c, G, D):
        strike_grad(mode, y, p, c, G, np.empty(2 + NP), np.empty(4))
        code = strike_jac(mode, y, p, D, G.shape[0])
    V.state_only_jump(G, D, y.shape[0])
    return code


def jump_jac_wide(mode, t, y, p, c, G, D):
    """G = d guard/d[y, z] of the component that fires, D = d[reset(y); Delta E]/d[y, z] ((n + 1) x w); 0 or -1."""
    if not jump_start(mode, y, p, c, G, D):
        return 0
    g, raw = np.empty(2 + NP), np.empty(4)
    if strike_grad(mode, y, p, c, G, g, raw) and G.shape[0] > y.shape[0]:
        strike_grad_p(mode, y, p, G, g, raw)
    return strike_jac_wide(mode, y, p, D, G.shape[0])


# ------------------------------------------------------------------ section
@nb.njit(cache=True, nogil=True, inline="always")
def section_state(x, y, p, F, S, g, raw):
    """(0 or 1, theta, k1, k2): F and S zeroed, then their state columns; 1 where there is no section point.

    theta2 of to_full solves the reduced clearance = 0 (solve_theta2), differentiated
    by the implicit-function theorem; k1, k2 the contacts' clamp codes; g, raw: reduced_grad's.
    """
    n, d = y.shape[0], x.shape[0]
    wf, ws = F.shape[0] // n, S.shape[0] // d
    SM.fill(F, 0.0)
    SM.fill(S, 0.0)
    th = np.empty(2)
    th[0] = x[0]
    th[1] = IC.solve_theta2(x[0], p)
    lo, hi, gam = p[K.P_PSI_HEEL], p[K.P_PSI_TOE], p[K.P_GAMMA]
    k1, k2 = clamp_code(th[0] - gam, lo, hi), clamp_code(th[1] - gam, lo, hi)
    reduced_grad(th, k1, k2, p, g, raw)
    if not (math.isfinite(g[1]) and g[1] != 0.0):  # no section point (theta2 not found, or theta1 = theta2)
        return 1, th, k1, k2
    F[TH1 * wf] = 1.0
    F[TH2 * wf] = -g[0] / g[1]
    F[W1 * wf + 1] = 1.0
    F[W2 * wf + 2] = 1.0
    S[TH1] = 1.0
    S[ws + W1] = 1.0
    S[2 * ws + W2] = 1.0
    return 0, th, k1, k2


def section_jac(x, y, p, F, S):
    """section_jac of hybrid/layout.py, the state columns (the parameter columns NaN); 0 or 1."""
    code, _, _, _ = section_state(x, y, p, F, S, np.empty(2 + NP), np.empty(4))
    V.state_only_section(F, S, y.shape[0], x.shape[0])
    return code


def section_jac_wide(x, y, p, F, S):
    """F = d to_full(x)/d[x, p] (n x (d + len(p))), S = d to_section(y)/d[y, p] (d x (n + len(p))); 0 or 1."""
    g, raw = np.empty(2 + NP), np.empty(4)
    code, th, k1, k2 = section_state(x, y, p, F, S, g, raw)
    d = x.shape[0]
    wf = F.shape[0] // y.shape[0]
    if code == 0 and wf > d:
        reduced_grad_p(th, k1, k2, p, g, raw)
        for j in range(NP):
            F[TH2 * wf + d + j] = -g[2 + j] / g[1]
    return code
