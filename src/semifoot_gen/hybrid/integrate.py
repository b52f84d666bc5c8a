"""Adaptive DOP853 integration with event location, inside numba, for any model.

The integrator knows nothing about bipeds: the model's flow, guard and check
arrive as ``numba.cfunc`` arguments with the signatures of
:mod:`semifoot_gen.hybrid.layout` (numba types a cfunc argument as a
first-class ``FunctionType``, so this is compiled once, not once per model,
and its machine code is cached on disk; a jitted dispatcher passed as an
argument would force a recompilation in every process, and a cfunc used as a
*global* cannot be cached).  :func:`integrate_event` integrates one phase of
one mode from (t0, y0) until the armed guard crosses zero downwards, a check
failure, an abort code from rhs, t_max, ``max_steps`` integrator steps or a
step-size underflow, and optionally records every accepted step.

Method: the 8th-order Dormand-Prince pair with the 5th/3rd-order error
estimate and step control of Hairer, Norsett & Wanner (as in
``scipy.integrate.DOP853``), error norm RMS over components with
scale = atol + rtol * max(|y|, |y_new|).  Event location: once an accepted
step brackets a sign change of the armed guard, the crossing time s in
(0, h] is found by the Illinois (modified regula falsi) method, each trial
state being one fresh DOP853 step of length s from the bracketing step's
start, so the located state carries the method's full order (no
interpolant).  Iteration stops when the guard is below ``EVENT_TOL`` or the
bracket is 4 ulps wide.

Variational equations: with ``fjac`` (layout.FLOW_JAC_SIG) and an augmented
state [y (nv), W (nv x m, row-major)], each stage also evaluates
W' = f_y W + [0 | f_z] (the last m - d columns of W are parameter columns),
so the derivatives are integrated by the same steps as the state; the step
size control and the event location look at the state y only.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from semifoot_gen.hybrid import dop853_tableau as TB
from semifoot_gen.hybrid import small as SM

# Integration outcomes (the walk loop turns them into engine statuses).
EVENT = 0  # the guard crossed while armed
T_MAX = 1  # no event before t_max
UNDERFLOW = 2  # step size fell below 1e-14 * max(1, |t|), or the state is not finite
ABORT = 3  # rhs returned a nonzero code (stored in the result)
CHECK = 4  # check returned a negative code (stored in the result)
LIMIT = 5  # max_steps integrator steps (accepted or rejected) without an event

EVENT_TOL = 1e-14

_A = np.ascontiguousarray(TB.A[: TB.N_STAGES, : TB.N_STAGES])
_B = np.ascontiguousarray(TB.B)
_C = np.ascontiguousarray(TB.C[: TB.N_STAGES])
_E3 = np.ascontiguousarray(TB.E3)
_E5 = np.ascontiguousarray(TB.E5)
_NS = TB.N_STAGES
SAFETY = 0.9
MIN_FACTOR = 0.2
MAX_FACTOR = 10.0
ERR_EXP = -1.0 / 8.0


@nb.njit(cache=True, nogil=True, inline="always")
def deriv(rhs, fjac, mode, t, y, p, c, dy, nv, d, Jb):
    """dy = f(y) of the mode's flow, and of the variational equations when y is augmented (module doc)."""
    if y.shape[0] == nv:
        return rhs(mode, t, y, p, c, dy)
    code = fjac(mode, t, y[:nv], p, c, Jb)
    if code != 0:
        return code
    m = (y.shape[0] - nv) // nv
    w = Jb.shape[0] // nv - 1
    for i in range(nv):
        dy[i] = Jb[i]
    for i in range(nv):
        row = nv + i * w
        for j in range(m):
            acc = Jb[row + nv + j - d] if j >= d else 0.0
            for k in range(nv):
                acc += Jb[row + k] * y[nv + k * m + j]
            dy[nv + i * m + j] = acc
    return 0


@nb.njit(cache=True, nogil=True, no_cpython_wrapper=True)
def rk_step(rhs, fjac, mode, t, y, h, p, c, K, ytmp, ynew, nv, d, Jb):
    """One DOP853 step of length h from (t, y) with K[0] = f(t, y) given.

    Fills K[1:12], ynew and K[12] = f(t + h, ynew).  Returns the rhs code
    (0 when every stage evaluated).
    """
    n = y.shape[0]
    for s in range(1, _NS):
        for i in range(n):
            acc = 0.0
            for j in range(s):
                acc += _A[s, j] * K[j, i]
            ytmp[i] = y[i] + h * acc
        if n == nv:  # the plain flow: the model's rhs straight away (the hot path of every walk)
            code = rhs(mode, t + _C[s] * h, ytmp, p, c, K[s])
        else:
            code = deriv(rhs, fjac, mode, t + _C[s] * h, ytmp, p, c, K[s], nv, d, Jb)
        if code != 0:
            return code
    for i in range(n):
        acc = 0.0
        for j in range(_NS):
            acc += _B[j] * K[j, i]
        ynew[i] = y[i] + h * acc
    return deriv(rhs, fjac, mode, t + h, ynew, p, c, K[_NS], nv, d, Jb)


@nb.njit(cache=True, nogil=True, no_cpython_wrapper=True)
def error_norm(y, ynew, h, K, rtol, atol, nv):
    """Scaled RMS error of the DOP853 step over the state (Hairer's combined 5th/3rd-order estimate)."""
    n = nv
    e5 = 0.0
    e3 = 0.0
    for i in range(n):
        sc = atol + rtol * max(abs(y[i]), abs(ynew[i]))
        a5 = 0.0
        a3 = 0.0
        for j in range(_NS + 1):
            a5 += _E5[j] * K[j, i]
            a3 += _E3[j] * K[j, i]
        e5 += (a5 / sc) ** 2
        e3 += (a3 / sc) ** 2
    if e5 == 0.0 and e3 == 0.0:
        return 0.0
    return abs(h) * e5 / math.sqrt((e5 + 0.01 * e3) * n)


@nb.njit(cache=True, nogil=True, no_cpython_wrapper=True)
def initial_step(y, f0, rtol, atol, nv):
    """Hairer's first-guess step size from |y| and |f(y)| of the state (no extra rhs call)."""
    n = nv
    d0 = 0.0
    d1 = 0.0
    for i in range(n):
        sc = atol + rtol * abs(y[i])
        d0 += (y[i] / sc) ** 2
        d1 += (f0[i] / sc) ** 2
    d0 = math.sqrt(d0 / n)
    d1 = math.sqrt(d1 / n)
    if d0 < 1e-5 or d1 < 1e-5:
        return 1e-6
    return 0.01 * d0 / d1


@nb.njit(cache=True, nogil=True, inline="always")
def _grow(ts, ys, n):
    ts2 = np.empty(2 * ts.shape[0])
    ys2 = np.empty((2 * ts.shape[0], ys.shape[1]))
    for i in range(n):
        ts2[i] = ts[i]
        SM.put_row(ys2, i, ys[i])
    return ts2, ys2


@nb.njit(cache=True, nogil=True, inline="always")
def _finite(y):
    for i in range(y.shape[0]):
        if not math.isfinite(y[i]):
            return False
    return True


@nb.njit(cache=True, nogil=True, inline="always")
def _push(ts, ys, nrec, t, y, record):
    """Record (t, y): appended when ``record``, else kept as the single end sample."""
    if not record:
        ts[1] = t
        SM.put_row(ys, 1, y)
        return ts, ys, 2
    if nrec == ts.shape[0]:
        ts, ys = _grow(ts, ys, nrec)
    ts[nrec] = t
    SM.put_row(ys, nrec, y)
    return ts, ys, nrec + 1


@nb.njit(cache=True, nogil=True, no_cpython_wrapper=True)
def locate_event(rhs, fjac, event, mode, t, y, h, p, c, K, Ktry, ytmp, ytry, g_old, g_new, nv, d, Jb):
    """Illinois on s in (0, h] for the guard crossing of the step from (t, y); ytry = the state at t + s.

    Trial states are fresh DOP853 steps of length s from (t, y) of the state alone; with an
    augmented y one more step of the located length carries the derivatives to the event.
    Returns (rhs code, s).
    """
    yp = y[:nv].copy()
    Kp = np.empty((_NS + 1, nv))
    tmp = np.empty(nv)
    tri = np.empty(nv)
    a, fa = 0.0, g_old
    b, fb = h, g_new
    side = 0
    s = h
    fs = g_new
    for _ in range(60):
        s = b - fb * (b - a) / (fb - fa)
        if not (a < s < b):
            s = 0.5 * (a + b)
        for i in range(nv):
            Kp[0, i] = K[0, i]
        code = rk_step(rhs, fjac, mode, t, yp, s, p, c, Kp, tmp, tri, nv, d, Jb)
        if code != 0:
            return code, s
        fs = event(mode, t + s, tri, p, c)
        if fs > 0.0:
            a, fa = s, fs
            if side == -1:
                fb *= 0.5
            side = -1
        else:
            b, fb = s, fs
            if side == 1:
                fa *= 0.5
            side = 1
        if abs(fs) < EVENT_TOL or (b - a) <= 4.0 * 2.2e-16 * max(1.0, abs(t + b)):
            break
    collapsed = fs > 0.0 and abs(fs) >= EVENT_TOL
    if collapsed:
        s = b  # bracket collapsed first: take the state on the far side of the guard
    if y.shape[0] == nv and not collapsed:
        for i in range(nv):
            ytry[i] = tri[i]
        return 0, s
    for i in range(y.shape[0]):
        Ktry[0, i] = K[0, i]
    return rk_step(rhs, fjac, mode, t, y, s, p, c, Ktry, ytmp, ytry, nv, d, Jb), s


@nb.njit(cache=True, nogil=True, no_cpython_wrapper=True)
def integrate_event(rhs, fjac, event, check, mode, t0, y0, p, c, t_max, rtol, atol, h_max, max_steps, record, nv, d):
    """Integrate y' = rhs(mode, ...) until the armed guard crosses zero downwards.

    y0 is the state (length nv), or the state augmented with W (module doc; d the number of W's columns
    without parameter terms); a non-finite y0 returns UNDERFLOW at once.
    Returns (outcome, code, t_end, y_end, ts, ys, n_rec, n_steps): outcome one of EVENT, T_MAX, UNDERFLOW,
    ABORT, CHECK, LIMIT; code the rhs or check code for ABORT and CHECK; (t_end, y_end) the event state (or
    the last state reached); ts[:n_rec], ys[:n_rec] the accepted steps including both ends when ``record``
    (else only the end); n_steps the accepted steps.
    """
    n = y0.shape[0]
    K = np.empty((_NS + 1, n))
    Ktry = np.empty((_NS + 1, n))
    ytmp = np.empty(n)
    ynew = np.empty(n)
    ytry = np.empty(n)
    m = (n - nv) // nv
    Jb = np.empty(nv * (1 + nv + m - d) if m > 0 else 1)
    y = y0.copy()
    t = t0
    cap = 256 if record else 2
    ts = np.empty(cap)
    ys = np.empty((cap, n))
    ts[0] = t
    SM.put_row(ys, 0, y)
    nrec = 1
    if not _finite(y):  # a NaN start would make every step size NaN and loop to max_steps
        return UNDERFLOW, 0, t, y, ts, ys, nrec, 0
    code = deriv(rhs, fjac, mode, t, y, p, c, K[0], nv, d, Jb)
    if code != 0:
        return ABORT, code, t, y, ts, ys, nrec, 0
    h = min(initial_step(y, K[0], rtol, atol, nv), h_max)
    g_old = event(mode, t, y[:nv], p, c)
    nsteps = 0
    tries = 0
    while True:
        tries += 1
        if tries > max_steps:
            return LIMIT, 0, t, y, ts, ys, nrec, nsteps
        if t >= t_max:
            return T_MAX, 0, t, y, ts, ys, nrec, nsteps
        h = min(h, t_max - t, h_max)
        if h < 1e-14 * max(1.0, abs(t)):
            return UNDERFLOW, 0, t, y, ts, ys, nrec, nsteps
        code = rk_step(rhs, fjac, mode, t, y, h, p, c, K, ytmp, ynew, nv, d, Jb)
        if code != 0:
            # A stage hit a singular point: retry smaller, give up when tiny.
            if h > 1e-10 * max(1.0, abs(t)):
                h *= 0.25
                continue
            return ABORT, code, t, y, ts, ys, nrec, nsteps
        err = error_norm(y, ynew, h, K, rtol, atol, nv)
        if not math.isfinite(err):
            h *= 0.25
            continue
        if err > 1.0:
            h *= max(MIN_FACTOR, SAFETY * err**ERR_EXP)
            continue
        # accepted
        nsteps += 1
        t_new = t + h
        st = check(mode, t_new, ynew[:nv], p, c)
        g_new = event(mode, t_new, ynew[:nv], p, c)
        if st == 1 and g_old > 0.0 and g_new <= 0.0:
            code, s = locate_event(rhs, fjac, event, mode, t, y, h, p, c, K, Ktry, ytmp, ytry, g_old, g_new, nv, d, Jb)
            if code != 0:
                return ABORT, code, t, y, ts, ys, nrec, nsteps
            ts, ys, nrec = _push(ts, ys, nrec, t + s, ytry, record)
            return EVENT, 0, t + s, ytry.copy(), ts, ys, nrec, nsteps
        t = t_new
        for i in range(n):
            y[i] = ynew[i]
            K[0, i] = K[_NS, i]
        g_old = g_new
        ts, ys, nrec = _push(ts, ys, nrec, t, y, record)
        if st < 0:
            return CHECK, st, t, y.copy(), ts, ys, nrec, nsteps
        if not _finite(y):
            return UNDERFLOW, 0, t, y.copy(), ts, ys, nrec, nsteps
        h *= min(MAX_FACTOR, SAFETY * err**ERR_EXP) if err > 0.0 else MAX_FACTOR
