"""Many steps of one walk with their exact step Jacobians in one compiled call, and their QR growth rates.

The orbit diagram keeps, at every parameter value, the post-impact states,
step periods and Jacobians DP(x_k) of hundreds of steps (analysis/orbit.py).
Called once per step from Python, the step map pays numba's dispatch of a
dozen arguments (six to nine of them cfuncs) per step and holds the GIL
meanwhile, which two threads then queue for; :func:`walk_kept` runs the
whole kept walk in one call, each step exactly one ``step_map_var`` of
hybrid/newton.py (the same compiled code, so the same numbers).
:func:`qr_log_growth` is Benettin's QR accumulation of analysis/lyapunov.py
(Householder reflections, the d x d matrices of a step map).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from semifoot_gen.hybrid import layout as L
from semifoot_gen.hybrid.newton import step_map_var


@nb.njit(cache=True, nogil=True)
def walk_kept(rhs, guard, check, reset, to_full, to_section, fjac, jjac, sjac, x0, p, c, opts, n_full, n_aux, keep):
    """(engine status, steps walked, Y, T, DP, x): up to ``keep`` steps of the step map from the section point x0.

    Y (keep, n_full): the full state at the start of each step; T (keep,): each step's duration [s];
    DP (keep, d, d): dP/dx at each step's start (exact: the model's fjac, jjac, sjac); x: the section
    point after the last step walked (x0 if none).  Rows from the first failed step on are NaN.
    """
    d = x0.shape[0]
    Y = np.full((keep, n_full), np.nan)
    T = np.full(keep, np.nan)
    DP = np.full((keep, d, d), np.nan)
    x = x0.copy()
    y = np.empty(n_full)
    for k in range(keep):
        st, xn, J, EV, _ = step_map_var(rhs, guard, check, reset, to_full, to_section, fjac, jjac, sjac, x, p, c,
                                        opts, n_full, n_aux, d)
        if st != L.WALKED:
            return st, k, Y, T, DP, x
        to_full(x, p, y)
        for i in range(n_full):
            Y[k, i] = y[i]
        T[k] = EV[EV.shape[0] - 1, L.EV_T]
        for i in range(d):
            for j in range(d):
                DP[k, i, j] = J[i, j]
        x = xn
    return L.WALKED, keep, Y, T, DP, x


@nb.njit(cache=True, nogil=True)
def qr_log_growth(J, align):
    """sum over k >= ``align`` of log |R_k[i, i]|, with Q_0 = I and J_k Q_k = Q_{k+1} R_k (J: (K, d, d)).

    Householder QR of each d x d product; a column that is exactly zero gives R_k[i, i] = 0 (-inf).
    """
    K, d = J.shape[0], J.shape[1]
    Q = np.eye(d)
    A = np.empty((d, d))
    V = np.zeros((d, d))  # the reflectors' vectors, column i for step i (zero: no reflection)
    acc = np.zeros(d)
    for k in range(K):
        for i in range(d):
            for j in range(d):
                s = 0.0
                for q in range(d):
                    s += J[k, i, q] * Q[q, j]
                A[i, j] = s
        for i in range(d):
            norm = 0.0
            for r in range(i, d):
                norm += A[r, i] * A[r, i]
            norm = math.sqrt(norm)
            for r in range(d):
                V[r, i] = 0.0
            if k >= align:
                acc[i] += math.log(norm) if norm > 0.0 else -math.inf
            if norm == 0.0:
                continue
            alpha = -norm if A[i, i] >= 0.0 else norm
            for r in range(i, d):
                V[r, i] = A[r, i]
            V[i, i] -= alpha
            vv = 0.0
            for r in range(i, d):
                vv += V[r, i] * V[r, i]
            if vv == 0.0:
                continue
            for j in range(i, d):  # A <- (I - 2 v v^T / v^T v) A
                s = 0.0
                for r in range(i, d):
                    s += V[r, i] * A[r, j]
                s *= 2.0 / vv
                for r in range(i, d):
                    A[r, j] -= s * V[r, i]
            for r in range(i, d):
                V[r, i] /= math.sqrt(vv)
        for i in range(d):  # Q = H_0 H_1 ... H_{d-1}, applied to the identity from the last reflector back
            for j in range(d):
                Q[i, j] = 1.0 if i == j else 0.0
        for i in range(d - 1, -1, -1):
            for j in range(d):
                s = 0.0
                for r in range(i, d):
                    s += V[r, i] * Q[r, j]
                for r in range(i, d):
                    Q[r, j] -= 2.0 * s * V[r, i]
    return acc
