"""The default search before the fail-fast rule (commit 524f3bb), kept for bench/bench_search.py's baseline.

A verbatim copy of analysis/search.py's routes at that commit (Newton from the
guesses with the caller's halvings, walks, continuation from the anchors
with 12 Newton iterations per step); it runs on today's Solver.
"""

from __future__ import annotations

import dataclasses

from semifoot_gen.errors import InputTypeError

SEARCHES = ("full", "guesses", "walk")
FIRST_STEP = 0.25  # fraction of the anchor-to-target path of the first continuation step
MAX_HALVINGS = 6  # consecutive step halvings before a continuation gives up
STEP_ITER = 12  # Newton iterations allowed at each continuation step
MAX_STEPS = 40  # continuation steps (accepted or not) before giving up


def _better(a, b):
    """The closer miss of two failed searches."""
    return b if a is None or (b is not None and b.residual < a.residual) else a


def _from_guesses(slv, settle_steps, newton_first=True):
    """(gait, closest miss): a stable gait if steps 1-2 find one, else the first unstable one, else None."""
    starts = slv.model.guesses(slv.eng.params, slv.eng.controller)
    found, miss = None, None
    for i, x0 in enumerate(starts if newton_first else ()):
        g = slv.solve(x0, f"newton from guess {i}")
        if g.converged and g.stable:
            return g, None
        found = found or (g if g.converged else None)
        miss = _better(miss, None if g.converged else g)
    if settle_steps:
        for i, x0 in enumerate(starts):
            g = slv.solve(slv.settle(x0, settle_steps), f"newton after walking {settle_steps} steps from guess {i}")
            if g.converged and g.stable:
                return g, None
            found = found or (g if g.converged else None)
            miss = _better(miss, None if g.converged else g)
    return found, miss


def blend(a, b, s):
    """The dataclass a + s (b - a), field by field (numeric fields; the others must agree)."""
    if type(a) is not type(b):
        raise InputTypeError("blend needs two objects of one class")
    vals = {}
    for f in dataclasses.fields(a):
        va, vb = getattr(a, f.name), getattr(b, f.name)
        vals[f.name] = va + s * (vb - va) if va != vb else va
    return type(a)(**vals)


def _continue(slv, anchor_gait, pa, ca, kw, make_solver):
    """Follow the anchor's gait to the target along the straight parameter path; None if it breaks off.

    Intermediate points are Newton solves only (no multipliers), started from
    the secant predictor through the last two points on the path.
    """
    target_p, target_c = slv.eng.params, slv.eng.controller
    opts = {k: v for k, v in kw.items() if k != "max_iter"}
    s, ds = 0.0, FIRST_STEP
    a_slv = make_solver(pa, ca, **opts)
    x = a_slv.section(anchor_gait.state)
    prev = None  # (s, x) of the point before
    halvings = 0
    for _ in range(MAX_STEPS):
        if s >= 1.0:
            break
        s_try = min(1.0, s + ds)
        step = make_solver(blend(pa, target_p, s_try), blend(ca, target_c, s_try), max_iter=STEP_ITER, **opts)
        x0 = x if prev is None else x + (x - prev[1]) * (s_try - s) / (s - prev[0])
        ok, x_new = step.newton_only(x0)
        if not ok and prev is not None:
            ok, x_new = step.newton_only(x)
        if ok:
            prev, s, x, halvings = (s, x), s_try, x_new, 0
            ds = min(2.0 * ds, 1.0)
        else:
            halvings += 1
            if halvings > MAX_HALVINGS:
                return None
            ds *= 0.5
    if s < 1.0:
        return None
    return slv.solve(x, "continuation")


def default_search(slv, settle_steps, search, kw, make_solver):
    """The search of the module docstring; make_solver(params, controller, **kw) binds a solver."""
    g, best = _from_guesses(slv, settle_steps, newton_first=search != "walk")
    if g is not None:
        return g
    tried = "every default guess"
    if search == "full":
        target = (slv.eng.params, slv.eng.controller)
        for pa, ca in slv.model.anchors(*target):
            if (pa, ca) == target or type(ca) is not type(target[1]):
                continue
            ga, _ = _from_guesses(make_solver(pa, ca, **kw), settle_steps)
            if ga is None:
                continue
            g = _continue(slv, ga, pa, ca, kw, make_solver)
            if g is not None and g.converged:
                return dataclasses.replace(g, found_by=f"continuation from {_describe(pa, ca, target)}")
        tried += " and continuation from the model's anchors"
    if best is None:
        return slv.failed("no_guess", "the model has no guesses")
    return dataclasses.replace(best, reason=best.reason + f" ({tried})")


def _describe(pa, ca, target) -> str:
    diff = [f"{f.name}={getattr(pa, f.name):g}" for f in dataclasses.fields(pa)
            if getattr(pa, f.name) != getattr(target[0], f.name)]
    if ca != target[1]:
        diff.append(ca.describe())
    return ", ".join(diff) or "the anchor"
