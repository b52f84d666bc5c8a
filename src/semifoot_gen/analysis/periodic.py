"""Period-n gaits: fixed points of the n-step map P^n, with the exact Jacobian of the chain.

For a section point x0 the orbit x_{k+1} = P(x_k), k = 0 .. n-1, and by the
chain rule D(P^n)(x0) = DP(x_{n-1}) ... DP(x_1) DP(x_0), each factor the
exact step Jacobian of hybrid/newton.py (the variational equations and the
saltation at every event; central differences of whole steps for the
finite-difference schemes).  With the parameter columns of each step,
d(P^n)/dz = sum_k DP(x_{n-1}) .. DP(x_{k+1}) dP/dz(x_k).  A period-n gait is
P^n(x) = x with P^k(x) != x for every proper divisor k of n (its least
period is n); Newton on G(x) = P^n(x) - x with step halving, as the
period-1 solver does in compiled code.
"""

from __future__ import annotations

import math

import numpy as np

from semifoot_gen.hybrid import layout as L
from semifoot_gen.hybrid import newton as NW

PRIMITIVE_TOL = 1e-6  # max |P^k(x) - x| below this for a proper divisor k of n: the orbit's period is k, not n


def chain(slv, x0, n, wide=False, exact=False):
    """(status, xs (n + 1, d), A = D(P^n)/dx (d, d), B = D(P^n)/dz (d, len(z)) or None).

    status is the engine status of the first step that failed (L.WALKED when
    all n walked); ``wide`` adds the parameter columns z = [p, c]; ``exact``
    takes the variational equations for A whatever the solver's scheme (as
    ``wide`` does).
    """
    d = slv.model.n_section
    e = slv.eng
    m = d + e.p.size + e.c.size if wide else d
    xs = np.empty((n + 1, d))
    xs[0] = x0
    A = np.eye(d)
    B = np.zeros((d, m - d)) if wide else None
    exact = exact or slv.scheme == NW.EXACT
    for k in range(n):
        if exact or wide:
            st, xn, DP, _, _ = slv.step(xs[k], m)
        else:
            st, xn, _, _, _ = slv.step(xs[k], 0)
            if st == L.WALKED:
                st, DP = slv.jacobian(xs[k])
        if st != L.WALKED or not np.all(np.isfinite(xn)):
            return (st if st != L.WALKED else L.FAILED), xs[: k + 1], None, None
        J = DP[:, :d]
        A = J @ A
        if wide:
            B = J @ B + DP[:, d:]
        xs[k + 1] = xn
    return L.WALKED, xs, A, B


def least_period(slv, x, n, tol=PRIMITIVE_TOL) -> int:
    """The least k dividing n with |P^k(x) - x| < tol (n when none; the orbit is assumed to close after n)."""
    st, xs, _, _ = chain_states(slv, x, n)
    if st != L.WALKED:
        return n
    for k in range(1, n):
        if n % k == 0 and np.max(np.abs(xs[k] - xs[0])) < tol:
            return k
    return n


def chain_states(slv, x0, n):
    """(status, xs, None, None): the orbit alone (no derivatives)."""
    d = slv.model.n_section
    xs = np.empty((n + 1, d))
    xs[0] = x0
    for k in range(n):
        st, xn, _, _, _ = slv.step(xs[k], 0)
        if st != L.WALKED or not np.all(np.isfinite(xn)):
            return (st if st != L.WALKED else L.FAILED), xs[: k + 1], None, None
        xs[k + 1] = xn
    return L.WALKED, xs, None, None


def newton_n(slv, x0, n):
    """(converged, status, x, residual, iterations, A): Newton on P^n(x) - x from x0.

    Step halving (at most ``slv.halvings`` times) while P^n fails or the
    residual grows; the first step is limited as in the compiled solver
    (0.2 rad in the first coordinate, 2 in every one).  ``status``: the
    engine status of the failure ("walked" when Newton itself stalled).
    """
    x = np.array(x0, float)
    st, xs, A, _ = chain(slv, x, n)
    if st != L.WALKED:
        return False, st, x, math.inf, 0, None
    F = xs[-1] - x
    res = float(np.max(np.abs(F)))
    it = 0
    while res >= slv.tol:
        if it >= slv.max_iter:
            return False, L.WALKED, x, res, it, A
        slv.tick()
        try:
            dx = np.linalg.solve(A - np.eye(x.size), -F)
        except np.linalg.LinAlgError:
            return False, L.WALKED, x, res, it, A
        lam = min(1.0, 0.2 / max(abs(dx[0]), 1e-300), 2.0 / max(float(np.max(np.abs(dx))), 1e-300))
        for _ in range(slv.halvings + 1):
            xt = x + lam * dx
            st, xs, At, _ = chain(slv, xt, n)
            if st == L.WALKED:
                Ft = xs[-1] - xt
                rt = float(np.max(np.abs(Ft)))
                if rt < res or rt < slv.tol:
                    break
            lam *= 0.5
        else:
            if res < 100.0 * slv.tol:
                break
            return False, st, x, res, it + 1, A
        x, F, res, A = xt, Ft, rt, At
        it += 1
    return True, L.WALKED, x, res, it, A


def sorted_eigvals(A) -> np.ndarray:
    mult = np.linalg.eigvals(A).astype(complex)
    return mult[np.argsort(-np.abs(mult))]
