"""How :func:`find_gait` looks for a gait when it is given no guess, for any model.

In this order, returning the first gait that converges:

1. Newton from each of the model's guesses (``model.guesses``);
2. walking ``settle_steps`` steps from each guess first, then Newton (a
   stable gait attracts the walk, so this finds stable gaits the guesses
   miss);
3. (``search="full"``) continuation from each of the model's anchors
   (``model.anchors``: nearby walkers whose gaits steps 1-2 find, e.g. the
   same walker at R = 0.3 m, phi = 0.02 rad): the anchor's gait is followed
   along the straight line from the anchor's parameters (and virtual slope)
   to the target's, with the step halved where Newton fails (at most
   ``MAX_HALVINGS`` times in a row).  This reaches gaits, stable or not, on
   the same family as the anchor's.

A failure reports the closest miss (smallest residual) and says that every
route was tried.
"""

from __future__ import annotations

import dataclasses
import math

SEARCHES = ("full", "guesses")
FIRST_STEP = 0.25  # fraction of the anchor-to-target path of the first continuation step
MAX_HALVINGS = 6


def _from_guesses(slv, settle_steps):
    best = None
    model = slv.model
    starts = model.guesses(slv.eng.params, slv.eng.controller)
    for i, x0 in enumerate(starts):
        g = slv.solve(x0, f"newton from guess {i}")
        if g.converged:
            return g, best
        best = g if best is None or g.residual < best.residual else best
    if settle_steps:
        for i, x0 in enumerate(starts):
            g = slv.solve(slv.settle(x0, settle_steps), f"newton after walking {settle_steps} steps from guess {i}")
            if g.converged:
                return g, best
            best = g if best is None or g.residual < best.residual else best
    return None, best


def blend(a, b, s):
    """The dataclass a + s (b - a), field by field (numeric fields; the others must agree)."""
    if type(a) is not type(b):
        raise TypeError("blend needs two objects of one class")
    vals = {}
    for f in dataclasses.fields(a):
        va, vb = getattr(a, f.name), getattr(b, f.name)
        vals[f.name] = va + s * (vb - va) if va != vb else va
    return type(a)(**vals)


def _continue(slv, anchor_gait, pa, ca, kw):
    """Follow the anchor's gait to the target along the straight parameter path; None if it breaks off."""
    from semifoot_gen.analysis.gait import find_gait

    target_p, target_c = slv.eng.params, slv.eng.controller
    s, ds, g = 0.0, FIRST_STEP, anchor_gait
    halvings = 0
    while s < 1.0:
        s_try = min(1.0, s + ds)
        p = blend(pa, target_p, s_try)
        c = blend(ca, target_c, s_try)
        opts = {k: v for k, v in kw.items() if k != "model_options"}
        g_try = find_gait(p, c, guess=g, **opts, **(kw["model_options"] or {}))
        if g_try.converged:
            s, g, halvings = s_try, g_try, 0
            ds = min(2.0 * ds, 1.0)
        else:
            halvings += 1
            if halvings > MAX_HALVINGS:
                return None
            ds *= 0.5
    return g


def default_search(slv, settle_steps, search, kw):
    from semifoot_gen.analysis.gait import find_gait

    g, best = _from_guesses(slv, settle_steps)
    if g is not None:
        return g
    tried = "every default guess"
    if search == "full":
        target = (slv.eng.params, slv.eng.controller)
        for pa, ca in slv.model.anchors(*target):
            if (pa, ca) == target or type(ca) is not type(target[1]):
                continue
            opts = {k: v for k, v in kw.items() if k != "model_options"}
            ga = find_gait(pa, ca, **opts, search="guesses", **(kw["model_options"] or {}))
            if not ga.converged:
                continue
            g = _continue(slv, ga, pa, ca, kw)
            if g is not None:
                return dataclasses.replace(g, found_by=f"continuation from {_describe(pa, ca, target)}")
        tried += " and continuation from the model's anchors"
    if best is None:
        return best
    return dataclasses.replace(best, reason=best.reason + f" ({tried})")


def _describe(pa, ca, target) -> str:
    diff = [f"{f.name}={getattr(pa, f.name):g}" for f in dataclasses.fields(pa)
            if getattr(pa, f.name) != getattr(target[0], f.name)]
    if ca != target[1]:
        diff.append(ca.describe())
    return ", ".join(diff) or "the anchor"
