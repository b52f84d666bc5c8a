"""Bifurcations along a period-n gait branch: folds, flips and tori, located by test functions and refined.

The branch F(x, theta) = P^n(x; theta) - x = 0 is followed by
pseudo-arclength in (x, theta) (as analysis/arclength.py does for n = 1),
with the exact derivatives of the n-step chain (analysis/periodic.py).  At
every point the multipliers mu_i of D(P^n) give three real test functions

    fold   psi = prod_i (mu_i - 1)            (det(D(P^n) - I): a multiplier through +1)
    flip   psi = prod_i (mu_i + 1)            (det(D(P^n) + I): a real multiplier through -1)
    torus  psi = prod_{i<j} (mu_i mu_j - 1)   (bialternate product: a complex pair through |mu| = 1)

A sign change between two branch points is refined by the Illinois
(regula falsi) iteration on psi along the chord between them, every iterate
corrected back onto the branch, until the branch point (x, theta) moves by
less than REFINE_TOL; a torus candidate whose multipliers are real there (a neutral
saddle, mu_i mu_j = 1 with both real) is not reported.
"""

from __future__ import annotations

import math

import numpy as np

from semifoot_gen.analysis import periodic as PO
from semifoot_gen.analysis.bifurcation_branch import BifurcationBranch, Event, branch_problems, end_sentence
from semifoot_gen.analysis.gait import check_period, find_gait, section_point, solver, _split
from semifoot_gen.analysis.parameters import set_parameter
from semifoot_gen.analysis.sensitivity import _value_of, z_derivative
from semifoot_gen.errors import InputError
from semifoot_gen.hybrid import layout as L

KINDS = ("fold", "flip", "torus")
REFINE_TOL = 1e-12  # the refinement stops when the point moves by less than this (Event.accuracy: theta's last move)
CORRECTOR_TOL = 1e-11  # max |P^n(x) - x| of a branch point
DZ_REUSE = 1e-3  # relative parameter distance within which dz/dtheta is reused (Family.solver_at)


def tests_of(mult) -> np.ndarray:
    """(psi_fold, psi_flip, psi_torus) of the multipliers ``mult`` (module docstring)."""
    mu = np.asarray(mult, complex)
    pairs = [mu[i] * mu[j] - 1.0 for i in range(mu.size) for j in range(i + 1, mu.size)]
    return np.array([np.prod(mu - 1.0).real, np.prod(mu + 1.0).real, np.prod(pairs).real if pairs else 1.0])


class Family:
    """F(u) of the period-n branch in one parameter, with the step's failure status kept for the end report."""

    def __init__(self, slv, name, n):
        self.slv, self.name, self.n = slv, name, n
        self.d = slv.model.n_section
        self.last_status, self._cache, self._dz = L.WALKED, {}, {}

    def solver_at(self, theta):
        """(solver, dz/dtheta) at theta.  dz/dtheta (closed-form algebra, smooth) is reused from a cached value
        within DZ_REUSE of theta: it enters only dF/dtheta (the corrector's and tangent's Jacobian), never F."""
        if theta not in self._cache:
            if len(self._cache) > 64:
                self._cache.clear()
            P, C = set_parameter(self.slv.eng.params, self.slv.eng.controller, self.name, theta)
            s = self.slv.rebound(P, C)
            near = [k for k in self._dz if abs(k - theta) <= DZ_REUSE * max(1.0, abs(theta))]
            if near:
                dz = self._dz[min(near, key=lambda k: abs(k - theta))]
            else:
                dz = self._dz[theta] = z_derivative(s.eng, self.name, theta)
            self._cache[theta] = (s, dz)
        return self._cache[theta]

    def residual(self, u):
        """(F (d,), dF/du (d, d + 1), D(P^n) (d, d)) at u, or None (last_status says why)."""
        d, theta = self.d, float(u[-1])
        try:
            s, dz = self.solver_at(theta)
        except InputError:  # outside the model's valid parameters (ParameterError is one)
            self.last_status = "invalid"
            return None
        st, xs, A, B = PO.chain(s, u[:d], self.n, wide=True)
        if st != L.WALKED:
            self.last_status = st
            return None
        J = np.empty((d, d + 1))
        J[:, :d] = A - np.eye(d)
        J[:, d] = B @ dz
        return xs[-1] - u[:d], J, A


def _tangent(J, t_old):
    _, _, vt = np.linalg.svd(J)
    t = vt[-1]
    return t if t @ t_old >= 0 else -t


def correct(fam, u_pred, t, max_iter=10):
    """(u, J, A) on the branch with t . (u - u_pred) = 0, or None."""
    u = u_pred.copy()
    for _ in range(max_iter):
        r = fam.residual(u)
        if r is None:
            return None
        F, J, A = r
        if np.max(np.abs(F)) < CORRECTOR_TOL:
            return u, J, A
        try:
            du = np.linalg.solve(np.vstack([J, t]), -np.concatenate([F, [t @ (u - u_pred)]]))
        except np.linalg.LinAlgError:
            return None
        u = u + du
    fam.last_status = "corrector"
    return None


def _land(fam, u, t, bound):
    """(u, J, A) of the branch point at the parameter ``bound`` (the last point), or None."""
    if abs(t[-1]) < 1e-12 or abs(bound - u[-1]) < 1e-14:
        return None
    e = np.zeros_like(t)
    e[-1] = 1.0
    return correct(fam, u + (bound - u[-1]) / t[-1] * t, e)


def _refine(fam, ua, ub, psi_a, psi_b, which, max_iter=60):
    """(u, A, accuracy): the zero of test function ``which`` between branch points ua and ub (Illinois)."""
    chord = ub - ua
    L_ = float(np.linalg.norm(chord))
    c = chord / L_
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
    return best, acc


def _event(fam, kind, u, A, acc, find_kw, turns):
    """The Event at branch point u (its gait re-solved there by find_gait with the period)."""
    n, d = fam.n, fam.d
    s, _ = fam.solver_at(float(u[-1]))
    P, C = s.eng.params, s.eng.controller
    mult = PO.sorted_eigvals(A)
    w, V = np.linalg.eig(A)
    target = {"fold": 1.0, "flip": -1.0}.get(kind)
    i = int(np.argmin(np.abs(w - target))) if target is not None else int(np.argmin(np.abs(np.abs(w) - 1.0)
                                                                                      + (np.abs(w.imag) < 1e-9)))
    g = find_gait(P, C, s.full(u[:d]), period=n, **find_kw)
    return Event(kind, float(u[-1]), fam.name, n, g, mult, np.real_if_close(V[:, i]), complex(w[i]), float(acc),
                 bool(turns), P, C)


def bifurcations(params, controller, name: str, values, *, period: int = 1, guess=None, max_points: int = 2000,
                 ds_max: float = 0.2, ds_min: float = 1e-7, until: str | None = None, **find_kw) -> BifurcationBranch:
    """Follow the period-``period`` gait branch in the field ``name`` over ``values`` and find its bifurcations.

    ``values``: parameter values in the field's unit (at least two, finite);
    the branch starts at values[0] (``guess``: a Gait, state or section
    point, else find_gait's search with the period) and is followed by
    pseudo-arclength towards values[-1], every point kept within
    [min(values), max(values)] and the parameter step at most the spacing of
    ``values``.  Each fold, flip and torus on the way is refined to
    REFINE_TOL in the parameter (``Event.accuracy`` reports the last move).
    The result says where and why the branch ended (``ended``,
    ``end_reason``): the far end of ``values``, or the branch stopped (the
    walker falls, scuffs, the controller turns singular, the corrector
    fails), or max_points; with ``until`` (a kind) it ends at the first
    event of that kind (``ended`` "until").  find_gait keywords (tolerances,
    model options) pass through.
    """
    n = check_period(period)
    if until is not None and until not in KINDS:
        raise InputError(f"until={until!r} must be None or one of {KINDS}")
    stop_k = None if until is None else KINDS.index(until)
    vals = branch_problems(params, controller, name, values, max_points, ds_max, ds_min)
    lo, hi = float(np.min(vals)), float(np.max(vals))
    h = float(np.max(np.abs(np.diff(vals))))
    direction = math.copysign(1.0, vals[-1] - vals[0])
    base = solver(params, controller, **_split(find_kw))
    _value_of(base.eng, name)
    P0, C0 = set_parameter(params, controller, name, float(vals[0]))
    g0 = find_gait(P0, C0, guess, period=n, **find_kw)
    if not g0.converged:
        raise InputError(f"no period-{n} gait to start the branch from at {name}={vals[0]}: {g0.reason}")
    slv0 = base.rebound(P0, C0)
    fam = Family(slv0, name, n)
    u = np.concatenate([section_point(slv0, g0), [float(vals[0])]])
    r = fam.residual(u)
    if r is None:
        raise InputError(f"the period-{n} orbit's steps fail at {name}={vals[0]}: cannot follow the branch")
    t = _tangent(r[1], np.concatenate([np.zeros(fam.d), [direction]]))
    us, As, ts = [u], [r[2]], [t]
    ds = min(ds_max, h / max(abs(t[-1]), 1e-12))
    ended = "max_points"
    while len(us) < max_points:
        if ds < ds_min:
            ended = "stopped"
            break
        got = correct(fam, u + ds * t, t)
        if got is None:
            ds *= 0.5
            continue
        u_new, J, A = got
        if not lo - 1e-12 <= u_new[-1] <= hi + 1e-12:
            ended = "end"
            last = _land(fam, u, t, hi if u_new[-1] > hi else lo)
            if last is not None:
                us.append(last[0])
                As.append(last[2])
                ts.append(_tangent(last[1], t))
            break
        t_new = _tangent(J, t)
        if abs(u_new[-1] - u[-1]) > 1.5 * h or t_new @ t < 0.9:
            ds *= 0.5
            continue
        u, t = u_new, t_new
        us.append(u)
        As.append(A)
        ts.append(t)
        ds = min(ds * 1.3, ds_max, h / max(abs(t[-1]), 1e-12))
        if stop_k is not None and tests_of(np.linalg.eigvals(As[-2]))[stop_k] * tests_of(np.linalg.eigvals(A))[stop_k] < 0:
            ended = "until"
            break
    events = _events(fam, us, As, ts, find_kw)
    reason = end_sentence(fam, ended, us[-1][-1], vals[-1])
    return BifurcationBranch(name, n, np.array([q[-1] for q in us]), np.array([q[:-1] for q in us]),
                             np.array([PO.sorted_eigvals(A) for A in As]),
                             np.array([tests_of(np.linalg.eigvals(A)) for A in As]), tuple(events), ended, reason,
                             g0, model=slv0.model.name)


def _events(fam, us, As, ts, find_kw) -> list:
    """Every sign change of a test function between consecutive points, refined, in branch order."""
    psi = [tests_of(np.linalg.eigvals(A)) for A in As]
    out = []
    for k in range(len(us) - 1):
        for which, kind in enumerate(KINDS):
            a, b = psi[k][which], psi[k + 1][which]
            if not (a * b < 0):
                continue
            got, acc = _refine(fam, us[k], us[k + 1], a, b, which)
            if got is None:
                continue
            u, A = got
            mult = np.linalg.eigvals(A)
            if kind == "torus" and not np.any((np.abs(mult.imag) > 1e-8) & (np.abs(np.abs(mult) - 1.0) < 1e-6)):
                continue  # a neutral saddle (two real multipliers with product 1), not a torus
            out.append(_event(fam, kind, u, A, acc, find_kw, ts[k][-1] * ts[k + 1][-1] < 0))
    return out

