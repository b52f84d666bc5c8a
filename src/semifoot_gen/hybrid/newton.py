"""The Poincaré (step-to-step) map and Newton's method on it, for any model.

Section: just after the step-ending reset (heel-strike).  The model's
``to_full`` / ``to_section`` map a section point x (dimension d, usually the
full state less the constraint that defines the section) to the full state
and back.  P(x) is one step of the walk loop.  A gait is a fixed point
P(x*) = x*, found by Newton on F(x) = P(x) - x with the exact Jacobian
(scheme EXACT: the variational equations integrated with the step and
crossed at each event, hybrid/variational.py) or a finite-difference one
(FORWARD, step sqrt(fd * 1e-3) relative, or CENTRAL, step fd), and step
halving (at most ``halvings`` times) while P fails or |F| grows.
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
FORWARD, CENTRAL, EXACT = 0, 1, 2


@nb.njit(cache=True, nogil=True, inline="always")
def step_map_var(rhs, guard, check, reset, to_full, to_section, fjac, jjac, sjac, x, p, c, opts, n_full, n_aux, m):
    """(engine status, P(x), DP, EV, DEV): one step from x with its exact derivatives.

    m = 0: no derivatives; m = d: DP = dP/dx (d x d); m = d + len(p) + len(c):
    DP = dP/d[x, p, c].  EV, DEV: the walk's event rows and their derivatives (loop.walk; DEV flat).
    """
    d = x.shape[0]
    npar = p.shape[0]
    y0 = np.empty(n_full)
    xn = np.full(d, np.nan)
    DP = np.full((d, m), np.nan)
    W0 = np.zeros((n_full, m))
    if to_full(x, p, y0) != 0:
        return L.FAILED, xn, DP, np.empty((0, L.EV_Y + 2 * n_full + n_aux)), np.empty((0, (n_full + 2) * m))
    S = np.empty(d * (n_full + npar))
    if m > 0:
        F = np.empty(n_full * (d + npar))
        if sjac(x, y0, p, F, S) != 0:
            return L.FAILED, xn, DP, np.empty((0, L.EV_Y + 2 * n_full + n_aux)), np.empty((0, (n_full + 2) * m))
        wf = d + npar
        for i in range(n_full):
            for j in range(min(m, wf)):
                W0[i, j] = F[i * wf + j]
    # np.int64(1) and a computed False: literal arguments would compile a second copy of walk
    status, k, T, Y, MS, EV, W, DEV = walk(rhs, guard, check, reset, fjac, jjac, y0, W0, d, p, c, np.int64(1), opts,
                                           n_aux, n_aux < 0)
    if status != L.WALKED:
        return status, xn, DP, EV, DEV
    y1 = EV[EV.shape[0] - 1, L.EV_Y + n_full : L.EV_Y + 2 * n_full].copy()
    if to_section(y1, p, xn) != 0:
        SM.fill(xn, np.nan)
        return L.FAILED, xn, DP, EV, DEV
    if m > 0:
        if sjac(x, y1, p, np.empty(n_full * (d + npar)), S) != 0:
            return L.FAILED, xn, DP, EV, DEV
        ws = n_full + npar
        for i in range(d):
            for j in range(m):
                acc = S[i * ws + n_full + j - d] if d <= j < d + npar else 0.0
                for q in range(n_full):
                    acc += S[i * ws + q] * W[q, j]
                DP[i, j] = acc
    return L.WALKED, xn, DP, EV, DEV


@nb.njit(cache=True, nogil=True, no_cpython_wrapper=True)
def _inf(v):
    r = 0.0
    for i in range(v.shape[0]):
        r = max(r, abs(v[i]))
    return r


@nb.njit(cache=True, nogil=True, no_cpython_wrapper=True)
def _newton_step(J, F):
    """(dx, lam): the Newton direction of (DP - I) dx = -F (J holds DP, overwritten) and its first step length.

    lam = 0 for a singular DP - I; else at most 1, keeping the angle step
    within 0.2 rad and every entry within 2.
    """
    for i in range(J.shape[0]):
        J[i, i] -= 1.0
    dx, det = SM.solve_vec(J, -F)
    if abs(det) < 1e-14:
        return dx, 0.0
    return dx, min(1.0, 0.2 / max(abs(dx[0]), 1e-300), 2.0 / max(_inf(dx), 1e-300))


_START, _PROBE, _TRIAL = 0, 1, 2  # what the one evaluation of the step map in newton was for


@nb.njit(cache=True, nogil=True)
def newton(rhs, guard, check, reset, to_full, to_section, fjac, jjac, sjac, x0, p, c, opts, n_full, n_aux, tol,
           max_iter, fd, scheme, halvings, jac_only):
    """Newton on P(x) - x, or (``jac_only``) the Jacobian DP(x0) alone.

    Returns (outcome, engine status of the last failed step, x, residual, iterations, DP, EV): DP the
    exact dP/dx at x (scheme EXACT; else d x 0, or with ``jac_only`` the difference DP(x0)), EV the
    events of the step from x (loop.walk).  EXACT needs the model's fjac, jjac, sjac; the others take
    the null stand-ins.  Failed forward probes are retried on the other side of x.  Every evaluation
    of P (start, probes, trial steps) is one call of step_map_var: the walk loop is compiled in once.
    """
    d = x0.shape[0]
    mv = d if scheme == EXACT else 0
    h = math.sqrt(fd * 1e-3) if scheme == FORWARD else fd
    x = x0.copy()
    F = np.zeros(d)
    res = math.inf
    J = np.empty((d, d))
    fplus = np.empty(d)
    fx = np.empty(d)
    dx = np.zeros(d)
    DP = np.full((d, mv), np.nan)
    EV = np.empty((0, L.EV_Y + 2 * n_full + n_aux))
    phase, it, j, hj, side, lam, tries = _START, 0, 0, 0.0, 1.0, 1.0, 0
    xe = x0.copy()
    while True:
        st, fe, DPe, EVe, _ = step_map_var(rhs, guard, check, reset, to_full, to_section, fjac, jjac, sjac, xe, p, c,
                                           opts, n_full, n_aux, mv if phase != _PROBE else 0)
        if phase == _START:
            if st != L.WALKED:
                return STEP_FAILED, st, x, math.inf, 0, DP, EVe
            F = fe - x
            res, DP, EV = _inf(F), DPe, EVe
        elif phase == _TRIAL:
            Ft = fe - xe
            if st == L.WALKED and (_inf(Ft) < res or _inf(Ft) < tol):
                x, F, res, DP, EV = xe, Ft, _inf(Ft), DPe, EVe
                it += 1
            else:  # halve while the map fails or |F| grows
                tries += 1
                lam *= 0.5
                if tries <= halvings:
                    xe = x + lam * dx
                    continue
                if res < 100.0 * tol:
                    return CONVERGED, L.WALKED, x, res, it + 1, DP, EV
                return NO_PROGRESS, st, x, res, it + 1, DP, EV
        else:  # a finite-difference probe of column j: central's minus side next, or forward's retry there
            if st != L.WALKED and (scheme == CENTRAL or side < 0.0):
                return STEP_FAILED, st, x, res, it, DP, EV
            if st != L.WALKED or (scheme == CENTRAL and side > 0.0):
                fplus[:] = fe
                side = -1.0
                xe = x.copy()
                xe[j] -= hj
                continue
            for i in range(d):
                J[i, j] = (fplus[i] - fe[i]) / (2.0 * hj) if scheme == CENTRAL else (fe[i] - fx[i]) / (side * hj)
            j += 1
        if phase != _PROBE:  # a new iterate x: converged, out of iterations, or its Jacobian next
            if not jac_only and res < tol:
                return CONVERGED, L.WALKED, x, res, it, DP, EV
            if not jac_only and it >= max_iter:
                return MAX_ITER, L.WALKED, x, res, it, DP, EV
            j = 0
            fx = F + x
        if scheme != EXACT and j < d:
            phase, side = _PROBE, 1.0
            hj = h * max(1.0, abs(x[j]))
            xe = x.copy()
            xe[j] += hj
            continue
        if scheme == EXACT:
            J[:, :] = DP
        if jac_only:
            return CONVERGED, L.WALKED, x, res, it, J, EV
        dx, lam = _newton_step(J, F)
        if lam == 0.0:
            return SINGULAR_JACOBIAN, L.WALKED, x, res, it, DP, EV
        phase, tries = _TRIAL, 0
        xe = x + lam * dx

