"""Bifurcations along a period-n gait branch: folds, flips and tori, located by test functions and refined.

The branch F(x, theta) = P^n(x; theta) - x = 0 is followed by
pseudo-arclength in (x, theta) (as analysis/arclength.py does for n = 1),
with the exact derivatives of the n-step chain (analysis/periodic.py).  At
every point the multipliers mu_i of D(P^n) give three real test functions

    fold   psi = prod_i (mu_i - 1)            (det(D(P^n) - I): a multiplier through +1)
    flip   psi = prod_i (mu_i + 1)            (det(D(P^n) + I): a real multiplier through -1)
    torus  psi = prod_{i<j} (mu_i mu_j - 1)   (bialternate product: a complex pair through |mu| = 1)

A sign change of a flip or torus function between two branch points where
the branch is a graph over theta is refined in the parameter: Newton on
P^n(x) = x at fixed theta (dP/dx alone) from an interpolated prediction,
inverse interpolation of psi(theta), until theta moves by less than
PARAM_TOL; folds (and any case where that fails) by the Illinois iteration
on psi along the chord between the points, every iterate corrected back
onto the branch, until the branch point (x, theta) moves by less than
REFINE_TOL (analysis/bifurcation_refine.py).  A torus candidate whose
multipliers are real there (a neutral saddle, mu_i mu_j = 1 with both real)
is not reported.  Residual, tangent and corrector: analysis/bifurcation_family.py.
"""

from __future__ import annotations

import math

import numpy as np

from semifoot_gen.analysis import periodic as PO
from semifoot_gen.analysis import bifurcation_refine as RF
from semifoot_gen.analysis.bifurcation_branch import BifurcationBranch, Event, branch_problems, end_sentence
from semifoot_gen.analysis.bifurcation_family import CORRECTOR_TOL, Family, correct, tangent, tests_of  # noqa: F401
from semifoot_gen.analysis.gait import check_period, find_gait, section_point, solver, _split
from semifoot_gen.analysis.parameters import set_parameter
from semifoot_gen.analysis.sensitivity import _value_of
from semifoot_gen.errors import InputError

KINDS = ("fold", "flip", "torus")
REFINE_TOL, PARAM_TOL = RF.REFINE_TOL, RF.PARAM_TOL


def _land(fam, u, t, bound):
    """(u, J, A) of the branch point at the parameter ``bound`` (the last point), or None."""
    if abs(t[-1]) < 1e-12 or abs(bound - u[-1]) < 1e-14:
        return None
    e = np.zeros_like(t)
    e[-1] = 1.0
    return correct(fam, u + (bound - u[-1]) / t[-1] * t, e)


def _event(fam, kind, u, A, acc, fixed, find_kw, turns):
    """The Event at branch point u: its gait is find_gait's from u with the period, or, where the refinement's
    last Newton evaluation (``fixed``: residual, DP, EV of a period-1 gait at u) already meets the solver's
    tolerance, the gait that find_gait would return from there (Newton stops at once; Solver.finish)."""
    n, d = fam.n, fam.d
    s = fam.solver_of(float(u[-1]))
    P, C = s.eng.params, s.eng.controller
    mult = PO.sorted_eigvals(A)
    w, V = np.linalg.eig(A)
    target = {"fold": 1.0, "flip": -1.0}.get(kind)
    i = int(np.argmin(np.abs(w - target))) if target is not None else int(np.argmin(np.abs(np.abs(w) - 1.0)
                                                                                      + (np.abs(w.imag) < 1e-9)))
    if fixed is not None and n == 1 and fixed[0] < s.tol:
        g = s.finish(u[:d], 0, "guess", fixed[1], fixed[2])
    else:
        g = find_gait(P, C, s.full(u[:d]), period=n, **find_kw)
    return Event(kind, float(u[-1]), fam.name, n, g, mult, np.real_if_close(V[:, i]), complex(w[i]), float(acc),
                 bool(turns), P, C)


def _start(u, t, ds, prev):
    """Newton's first iterate for the step u + ds t: the quadratic through the last two points with the tangent t
    at u, moved back onto the corrector's plane t . (v - u - ds t) = 0 (the branch point it finds is the same)."""
    if prev is None:
        return None
    sigma = float(np.linalg.norm(u - prev))
    if sigma == 0.0:
        return None
    q = u + ds * t + ds * ds * (prev - u + sigma * t) / (sigma * sigma)
    return q - t * (t @ (q - u - ds * t))


def _follow(fam, u, t, col, A, psi, lo, hi, h, ds, ds_min, ds_max, max_points, stop_k):
    """(us, As, ts, psis, ended): the branch followed from u (tangent t, parameter column col of dF/du, D(P^n) A,
    test functions psi) by pseudo-arclength (bifurcations)."""
    us, As, ts, psis = [u], [A], [t], [psi]
    ended = "max_points"
    while len(us) < max_points:
        if ds < ds_min:
            ended = "stopped"
            break
        got = correct(fam, u + ds * t, t, start=_start(u, t, ds, us[-2] if len(us) > 1 else None), col=col)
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
                ts.append(tangent(last[1], t))
                psis.append(tests_of(np.linalg.eigvals(last[2])))
            break
        t_new = tangent(J, t)
        if abs(u_new[-1] - u[-1]) > 1.5 * h or t_new @ t < 0.9:
            ds *= 0.5
            continue
        u, t = u_new, t_new
        col = J[:, -1].copy()
        us.append(u)
        As.append(A)
        ts.append(t)
        psis.append(tests_of(np.linalg.eigvals(A)))
        ds = min(ds * 1.3, ds_max, h / max(abs(t[-1]), 1e-12))
        if stop_k is not None and psis[-2][stop_k] * psis[-1][stop_k] < 0:
            ended = "until"
            break
    return us, As, ts, psis, ended


def bifurcations(params, controller, name: str, values, *, period: int = 1, guess=None, max_points: int = 2000,
                 ds_max: float = 0.2, ds_min: float = 1e-7, until: str | None = None, **find_kw) -> BifurcationBranch:
    """Follow the period-``period`` gait branch in the field ``name`` over ``values`` and find its bifurcations.

    ``values``: parameter values in the field's unit (at least two, finite);
    the branch starts at values[0] (``guess``: a Gait, state or section
    point, else find_gait's search with the period) and is followed by
    pseudo-arclength towards values[-1], every point kept within
    [min(values), max(values)] and the parameter step at most the spacing of
    ``values``.  Each fold, flip and torus on the way is refined (flips and
    tori to PARAM_TOL in the parameter, folds until the point moves by less
    than REFINE_TOL; ``Event.accuracy`` reports the parameter's last move).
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
    t = tangent(r[1], np.concatenate([np.zeros(fam.d), [direction]]))
    ds = min(ds_max, h / max(abs(t[-1]), 1e-12))
    us, As, ts, psis, ended = _follow(fam, u, t, r[1][:, -1].copy(), r[2], tests_of(np.linalg.eigvals(r[2])), lo, hi, h, ds, ds_min,
                                      ds_max, max_points, stop_k)
    events = _events(fam, us, As, ts, psis, find_kw)
    reason = end_sentence(fam, ended, us[-1][-1], vals[-1])
    return BifurcationBranch(name, n, np.array([q[-1] for q in us]), np.array([q[:-1] for q in us]),
                             np.array([PO.sorted_eigvals(A) for A in As]), np.array(psis), tuple(events), ended,
                             reason, g0, model=slv0.model.name)


def _beside(us, ts, psi, k, which):
    """(theta, psi) of the branch points k - 1 and k + 2 where the branch runs on in theta as between k and k + 1."""
    out = []
    for j, i in ((k - 1, k), (k + 2, k + 1)):
        if 0 <= j < len(us) and ts[j][-1] * ts[i][-1] > 0 and (us[j][-1] - us[i][-1]) * (us[i][-1] - us[k][-1]
                                                                                        + us[i][-1] - us[k + 1][-1]) > 0:
            out.append((float(us[j][-1]), float(psi[j][which])))
    return out


def _events(fam, us, As, ts, psi, find_kw) -> list:
    """Every sign change of a test function between consecutive points, refined, in branch order: flips and tori
    in the parameter where the branch is a graph over it there, else (and folds) along the chord
    (analysis/bifurcation_refine.py)."""
    out = []
    for k in range(len(us) - 1):
        for which, kind in enumerate(KINDS):
            a, b = psi[k][which], psi[k + 1][which]
            if not (a * b < 0):
                continue
            got = None if kind == "fold" else RF.in_parameter(fam, us[k], us[k + 1], ts[k], ts[k + 1], a, b, which,
                                                              _beside(us, ts, psi, k, which))
            if got is None:
                got = RF.chord(fam, us[k], us[k + 1], a, b, which)
            if got is None:
                continue
            u, A, acc, fixed = got
            mult = np.linalg.eigvals(A)
            if kind == "torus" and not np.any((np.abs(mult.imag) > 1e-8) & (np.abs(np.abs(mult) - 1.0) < 1e-6)):
                continue  # a neutral saddle (two real multipliers with product 1), not a torus
            out.append(_event(fam, kind, u, A, acc, fixed, find_kw, ts[k][-1] * ts[k + 1][-1] < 0))
    return out
