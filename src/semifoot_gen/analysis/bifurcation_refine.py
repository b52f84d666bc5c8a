"""Refining a sign change of a test function psi between two branch points ua, ub (analysis/bifurcation.py).

In the parameter (flips and tori where the branch is a graph over theta
between ua and ub: the tangents' theta components keep one sign): psi(theta)
at the gait x(theta), found by Newton on P^n(x) - x = 0 at fixed theta with
dP/dx alone (D(P^n) - I is regular away from a multiplier +1), from the
cubic Hermite interpolant of the two end points and their tangents plus the
linear interpolation of its error at the two nearest converged points;
psi(theta) = 0 by inverse interpolation through the points with the
smallest |psi| (the branch points beside the bracket first), kept in the
bracket (regula falsi, bisection), until theta moves by less than PARAM_TOL.
Each iterate is one or two steps with dP/dx; the last Newton evaluation's
Jacobian is D(P^n) at the converged point.

Along the chord (every other case: folds, where theta turns and D(P^n) - I
is singular, or when the route above fails): Illinois on psi along the chord
between ua and ub, every iterate corrected back onto the branch, until the
branch point (x, theta) moves by less than REFINE_TOL.
"""

from __future__ import annotations

import math

import numpy as np

from semifoot_gen.analysis import periodic as PO
from semifoot_gen.analysis.bifurcation_family import CORRECTOR_TOL, correct, tests_of
from semifoot_gen.analysis.gait import Solver
from semifoot_gen.hybrid import newton as NW

REFINE_TOL = 1e-12  # the chord route stops when the point moves by less than this
PARAM_TOL = 1e-10  # the route in the parameter stops when theta moves by less than this (Event.accuracy: the last
# move; the iteration converges superlinearly, so the error is far below the last move, and 1e-9 is the floor asked)
MONOTONE = 1e-3  # |theta component| of both unit tangents at least this: the branch is a graph over theta
JUMP = 0.05  # Newton in theta landed farther than this fraction of |xb - xa| (+ 1e-6) from the prediction:
# another branch; the chord route takes over


class _Off(Exception):
    """Internal: the route in the parameter does not apply here (a step failed, Newton failed or jumped)."""


def _hermite(ta, xa, sa, tb, xb, sb):
    """The cubic Hermite interpolant x(theta) with values x and slopes s at ta and tb."""
    h = tb - ta

    def at(theta):
        s = (theta - ta) / h
        h00, h10, h01, h11 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s, -2 * s**3 + 3 * s**2, s**3 - s**2
        return h00 * xa + h10 * h * sa + h01 * xb + h11 * h * sb

    return at


def _inverse(pts):
    """theta where psi = 0 by inverse interpolation (Neville) through pts [(theta, psi)] sorted by theta, or None
    unless psi is strictly monotone over them."""
    ps = [q[1] for q in pts]
    if not (all(x < y for x, y in zip(ps, ps[1:])) or all(x > y for x, y in zip(ps, ps[1:]))):
        return None
    P = [q[0] for q in pts]
    for k in range(1, len(pts)):
        for i in range(len(pts) - k):
            P[i] = (ps[i + k] * P[i] - ps[i] * P[i + 1]) / (ps[i + k] - ps[i])
    return P[0]


def _next(known, lo, hi, last, move):
    """The next theta in the bracket (lo, hi): inverse interpolation through the (up to 4) points of ``known``
    with the smallest |psi| where psi is monotone over them, else regula falsi; bisection when the step would
    not halve the last ``move`` or leaves the bracket."""
    pts = sorted(known.items(), key=lambda q: abs(q[1]))
    for k in range(min(4, len(pts)), 1, -1):
        th = _inverse(sorted(pts[:k]))
        if th is not None and lo[0] < th < hi[0] and (last is None or abs(th - last) <= 0.5 * move):
            return th
    th = hi[0] - hi[1] * (hi[0] - lo[0]) / (hi[1] - lo[1])
    if lo[0] < th < hi[0] and (last is None or abs(th - last) <= 0.5 * move):
        return th
    return 0.5 * (lo[0] + hi[0])


class _InParameter:
    """psi(theta) on the branch between two points: the fixed point at theta from the interpolated prediction."""

    def __init__(self, fam, ua, ub, ta, tb, which):
        d = fam.d
        self.fam, self.which, self.d = fam, which, d
        self.H = _hermite(ua[-1], ua[:d], ta[:d] / ta[-1], ub[-1], ub[:d], tb[:d] / tb[-1])
        self.jump = JUMP * float(np.max(np.abs(ub[:d] - ua[:d]))) + 1e-6
        self.err = {float(ua[-1]): np.zeros(d), float(ub[-1]): np.zeros(d)}  # x - H at each converged point

    def predict(self, theta):
        (t1, t2) = sorted(self.err, key=lambda q: abs(q - theta))[:2]
        e1, e2 = self.err[t1], self.err[t2]
        return self.H(theta) + e1 + (e2 - e1) * (theta - t1) / (t2 - t1)

    def solve(self, theta):
        """(x, A, psi, (residual, DP, EV) or None) of the gait at theta (Newton with dP/dx only, to
        CORRECTOR_TOL), or raise _Off."""
        fam, n = self.fam, self.fam.n
        try:
            s = fam.solver_of(theta)
        except Exception:  # noqa: BLE001  (outside the model's valid parameters)
            raise _Off() from None
        ex = Solver(s.eng, CORRECTOR_TOL, s.max_iter, s.fd, NW.EXACT, s.halvings)
        x0 = self.predict(theta)
        if n == 1:
            outcome, _, x, res, _, A, EV = ex._newton(x0)
            ok, fixed = outcome == NW.CONVERGED, (res, A, EV)
        else:
            ok, _, x, res, _, A = PO.newton_n(ex, x0, n)
            fixed = None
        if not ok or not res < CORRECTOR_TOL or not np.all(np.isfinite(A)) or np.max(np.abs(x - x0)) > self.jump:
            raise _Off()
        self.err[theta] = x - self.H(theta)
        return x, A, tests_of(np.linalg.eigvals(A))[self.which], fixed


def in_parameter(fam, ua, ub, ta, tb, psi_a, psi_b, which, more=(), max_iter=60):
    """(u, A, accuracy, (residual, DP, EV) or None) of the zero of psi ``which`` between ua and ub in the parameter,
    or None where the route does not apply (module docstring).  ``more``: (theta, psi) of further branch points on
    the same graph over theta, for the first interpolation."""
    if ta[-1] * tb[-1] <= 0 or min(abs(ta[-1]), abs(tb[-1])) < MONOTONE or ua[-1] == ub[-1]:
        return None
    r = _InParameter(fam, ua, ub, ta, tb, which)
    known = {float(ua[-1]): psi_a, float(ub[-1]): psi_b, **{float(t): p for t, p in more}}
    lo, hi = sorted([(float(ua[-1]), psi_a), (float(ub[-1]), psi_b)])
    last, move, best = None, hi[0] - lo[0], None
    try:
        for _ in range(max_iter):
            th = _next(known, lo, hi, last, move)
            x, A, f, fixed = r.solve(th)
            known[th] = f
            if last is not None:
                move = abs(th - last)
            last, best = th, (np.concatenate([x, [th]]), A, move, fixed)
            if f == 0.0 or move <= PARAM_TOL or hi[0] - lo[0] <= PARAM_TOL:
                break
            if (f > 0) == (lo[1] > 0):
                lo = (th, f)
            else:
                hi = (th, f)
    except _Off:
        return None
    return best


def chord(fam, ua, ub, psi_a, psi_b, which, max_iter=60):
    """(u, A, accuracy, None): the zero of test function ``which`` between branch points ua and ub (Illinois)."""
    chord_ = ub - ua
    L_ = float(np.linalg.norm(chord_))
    c = chord_ / L_
    lo, hi, flo, fhi = 0.0, L_, psi_a, psi_b
    best, prev_theta, side, acc = None, None, 0, math.inf
    for _ in range(max_iter):
        s = hi - fhi * (hi - lo) / (fhi - flo) if fhi != flo else 0.5 * (lo + hi)
        if not lo < s < hi:
            s = 0.5 * (lo + hi)
        got = correct(fam, ua + s * c, c)
        if got is None:
            got = correct(fam, ua + 0.5 * (lo + hi) * c, c)
            if got is None:
                break
        u, _, A = got
        f = tests_of(np.linalg.eigvals(A))[which]
        best = (u, A)
        moved = math.inf
        if prev_theta is not None:
            acc, moved = abs(u[-1] - prev_theta[0]), float(np.linalg.norm(u - prev_theta[1]))
        prev_theta = (u[-1], u)
        # the whole point must settle, not the parameter alone: at a fold theta barely moves along the chord
        if f == 0.0 or moved <= REFINE_TOL:
            break
        if (f > 0) == (flo > 0):
            lo, flo = s, f
            if side == -1:
                fhi *= 0.5
            side = -1
        else:
            hi, fhi = s, f
            if side == 1:
                flo *= 0.5
            side = 1
    return None if best is None else (best[0], best[1], acc, None)
