"""How :func:`find_gait` looks for a gait when it is given no guess, for any model, and why it stops.

The routes, in this order; the first gait that converges ends the search (a
stable one at once, an unstable one from 1-2 once every start of 1-2 was
tried):

(``prefer="unstable"`` swaps the two: an unstable gait ends the search, a
stable one is the fallback.)

1. Newton from each of the model's guesses (``model.guesses``), fail-fast:
   the line search halves a step at most ``FAST_HALVINGS`` times;
2. walking ``settle_steps`` steps from each guess, then Newton (fail-fast)
   from where the walk ended (a stable gait attracts the walk, so this finds
   stable gaits the guesses miss);
3. (``search="full"``) continuation from each of the model's anchors
   (``model.anchors``: nearby walkers whose gaits routes 1-2 find, e.g. the
   same walker at R = 0.3 m, phi = 0.02 rad): the anchor's gait is followed
   along the straight line from the anchor's parameters (and virtual slope)
   to the target's, fail-fast Newton at each step from the secant
   predictor, the step halved where Newton fails (at most ``MAX_HALVINGS``
   times in a row, at most ``MAX_STEPS`` steps).  It reaches the target's
   gait on the anchor's family, or ends before the target where that family
   ends: the step map fails there (the controller's singular set, a fall, a
   scuff), a fold (a Floquet multiplier reaches +1), or a stall;
4. the patient pass: Newton with the caller's ``halvings`` from every guess
   and every walk's end -- only when routes 1-3 leave the question open.

The search stops after 3 without a gait, and says so in ``Gait.reason``,
when the routes' own evidence says there is none:

* every walk from the guesses failed within its first ``EARLY_STEPS`` steps
  (no guess lies in the basin of a gait, so nothing attracts), and
* (``search="full"``) every anchor's continuation ended before the target
  (the anchors' families do not reach it), or no anchor has a gait.

Otherwise (a walk went on for longer, or a continuation did not end in one of
those ways, or ``settle_steps=0``) route 4 runs, as patient as before.

``search="guesses"`` leaves out 3; ``search="walk"`` does only 2, with the
caller's halvings (the cheapest way to learn that a point has no stable gait:
a walk that falls fails at once; maps use it per point, since they continue
along their rows anyway).

A failure reports the closest miss (smallest residual) with the reason: the
routes tried and the evidence.  The result's ``found_by`` says which route
found it.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from semifoot_gen.errors import InputTypeError
from semifoot_gen.hybrid import layout as L
from semifoot_gen.hybrid import newton as NW

SEARCHES = ("full", "guesses", "walk")
PREFER = ("stable", "unstable")
FIRST_STEP = 0.25  # fraction of the anchor-to-target path of the first continuation step
MAX_HALVINGS = 6  # consecutive step halvings before a continuation gives up
STEP_ITER = 8  # Newton iterations allowed at each continuation step
MAX_STEPS = 40  # continuation steps (accepted or not) before giving up
END_RESOLUTION = 1.0 / 32  # a continuation that fails within this fraction of the path past its last gait ends there
FAST_HALVINGS = 2  # line-search halvings of the fail-fast Newton of routes 1-3
EARLY_STEPS = 5  # a walk that fails before this many steps "fails early"
FOLD_GAP = 0.1  # |multiplier - 1| below which a continuation that stops is at a fold
ANCHOR_CACHE = 32  # anchor gaits kept (an anchor serves many targets)

_anchor_gaits: dict = {}


def _better(a, b):
    """The closer miss of two failed searches."""
    return b if a is None or (b is not None and b.residual < a.residual) else a


@dataclasses.dataclass
class _Evidence:
    """What the routes saw: the walks' (status, steps), the continuations' ends, the closest miss."""

    walks: list = dataclasses.field(default_factory=list)  # (engine status, steps walked, section point)
    ends: list = dataclasses.field(default_factory=list)  # (continuation reached its end before the target, sentence)
    found: object = None  # the first gait of the other stability
    miss: object = None  # the closest failed Newton
    want_stable: bool = True  # the stability that ends the search (find_gait's prefer)

    def note(self, g) -> bool:
        """Record a Newton result; True if it is a gait of the wanted stability (the search ends)."""
        if g.converged and g.stable == self.want_stable:
            return True
        self.found = self.found or (g if g.converged else None)
        self.miss = _better(self.miss, None if g.converged else g)
        return False

    def walks_fail_early(self) -> bool:
        return bool(self.walks) and all(st != L.WALKED and k < EARLY_STEPS for st, k, _ in self.walks)

    def walk_sentence(self, model) -> str:
        if not self.walks:
            return ""
        names = sorted({model.status_name(st) for st, _, _ in self.walks if st != L.WALKED})
        ks = [k for _, k, _ in self.walks]
        if self.walks_fail_early():
            n = max(ks) + 1
            return (f"the walk from every one of the {len(self.walks)} guesses failed in its first "
                    f"{'step' if n == 1 else f'{n} steps'} ({', '.join(names)}): no guess lies in a gait's basin")
        n_ok = sum(st == L.WALKED for st, _, _ in self.walks)
        return f"of the walks from the {len(self.walks)} guesses {n_ok} walked every step, the longest failing one {max(ks)} steps"


def _from_guesses(slv, settle_steps, newton_first=True, ev=None, halvings=None):
    """(gait, evidence): routes 1-2 with ``halvings`` (default FAST_HALVINGS); the gait is stable, else the first
    unstable one, else None."""
    ev = _Evidence() if ev is None else ev
    fast = slv.with_halvings(min(FAST_HALVINGS, slv.halvings) if halvings is None else halvings)
    starts = slv.model.guesses(slv.eng.params, slv.eng.controller)
    for i, x0 in enumerate(starts if newton_first else ()):
        g = fast.solve(x0, f"newton from guess {i}")
        if ev.note(g):
            return g, ev
    if settle_steps:
        for i, x0 in enumerate(starts):
            x, st, k = slv.walk_from(x0, settle_steps)
            ev.walks.append((st, k, x))
            if k < 1:
                continue
            g = fast.solve(x, f"newton after walking {settle_steps} steps from guess {i}")
            if ev.note(g):
                return g, ev
    return ev.found, ev


def _patient(slv, settle_steps, ev):
    """Route 4: Newton with the caller's halvings from every guess and every walk's end."""
    starts = slv.model.guesses(slv.eng.params, slv.eng.controller)
    cands = [(x0, f"newton from guess {i}") for i, x0 in enumerate(starts)]
    cands += [(x, f"newton after walking {settle_steps} steps from guess {i}")
              for i, (st, k, x) in enumerate(ev.walks) if k >= 1]
    for x0, how in cands:
        g = slv.solve(x0, how + " (patient)")
        if ev.note(g):
            return g
    return ev.found


def blend(a, b, s):
    """The dataclass a + s (b - a), field by field (numeric fields; the others must agree)."""
    if type(a) is not type(b):
        raise InputTypeError("blend needs two objects of one class")
    vals = {}
    for f in dataclasses.fields(a):
        va, vb = getattr(a, f.name), getattr(b, f.name)
        vals[f.name] = va + s * (vb - va) if va != vb else va
    return type(a)(**vals)


def _gap_to_one(DP) -> float:
    """min |lambda - 1| over the eigenvalues of DP (inf without an exact DP)."""
    if DP is None or DP.size == 0 or DP.shape[0] != DP.shape[1] or not np.all(np.isfinite(DP)):
        return math.inf
    return float(np.min(np.abs(np.linalg.eigvals(DP) - 1.0)))


def _continue(slv, anchor_gait, pa, ca, kw, make_solver, where="the anchor"):
    """Follow the anchor's gait to the target along the straight parameter path (route 3).

    Returns a Gait: converged (found_by "continuation"), or failed with status
    "continuation_ended" and a reason naming where and why the path ended
    (the step map fails there, a fold, a stall).  Intermediate points are
    fail-fast Newton solves only (no multipliers), started from the secant
    predictor through the last two points on the path.
    """
    target_p, target_c = slv.eng.params, slv.eng.controller
    opts = {k: v for k, v in kw.items() if k not in ("max_iter", "halvings")}
    s, ds = 0.0, FIRST_STEP
    s_fail = math.inf  # the smallest s where Newton failed: the family ends in (s, s_fail) unless a later step passes it
    a_slv = make_solver(pa, ca, **opts)
    x = a_slv.section(anchor_gait.state)
    gap = _gap_to_one(anchor_gait.jacobian)
    prev = None  # (s, x) of the point before
    halvings, fail = 0, None
    for _ in range(MAX_STEPS):
        if s >= 1.0 or halvings > MAX_HALVINGS or s_fail - s <= END_RESOLUTION:
            break
        s_try = min(1.0, s + ds, 0.5 * (s + s_fail))
        step = make_solver(blend(pa, target_p, s_try), blend(ca, target_c, s_try), max_iter=STEP_ITER,
                           halvings=min(FAST_HALVINGS, slv.halvings), **opts)
        x0 = x if prev is None else x + (x - prev[1]) * (s_try - s) / (s - prev[0])
        out = step.newton_outcome(x0)
        if out[0] != NW.CONVERGED and prev is not None:
            out = step.newton_outcome(x)
        if out[0] == NW.CONVERGED:
            prev, s, x, halvings = (s, x), s_try, out[2], 0
            gap = _gap_to_one(out[4])
            ds = min(2.0 * ds, 1.0)
        else:
            fail, s_fail = out, min(s_fail, s_try)
            halvings += 1
            ds = 0.5 * (s_try - s)
    if s >= 1.0:
        return slv.solve(x, "continuation")
    here = _describe(blend(pa, target_p, s), blend(ca, target_c, s), (target_p, target_c)) or "the anchor"
    at = f"{100 * s:.0f} % of the way from {where}, at {here}" + (
        f" (none at {100 * s_fail:.0f} %)" if s_fail < 1.0 else "")
    outcome, wst = (fail[0], fail[1]) if fail is not None else (NW.MAX_ITER, L.WALKED)
    if wst != L.WALKED:
        name = slv.model.status_name(wst)
        why = (f"the step map fails just beyond it ({name}"
               + (": the controller's singular set" if name == "singular" else "") + ")")
    elif gap < FOLD_GAP:
        why = f"a fold (a Floquet multiplier within {gap:.2g} of +1)"
    else:
        why = f"a stall (Newton {NW.NEWTON_NAMES[outcome]} beyond it; nearest multiplier {gap:.2g} from +1)"
    g = slv.failed("continuation_ended", f"continuation ended {at}: {why}")
    return g


def _anchor_gait(pa, ca, settle_steps, kw, make_solver):
    """The anchor's gait by routes 1-2 (cached: an anchor serves many targets), or None."""
    key = (repr(pa), repr(ca), settle_steps, repr(sorted((k, v) for k, v in kw.items() if k not in ("deadline", "stop"))))
    if key in _anchor_gaits:
        return _anchor_gaits[key]
    a_slv = make_solver(pa, ca, **kw)
    ga, _ = _from_guesses(a_slv, settle_steps)
    if len(_anchor_gaits) >= ANCHOR_CACHE:
        _anchor_gaits.pop(next(iter(_anchor_gaits)))
    _anchor_gaits[key] = ga
    return ga


def default_search(slv, settle_steps, search, kw, make_solver, want_stable=True):
    """The search of the module docstring; make_solver(params, controller, **kw) binds a solver."""
    model = slv.model
    if not model.guesses(slv.eng.params, slv.eng.controller):
        return slv.failed("no_guess", "the model has no guesses")
    if search == "walk":
        g, ev = _from_guesses(slv, settle_steps, newton_first=False, halvings=slv.halvings,
                              ev=_Evidence(want_stable=want_stable))
        return g if g is not None else _failure(slv, ev, "walking from every default guess", [])
    g, ev = _from_guesses(slv, settle_steps, ev=_Evidence(want_stable=want_stable))
    if g is not None:
        return g
    tried = ["Newton from every default guess"] + ([f"walking {settle_steps} steps from each"] if settle_steps else [])
    conclusive = ev.walks_fail_early()
    if search == "full":
        target = (slv.eng.params, slv.eng.controller)
        ended, n_anchor = [], 0
        for pa, ca in model.anchors(*target):
            if (pa, ca) == target or type(ca) is not type(target[1]):
                continue
            where = _describe(pa, ca, target) or "the anchor"
            ga = _anchor_gait(pa, ca, settle_steps, kw, make_solver)
            if ga is None:
                ended.append(f"the anchor {where} has no gait from its guesses")
                continue
            n_anchor += 1
            g = _continue(slv, ga, pa, ca, kw, make_solver, where)
            if g.converged:
                return dataclasses.replace(g, found_by=f"continuation from {where}")
            ended.append(g.reason)
            if g.status != "continuation_ended":
                conclusive = False  # it reached the target, but Newton failed there
        ev.ends = ended
        tried.append("continuation from the model's anchors")
    if not conclusive:
        tried.append("the patient Newton pass (the caller's halvings) from every start")
        g = _patient(slv, settle_steps, ev)
        if g is not None:
            return g
    return _failure(slv, ev, ", ".join(tried), ev.ends, conclusive)


def _failure(slv, ev, tried, ends, conclusive=False):
    """The closest miss with the reason: what was tried and the evidence that there is no gait."""
    best = ev.miss if ev.miss is not None else slv.failed("no_gait", "no start walked a step")
    evidence = [s for s in [ev.walk_sentence(slv.model)] + list(ends) if s]
    lead = "no gait: " if conclusive else ""
    why = f"{lead}{'; '.join(evidence)}" if evidence else ""
    closest = f"closest miss: {best.reason}"
    return dataclasses.replace(best, reason=f"{why + '. ' if why else ''}Tried {tried}; {closest}")


def _describe(pa, ca, target) -> str:
    diff = [f"{f.name}={getattr(pa, f.name):g}" for f in dataclasses.fields(pa)
            if getattr(pa, f.name) != getattr(target[0], f.name)]
    if ca != target[1]:
        diff.append(ca.describe())
    return ", ".join(diff)
