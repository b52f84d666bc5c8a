"""Period-1 gaits of the kneed walker (UVPDW on level ground, or passive on a slope).

Same Poincare section and Newton method as gait.py: just after heel-strike the
legs are symmetric about the slope normal and the new swing knee is straight,
so the post-impact state [th1, 2 gamma - th1, 2 gamma - th1, dth1, dth2, dth2]
is fixed by x = (th1+, dth1+, dth2+).  P(x) is one kneed step (free-knee
phase, knee-strike, locked phase, heel-strike: kneed_walking.kneed_walk_core).
The result is a :class:`semifoot_gen.gait.Gait` whose ``state`` is the 6-vector
and whose ``energy_loss`` is the knee-strike plus the heel-strike loss per step.
"""

from __future__ import annotations

import dataclasses
import math

import numba as nb
import numpy as np

from semifoot_gen import _checks
from semifoot_gen.controllers import controller_vector
from semifoot_gen.errors import InputError
from semifoot_gen.gait import CONVERGED, MAX_ITER, NO_PROGRESS, SINGULAR_JACOBIAN, STEP_FAILED, Gait, _failed, _metrics, _newton_failure
from semifoot_gen.kneed_params import KneedParams
from semifoot_gen.kneed_walking import (
    STATUS_NAMES,
    WALKED,
    free_check,
    free_rhs,
    kneed_walk_core,
    knee_event,
    locked_check,
)
from semifoot_gen.walking import compass_event, compass_rhs


@nb.njit(cache=True, nogil=True)
def _full(x, gamma):
    th2 = 2.0 * gamma - x[0]
    return np.array([x[0], th2, th2, x[1], x[2], x[2]])


@nb.njit(cache=True, nogil=True)
def kneed_step_map(fr, fe, fc, lr, le, lc, x, p, hp, c, opts):
    """(status, x_next, info) with info = [t_strike, th1-, th2-, dth1-, dth2-, dE_knee + dE_heel, dE_knee]."""
    status, k, T, Y, info_, ks, hs, nsc, mc = kneed_walk_core(
        fr, fe, fc, lr, le, lc, _full(x, p[11]), p, hp, c, 1, opts[0], opts[1], opts[2], opts[3], False
    )
    xn = np.full(3, np.nan)
    info = np.full(7, np.nan)
    if status != WALKED:
        return status, xn, info
    xn[0] = hs[0, 2]
    xn[1] = hs[0, 5]
    xn[2] = hs[0, 6]
    info[0] = hs[0, 0]
    info[1:5] = hs[0, 1:5]
    info[5] = hs[0, 7] + ks[0, 8]
    info[6] = ks[0, 8]
    return WALKED, xn, info


@nb.njit(cache=True, nogil=True)
def kneed_jacobian(fr, fe, fc, lr, le, lc, x, p, hp, c, opts, fd):
    J = np.empty((3, 3))
    for j in range(3):
        hj = fd * max(1.0, abs(x[j]))
        xp = x.copy()
        xm = x.copy()
        xp[j] += hj
        xm[j] -= hj
        sp, fp, _ = kneed_step_map(fr, fe, fc, lr, le, lc, xp, p, hp, c, opts)
        if sp != WALKED:
            return sp, J
        sm, fm, _ = kneed_step_map(fr, fe, fc, lr, le, lc, xm, p, hp, c, opts)
        if sm != WALKED:
            return sm, J
        for i in range(3):
            J[i, j] = (fp[i] - fm[i]) / (2.0 * hj)
    return WALKED, J


@nb.njit(cache=True, nogil=True)
def kneed_newton(fr, fe, fc, lr, le, lc, x0, p, hp, c, opts, tol, max_iter, fd):
    """Newton on P(x) - x with step halving (as gait.newton)."""
    x = x0.copy()
    st, fx, _ = kneed_step_map(fr, fe, fc, lr, le, lc, x, p, hp, c, opts)
    if st != WALKED:
        return STEP_FAILED, st, x, math.inf, 0
    F = fx - x
    res = np.max(np.abs(F))
    for it in range(max_iter):
        if res < tol:
            return CONVERGED, WALKED, x, res, it
        sj, J = kneed_jacobian(fr, fe, fc, lr, le, lc, x, p, hp, c, opts, fd)
        if sj != WALKED:
            return STEP_FAILED, sj, x, res, it
        A = J - np.eye(3)
        if abs(np.linalg.det(A)) < 1e-14:
            return SINGULAR_JACOBIAN, WALKED, x, res, it
        dx = np.linalg.solve(A, -F)
        lam = min(1.0, 0.2 / max(abs(dx[0]), 1e-300), 2.0 / max(np.max(np.abs(dx)), 1e-300))
        accepted = False
        for _ in range(30):
            xt = x + lam * dx
            st, ft, _ = kneed_step_map(fr, fe, fc, lr, le, lc, xt, p, hp, c, opts)
            if st == WALKED:
                Ft = ft - xt
                rt = np.max(np.abs(Ft))
                if rt < res or rt < tol:
                    x, F, res = xt, Ft, rt
                    accepted = True
                    break
            lam *= 0.5
        if not accepted:
            if res < 100.0 * tol:
                return CONVERGED, WALKED, x, res, it + 1
            return NO_PROGRESS, st, x, res, it + 1
    if res < tol:
        return CONVERGED, WALKED, x, res, max_iter
    return MAX_ITER, WALKED, x, res, max_iter


_FUNCS = (free_rhs, knee_event, free_check, compass_rhs, compass_event, locked_check)


def _settings(params, controller, min_alpha, t_max, rtol, atol, h_max, scuff_tol, allow_scuff):
    if not isinstance(params, KneedParams):
        raise TypeError(f"expected KneedParams; got {type(params).__name__}")
    problems = _checks.option_problems(positive=(("t_max", t_max), ("rtol", rtol), ("atol", atol), ("h_max", h_max)),
                                       nonnegative=(("scuff_tol", scuff_tol),))
    if problems:
        raise InputError("invalid options: " + "; ".join(problems))
    c = np.concatenate([controller_vector(controller, params, float(min_alpha)), [float(scuff_tol), 1.0 if allow_scuff else 0.0]])
    return params.vector(), params.heel_strike_params().vector(), c, np.array([t_max, rtol, atol, h_max], float)


def _reduce(guess, params):
    if isinstance(guess, Gait):
        guess = guess.state
    arr = np.asarray(guess, dtype=float)
    if arr.shape == (6,):
        _checks.finite(arr, "guess")
        return np.array([arr[0], arr[3], arr[4]])
    if arr.shape == (4,):
        _checks.finite(arr, "guess")
        return np.array([arr[0], arr[2], arr[3]])
    raise InputError(f"guess must be a post-impact state of shape (6,) (kneed) or (4,) (compass); got shape {arr.shape}")


DEFAULT_GUESSES = ((0.25, 1.2, 0.0), (0.25, 1.0, 0.4), (0.2, 1.0, 0.0), (0.3, 1.2, -0.4), (0.16, 0.9, 0.0))


def find_kneed_gait(
    params: KneedParams,
    controller,
    guess=None,
    *,
    tol: float = 1e-11,
    max_iter: int = 40,
    fd_step: float = 1e-6,
    rtol: float = 1e-12,
    atol: float = 1e-13,
    min_alpha: float = 0.01,
    t_max: float = 10.0,
    h_max: float = 0.05,
    settle_steps: int = 20,
    scuff_tol: float = 1e-9,
    allow_scuff: bool = False,
) -> Gait:
    """The period-1 kneed gait (see :func:`semifoot_gen.gait.find_gait`; same options and result).

    ``guess``: a 6-vector post-impact state, a compass 4-vector (the knee
    taken straight) or a Gait.  ``allow_scuff=True`` finds gaits whose swing
    foot dips below the ground (for Fig. 4); the default refuses them.
    """
    p, hp, c, opts = _settings(params, controller, min_alpha, t_max, rtol, atol, h_max, scuff_tol, allow_scuff)
    if not (isinstance(max_iter, int) and max_iter >= 1):
        raise InputError(f"max_iter={max_iter!r} must be an integer >= 1")
    if not (isinstance(fd_step, float) and 0 < fd_step < 0.1):
        raise InputError(f"fd_step={fd_step!r} must be a float in (0, 0.1)")
    g = params.gamma
    if guess is not None:
        starts = [_reduce(guess, params)]
        settle = 0
    else:
        starts = [np.array([g - a, w1, w2]) for a, w1, w2 in DEFAULT_GUESSES]
        settle = int(settle_steps)
    best = None
    for x0 in starts:
        if settle:
            y0 = np.array([x0[0], 2 * g - x0[0], 2 * g - x0[0], x0[1], x0[2], x0[2]])
            st, k, T, Y, inf, ks, hs, nsc, mc = kneed_walk_core(*_FUNCS, y0, p, hp, c, settle, opts[0], opts[1], opts[2], opts[3], False)
            if k >= 1:
                x0 = np.array([hs[k - 1, 2], hs[k - 1, 5], hs[k - 1, 6]])
        res = _finish(params, controller, p, hp, c, opts, *kneed_newton(*_FUNCS, x0, p, hp, c, opts, float(tol), int(max_iter), float(fd_step)), fd_step)
        if res.converged:
            return res
        if best is None or res.residual < best.residual:
            best = res
    if guess is None:
        best = dataclasses.replace(best, reason=best.reason + " (from every default guess)")
    return best


def _finish(params, controller, p, hp, c, opts, outcome, wst, x, res, its, fd):
    g = params.gamma
    state = np.array([x[0], 2 * g - x[0], 2 * g - x[0], x[1], x[2], x[2]])
    if outcome != CONVERGED:
        return _newton_failure(state, outcome, wst, res, its, STATUS_NAMES)
    sj, J = kneed_jacobian(*_FUNCS, x, p, hp, c, opts, fd)
    st, xn, info = kneed_step_map(*_FUNCS, x, p, hp, c, opts)
    if sj != WALKED or st != WALKED:
        return _failed(state, "step_failed: " + STATUS_NAMES[sj if sj != WALKED else st], "a probe of the converged state failed", res, its)
    mult = np.linalg.eigvals(J).astype(complex)
    mult = mult[np.argsort(-np.abs(mult))]
    res = float(np.max(np.abs(xn - x)))
    # lengths and energies: the locked model (heel_strike_params) at the impacts, where th3 = th2
    m = _metrics(params.heel_strike_params(), controller, x, info, hp)
    return Gait(state, m["period"], m["step_length"], m["speed"], m["alpha"], m["energy_loss"], mult, res, True,
                "converged", m["com_advance"], m["energy_input"], m["balance_residual"], J, int(its), "",
                knee_strike_loss=-float(info[6]))
