"""The period-n branch F(x, theta) = P^n(x; theta) - x = 0 of :func:`bifurcations`: residual, tangent, corrector.

One evaluation is the chain of n exact steps (analysis/periodic.py).  The
x-columns of dF/du = [D(P^n) - I, dP^n/dtheta] come with every step's
variational equations; the parameter column needs the step's parameter
columns as well ("wide": every field of z = [p, c], about twice the cost of
dP/dx alone for a walker with 3 section coordinates), times dz/dtheta.
That column enters only the Newton matrix and the tangent, never F or the
multipliers, so the corrector of a continuation step computes it at its
second evaluation (again only after a move of more than COL_MOVE) and
reuses it (``col``); the x-columns, F and D(P^n) are exact at every point.
"""

from __future__ import annotations

import numpy as np

import dataclasses

from semifoot_gen.analysis import periodic as PO
from semifoot_gen.analysis.sensitivity import z_derivative
from semifoot_gen.errors import InputError
from semifoot_gen.hybrid import layout as L

CORRECTOR_TOL = 1e-11  # max |P^n(x) - x| of a branch point
DZ_REUSE = 1e-3  # relative parameter distance within which dz/dtheta is reused (Family.dz_at)
AFFINE_TOL = 1e-10  # z(theta) this close (relative) to a cached point's linear prediction: dz/dtheta reused
COL_MOVE = 1e-3  # a reused parameter column older than this move of u is computed again (correct)


def tests_of(mult) -> np.ndarray:
    """(psi_fold, psi_flip, psi_torus) of the multipliers ``mult`` (analysis/bifurcation.py's docstring)."""
    mu = np.asarray(mult, complex)
    pairs = [mu[i] * mu[j] - 1.0 for i in range(mu.size) for j in range(i + 1, mu.size)]
    return np.array([np.prod(mu - 1.0).real, np.prod(mu + 1.0).real, np.prod(pairs).real if pairs else 1.0])


class Family:
    """F(u) of the period-n branch in one parameter, with the step's failure status kept for the end report."""

    def __init__(self, slv, name, n):
        self.slv, self.name, self.n = slv, name, n
        self.d = slv.model.n_section
        self.last_status, self._solvers, self._dz = L.WALKED, {}, []
        # a field of the parameters, else of the controller (as set_parameter; bifurcations checked the name)
        self._of_params = name in {f.name for f in dataclasses.fields(slv.eng.params)}

    def solver_of(self, theta):
        """The solver (the branch's options) at theta; InputError outside the model's valid parameters."""
        s = self._solvers.get(theta)
        if s is None:
            if len(self._solvers) > 64:
                self._solvers.clear()
            P, C = self.slv.eng.params, self.slv.eng.controller
            if self._of_params:
                P = P.replace(**{self.name: float(theta)})
            else:
                C = dataclasses.replace(C, **{self.name: float(theta)})
            s = self._solvers[theta] = self.slv.rebound(P, C)
        return s

    def dz_at(self, theta, s):
        """dz/dtheta at theta (s: the solver there).  Closed-form algebra, smooth: a cached value is reused within
        DZ_REUSE of theta, or where z(theta) lies on the cached point's tangent line (z affine in theta between
        them, as the engine vector is in a slope); else sensitivity.z_derivative."""
        z = np.concatenate([s.eng.p, s.eng.c])
        near = [q for q in self._dz if abs(q[0] - theta) <= DZ_REUSE * max(1.0, abs(theta))]
        if near:
            return min(near, key=lambda q: abs(q[0] - theta))[2]
        scale = AFFINE_TOL * (1.0 + float(np.max(np.abs(z))))
        for th, zc, dzc in self._dz:
            if np.max(np.abs(z - zc - dzc * (theta - th))) <= scale:
                return dzc
        dz = z_derivative(s.eng, self.name, theta)
        self._dz = self._dz[-7:] + [(theta, z, dz)]
        return dz

    def solver_at(self, theta):
        """(solver, dz/dtheta) at theta."""
        s = self.solver_of(theta)
        return s, self.dz_at(theta, s)

    def residual(self, u, col=None):
        """(F (d,), dF/du (d, d + 1), D(P^n) (d, d)) at u, or None (last_status says why).

        ``col``: the parameter column dF/dtheta to use (from a nearby point); None computes it here.
        """
        d, theta = self.d, float(u[-1])
        try:
            s, dz = self.solver_at(theta) if col is None else (self.solver_of(theta), None)
        except InputError:  # outside the model's valid parameters (ParameterError is one)
            self.last_status = "invalid"
            return None
        st, xs, A, B = PO.chain(s, u[:d], self.n, wide=col is None, exact=True)
        if st != L.WALKED:
            self.last_status = st
            return None
        J = np.empty((d, d + 1))
        J[:, :d] = A - np.eye(d)
        J[:, d] = B @ dz if col is None else col
        return xs[-1] - u[:d], J, A


def tangent(J, t_old):
    """Unit null vector of J (d x (d + 1)) oriented along t_old."""
    _, _, vt = np.linalg.svd(J)
    t = vt[-1]
    return t if t @ t_old >= 0 else -t


def correct(fam, u_pred, t, max_iter=10, start=None, col=None):
    """(u, J, A) on the branch with t . (u - u_pred) = 0, or None: Newton from ``start`` (default u_pred).

    ``col`` (dF/dtheta at the last branch point): the first evaluation uses
    it, the parameter column is computed at the second and again only where
    u has moved more than COL_MOVE since (module docstring); without it every
    evaluation computes the column.  J's parameter column is from the last
    evaluation that computed it.
    """
    u = (u_pred if start is None else start).copy()
    at = None  # where the parameter column in use was computed
    for i in range(max_iter):
        fresh = col is None or (i > 0 and (at is None or np.max(np.abs(u - at)) > COL_MOVE))
        r = fam.residual(u, None if fresh else col)
        if r is None:
            return None
        F, J, A = r
        if fresh:
            col, at = J[:, fam.d].copy(), u.copy()
        if np.max(np.abs(F)) < CORRECTOR_TOL:
            if at is None:  # converged at the first evaluation, on the last point's column: the tangent needs its own
                r = fam.residual(u)
                if r is None:
                    return None
                J = r[1]
            return u, J, A
        try:
            du = np.linalg.solve(np.vstack([J, t]), -np.concatenate([F, [t @ (u - u_pred)]]))
        except np.linalg.LinAlgError:
            return None
        u = u + du
    fam.last_status = "corrector"
    return None
