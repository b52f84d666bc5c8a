"""Where a walk along a line of parameter values starts: the period-1 gait, kicked off it, or a ramp in.

An orbit diagram is computed in chunks, contiguous runs of the axis that
are walked independently (in parallel, resumably).  Inside a chunk each
value continues from the previous one (analysis/orbit.py); this module
decides where a chunk's FIRST value v0 starts, so that it starts on the
attractor a slow sweep from the axis's first value would be on:

* the period-1 gait at v0 is stable: there ("gait");
* else, if values precede v0 on the axis: the ramp.  Its origin is the
  nearest preceding value u with a stable period-1 gait, found by
  stepping back 1, 2, 4, ... values from v0 (find_gait's search, which
  prefers a stable gait) and bisecting between the last unstable and the
  first stable one (Newton from the stable gait; the nearest when the
  stability changes once in between); without a stable one, the axis's
  first value (from its period-1 gait, kicked).  From the origin's gait the walker
  takes ``transient`` steps (at least one) at each of the values between u and v0 -- the
  axis values themselves when there are at most :data:`RAMP_VALUES` of
  them, else :data:`RAMP_VALUES` evenly spaced ones -- and v0 starts
  where the ramp ends ("ramp from u");
* the first value of the axis, or a ramp that fell (or a value with no
  period-1 gait, where nothing can be found): the period-1 gait displaced
  by ``kick`` along its leading eigenvector ("gait, kicked", "gait,
  kicked, ramp fell") -- or "no start: ..." when there is no gait at all.

The start of a value that begins a chunk depends on the axis and that
value only, not on the chunk size; it is not the state a single sweep has
there (a shorter history), so on a periodic attractor the kept points
agree with the sweep's up to the transient's convergence (and which point
of a cycle comes first), on a chaotic one only statistically, and where
attractors coexist the ramp may land on another one than the sweep.
"""

from __future__ import annotations

import numpy as np

from semifoot_gen.analysis.gait import check_find_options, find_gait
from semifoot_gen.errors import ParameterError
from semifoot_gen.hybrid import layout as L

WALK_ONLY = ("point_timeout", "search", "prefer", "settle_steps")  # find_gait options the walking solver does not take
RAMP_VALUES = 20  # intermediate parameter values of a ramp at most: 20 x transient steps, e.g. 2000 of a chunk's 15000


def walk_solver(params, controller, find_kw: dict):
    """The solver that walks: find_gait's integration options of ``find_kw``, no search or time limit."""
    return check_find_options(params, controller, **{k: v for k, v in find_kw.items() if k not in WALK_ONLY})


def period1_gait(params, controller, find_kw: dict, near=None):
    """The period-1 gait: Newton from the full state ``near`` if given, else (or if that fails) the search."""
    g = None
    if near is not None:
        g = find_gait(params, controller, guess=near, **{k: v for k, v in find_kw.items() if k != "search"})
    if g is None or not g.converged:
        g = find_gait(params, controller, **find_kw)
    return g


def kicked(slv, g, kick: float, label: str = "gait, kicked"):
    """(section point, label): the converged gait g, displaced by ``kick`` along its leading eigenvector if unstable."""
    x = slv.section(g.state)
    if g.max_multiplier <= 1.0 or kick == 0.0:
        return x, "gait"
    w, V = np.linalg.eig(g.jacobian)
    v = V[:, int(np.argmax(np.abs(w)))]
    v = v.real if np.max(np.abs(v.real)) > 1e-3 * np.max(np.abs(v)) else v.imag
    return x + kick * v / np.max(np.abs(v)), label


def fresh_start(params, controller, find_kw: dict, slv, near, kick: float):
    """(section point, label) of the period-1 gait (kicked when unstable), or (None, why there is none)."""
    g = period1_gait(params, controller, find_kw, None if near is None else slv.full(near))
    if not g.converged:
        return None, f"no start: no period-1 gait ({g.status})"
    return kicked(slv, g, kick)


def chunk_start(point, before, v0, p, c, slv, find_kw: dict, transient: int, kick: float):
    """(section point, label) for a chunk's first value v0 (params p, controller c, solver slv): the module's rule.

    ``point(v)`` -> (params, controller) at value v; ``before``: the axis values that precede v0 in the
    walk order (empty for the axis's first value).  (None, why) when there is no start.
    """
    g = period1_gait(p, c, find_kw)
    if g.converged and g.stable:
        return slv.section(g.state), "gait"
    before = np.asarray(before, float)
    if before.size > 0:
        j, gj = _origin(point, before, find_kw)
        if gj is not None:
            x = _ramp(point, before, float(v0), j, gj, find_kw, transient, kick)
            if x is not None:
                return x, f"ramp from {before[j]:.6g}"
    if not g.converged:
        return None, f"no start: no period-1 gait ({g.status})"
    return kicked(slv, g, kick, "gait, kicked, ramp fell" if before.size > 0 else "gait, kicked")


def _origin(point, before, find_kw: dict):
    """(index into ``before``, its converged period-1 gait): the nearest stable one, else index 0; (None, None).

    Steps back 1, 2, 4, ... values from the end of ``before`` with find_gait's search (which prefers a
    stable gait: continuation from the chunk's own, unstable gait may follow another branch), then
    bisects between the last unstable and the first stable value (Newton from the stable gait).
    """
    b, off = before.size, 1
    while True:
        i = max(b - off, 0)
        g = _gait_at(point, before[i], find_kw, None)
        if g.converged and g.stable:
            lo, g_lo, hi = i, g, min(b - off // 2, b)
            break
        if i == 0:
            return (0, g) if g.converged else (None, None)
        off *= 2
    while hi - lo > 1:
        mid = (lo + hi) // 2
        g = _gait_at(point, before[mid], find_kw, g_lo.state)
        if g.converged and g.stable:
            lo, g_lo = mid, g
        else:
            hi = mid
    return lo, g_lo


def _gait_at(point, v, find_kw: dict, near):
    """period1_gait at value v; an unconverged stand-in where v is not a valid parameter set."""
    try:
        return period1_gait(*point(v), find_kw, near)
    except ParameterError:
        return _NoGait()


class _NoGait:
    converged = stable = False


def _ramp(point, before, v0: float, j: int, gj, find_kw: dict, transient: int, kick: float):
    """The section point after ``transient`` steps (>= 1) at each ramp value from gj (the gait at before[j]).

    None if the ramp fell (or a ramp value is not a valid parameter set).
    """
    grid = before[j + 1:]
    values = grid if grid.size <= RAMP_VALUES else np.linspace(before[j], v0, RAMP_VALUES + 2)[1:-1]
    try:
        slv = walk_solver(*point(before[j]), find_kw)
        x, _ = kicked(slv, gj, kick)
        for v in values:
            slv = walk_solver(*point(v), find_kw)
            x, st, _ = slv.walk_from(x, max(transient, 1))
            if st != L.WALKED:
                return None
    except ParameterError:
        return None
    return x
