"""The Poincaré (step-to-step) map and Newton's method on it, for any model.

Section: just after the step-ending reset (heel-strike).  The model's
``to_full`` / ``to_section`` map a section point x (dimension d, usually the
full state less the constraint that defines the section) to the full state
and back.  P(x) is one step of the walk loop.  A gait is a fixed point
P(x*) = x*, found by Newton on F(x) = P(x) - x with a finite-difference
Jacobian (forward, step sqrt(fd * 1e-3) relative, or central, step fd) and
step halving (at most ``halvings`` times) while P fails or |F| grows.  The
multipliers are the eigenvalues of the central-difference DP(x*).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from semifoot_gen.hybrid import layout as L
from semifoot_gen.hybrid import small as SM
from semifoot_gen.hybrid.loop import walk

CONVERGED, STEP_FAILED, SINGULAR_JACOBIAN, MAX_ITER, NO_PROGRESS = 0, 1, 2, 3, 4
NEWTON_NAMES = ("converged", "step_failed", "singular_jacobian", "max_iterations", "no_progress")
FORWARD, CENTRAL = 0, 1


@nb.njit(cache=True, nogil=True)
def step_map(rhs, guard, check, reset, to_full, to_section, x, p, c, opts, n_full, n_aux):
    """(engine status, P(x)): one step from the section point x (NaN when it fails)."""
    y0 = np.empty(n_full)
    xn = np.full(x.shape[0], np.nan)
    if to_full(x, p, y0) != 0:
        return L.FAILED, xn
    # np.int64(1) and a computed False: literal arguments would compile a second copy of walk
    status, k, T, Y, MS, EV = walk(rhs, guard, check, reset, y0, p, c, np.int64(1), opts, n_aux, n_aux < 0)
    if status != L.WALKED:
        return status, xn
    y1 = EV[EV.shape[0] - 1, L.EV_Y + n_full : L.EV_Y + 2 * n_full].copy()
    if to_section(y1, p, xn) != 0:
        SM.fill(xn, np.nan)
        return L.FAILED, xn
    return L.WALKED, xn


@nb.njit(cache=True, nogil=True)
def jacobian(rhs, guard, check, reset, to_full, to_section, x, fx, p, c, opts, n_full, n_aux, fd, scheme):
    """Finite-difference DP(x); fx = P(x) (used by the forward scheme).  Status != WALKED if a probe failed.

    Forward probes that fail are retried on the other side of x.
    """
    d = x.shape[0]
    J = np.empty((d, d))
    for j in range(d):
        hj = fd * max(1.0, abs(x[j]))
        xp = x.copy()
        xp[j] += hj
        sp, fp = step_map(rhs, guard, check, reset, to_full, to_section, xp, p, c, opts, n_full, n_aux)
        if scheme == CENTRAL:
            if sp != L.WALKED:
                return sp, J
            xm = x.copy()
            xm[j] -= hj
            sm, fm = step_map(rhs, guard, check, reset, to_full, to_section, xm, p, c, opts, n_full, n_aux)
            if sm != L.WALKED:
                return sm, J
            for i in range(d):
                J[i, j] = (fp[i] - fm[i]) / (2.0 * hj)
        else:
            if sp != L.WALKED:
                xp[j] = x[j] - hj
                sp, fp = step_map(rhs, guard, check, reset, to_full, to_section, xp, p, c, opts, n_full, n_aux)
                if sp != L.WALKED:
                    return sp, J
                hj = -hj
            for i in range(d):
                J[i, j] = (fp[i] - fx[i]) / hj
    return L.WALKED, J


@nb.njit(cache=True, nogil=True, no_cpython_wrapper=True)
def _inf(v):
    r = 0.0
    for i in range(v.shape[0]):
        r = max(r, abs(v[i]))
    return r


@nb.njit(cache=True, nogil=True)
def newton(rhs, guard, check, reset, to_full, to_section, x0, p, c, opts, n_full, n_aux, tol, max_iter, fd, scheme, halvings):
    """Newton on P(x) - x.  Returns (outcome, engine status of the last failed step, x, residual, iterations)."""
    x = x0.copy()
    st, fx = step_map(rhs, guard, check, reset, to_full, to_section, x, p, c, opts, n_full, n_aux)
    if st != L.WALKED:
        return STEP_FAILED, st, x, math.inf, 0
    F = fx - x
    res = _inf(F)
    h = math.sqrt(fd * 1e-3) if scheme == FORWARD else fd
    d = x.shape[0]
    for it in range(max_iter):
        if res < tol:
            return CONVERGED, L.WALKED, x, res, it
        sj, J = jacobian(rhs, guard, check, reset, to_full, to_section, x, F + x, p, c, opts, n_full, n_aux, h, scheme)
        if sj != L.WALKED:
            return STEP_FAILED, sj, x, res, it
        for i in range(d):
            J[i, i] -= 1.0
        dx, det = SM.solve_vec(J, -F)
        if abs(det) < 1e-14:
            return SINGULAR_JACOBIAN, L.WALKED, x, res, it
        # keep the angle step modest; halve while the map fails or |F| grows
        lam = min(1.0, 0.2 / max(abs(dx[0]), 1e-300), 2.0 / max(_inf(dx), 1e-300))
        accepted = False
        for _ in range(halvings + 1):
            xt = x + lam * dx
            st, ft = step_map(rhs, guard, check, reset, to_full, to_section, xt, p, c, opts, n_full, n_aux)
            if st == L.WALKED:
                Ft = ft - xt
                rt = _inf(Ft)
                if rt < res or rt < tol:
                    x, F, res = xt, Ft, rt
                    accepted = True
                    break
            lam *= 0.5
        if not accepted:
            if res < 100.0 * tol:
                return CONVERGED, L.WALKED, x, res, it + 1
            return NO_PROGRESS, st, x, res, it + 1
    if res < tol:
        return CONVERGED, L.WALKED, x, res, max_iter
    return MAX_ITER, L.WALKED, x, res, max_iter
