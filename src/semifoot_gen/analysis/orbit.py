"""Walking the step map along a line of parameter values: the attractor at each value (the orbit diagram's rows).

At each value the walker takes ``transient`` steps, which are discarded,
then ``keep`` steps, whose post-impact states, step periods and exact step
Jacobians DP(x_k) (hybrid/variational.py; finite differences for a model
without exact derivatives) are kept.  Where it starts (:func:`walk_line`):

* the first value: ``start`` if given, else the chunk start of
  analysis/orbit_start.py (the period-1 gait there when it is stable, else
  the end of a ramp in from the nearest preceding value of the axis where
  it is, else the period-1 gait kicked as below);
* every later value: the last section point of the previous value
  (continuation of the attractor) -- or, when the previous value failed,
  of the last value that walked;
* when that walk fails (a fall, a scuff, the controller's singular set ...)
  and it did not start from a fresh gait: once more from the period-1 gait
  at this value (Newton from the continuation state, else find_gait's
  search).

A period-1 gait that is unstable is displaced by ``kick`` along its
leading eigenvector (the real part, max-norm ``kick`` in section units:
rad, rad/s) before walking, so that the walk leaves it within a few steps
instead of after log(1/tol) / log|mu| steps of numerical noise.  A value
that fails on every start is recorded with the reason and the number of
steps walked; it never stops the line.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from semifoot_gen.analysis.gait import section_point
from semifoot_gen.analysis.lyapunov import distinct_points, lyapunov_spectrum
from semifoot_gen.analysis.orbit_start import chunk_start, fresh_start, walk_solver
from semifoot_gen.errors import ParameterError
from semifoot_gen.hybrid import layout as L
from semifoot_gen.hybrid import newton as NW
from semifoot_gen.hybrid.orbit_walk import walk_kept

@dataclasses.dataclass
class ValueOrbit:
    """What the walker did at one parameter value.

    status      "walked" or why not (the model's status: "fell", "no_heel_strike", ...; "no start: ...")
    start       where the walk that is recorded started: "given", "gait", "gait, kicked", "ramp from VALUE",
                "gait, kicked, ramp fell", "previous", "last walked"
    steps       steps walked at this value (transient + keep when it walked)
    start_state full state the recorded walk started from (NaN if none)
    states      (keep, n_state) post-impact full state at the start of each kept step
    periods     (keep,) duration of each kept step [s]
    jacobians   (keep, d, d) DP at each kept step's section point
    final       section point after the last kept step (the next value's start), None if it failed
    """

    status: str
    start: str
    steps: int
    start_state: np.ndarray
    states: np.ndarray
    periods: np.ndarray
    jacobians: np.ndarray
    final: np.ndarray | None

    @property
    def ok(self) -> bool:
        return self.status == "walked"

    def lyapunov(self) -> np.ndarray:
        """The spectrum [1/step] along the kept steps, the first quarter of them aligning the QR basis."""
        return lyapunov_spectrum(self.jacobians, align=self.jacobians.shape[0] // 4)

    def distinct(self, section_of, tol: float) -> int:
        """Distinct kept points (section coordinates, ``section_of`` full state -> section point) within ``tol``."""
        if not self.ok:
            return 0
        return distinct_points([section_of(y) for y in self.states], tol)


def _failed(model, status, start, steps, keep, x0=None, slv=None) -> ValueOrbit:
    n, d = model.n_state, model.n_section
    y0 = slv.full(x0) if x0 is not None and slv is not None else np.full(n, np.nan)
    return ValueOrbit(status, start, int(steps), y0, np.full((keep, n), np.nan), np.full(keep, np.nan),
                      np.full((keep, d, d), np.nan), None)


def walk_value(slv, x0, transient: int, keep: int, start: str) -> ValueOrbit:
    """``transient`` steps from the section point x0 (discarded), then ``keep`` kept steps (states, periods, DP).

    With exact derivatives the kept steps are one compiled call (hybrid/orbit_walk.py); otherwise one
    step and one finite-difference Jacobian at a time.
    """
    m = slv.model
    x = np.asarray(x0, float)
    if transient > 0:
        x, st, k = slv.walk_from(x, transient)
        if st != L.WALKED:
            return _failed(m, m.status_name(st), start, k, keep, x0, slv)
    if slv.scheme == NW.EXACT:
        e = slv.eng
        st, k, states, periods, jacs, xn = walk_kept(*m.funcs, *e.jac_funcs, np.ascontiguousarray(x, float), e.p,
                                                     e.c, e.opts, m.n_state, m.n_aux, int(keep))
    else:
        st, k, states, periods, jacs, xn = _walk_kept_fd(slv, x, keep)
    if st != L.WALKED:
        return _failed(m, m.status_name(st), start, transient + int(k), keep, x0, slv)
    return ValueOrbit("walked", start, transient + keep, slv.full(np.asarray(x0, float)), states, periods, jacs, xn)


def _walk_kept_fd(slv, x, keep: int):
    """walk_kept's (status, steps walked, Y, T, DP, x) one step at a time, DP by central differences."""
    m = slv.model
    n, d = m.n_state, m.n_section
    states, periods, jacs = np.empty((keep, n)), np.empty(keep), np.empty((keep, d, d))
    for i in range(keep):
        st, xn, DP, EV, _ = slv.step(x, 0)
        if st == L.WALKED:
            st, DP = slv.jacobian(x)
        if st != L.WALKED:
            return st, i, states, periods, jacs, x
        states[i] = slv.full(x)
        periods[i] = EV[EV.shape[0] - 1, L.EV_T]
        jacs[i] = DP
        x = xn
    return L.WALKED, keep, states, periods, jacs, x


def walk_line(model, point, values, transient: int, keep: int, find_kw: dict, start=None, kick: float = 1e-4,
              before=()):
    """[ValueOrbit per value] along ``values`` in order; ``point(v)`` -> (params, controller) at value v.

    ``start``: a section point for the first value (None: analysis/orbit_start.py's chunk start, with
    ``before`` the axis values that precede values[0] in the walk order).  The start rule of the module
    docstring; no exception for a value's failure.
    """
    out, prev, good = [], None, None
    for i, v in enumerate(values):
        try:
            p, c = point(v)
            slv = walk_solver(p, c, find_kw)
        except ParameterError as exc:
            out.append(_failed(model, f"invalid: {' '.join(str(exc).split())}", "", 0, keep))
            prev = None
            continue
        try:
            first = (point, before, v) if i == 0 else None
            res = _walk_one(slv, p, c, find_kw, first, start, prev, good, transient, keep, kick)
        except Exception as exc:  # noqa: BLE001  (a value's failure is data)
            res = _failed(model, f"error: {type(exc).__name__}: {' '.join(str(exc).split())}", "", 0, keep)
        out.append(res)
        prev = res.final
        good = res.final if res.ok else good
    return out


def _walk_one(slv, p, c, find_kw, first, start, prev, good, transient, keep, kick) -> ValueOrbit:
    if first is not None and start is not None:
        x0, label = section_point(slv, start, "start"), "given"
    elif first is not None:
        x0, label = chunk_start(*first, p, c, slv, find_kw, transient, kick)
        if x0 is None:
            return _failed(slv.model, label, "", 0, keep)
    elif prev is not None:
        x0, label = prev, "previous"
    elif good is not None:
        x0, label = good, "last walked"
    else:
        x0, label = fresh_start(p, c, find_kw, slv, None, kick)
        if x0 is None:
            return _failed(slv.model, label, "", 0, keep)
    res = walk_value(slv, x0, transient, keep, label)
    if res.ok or label.startswith("gait"):
        return res
    x1, label1 = fresh_start(p, c, find_kw, slv, x0, kick)
    if x1 is None:
        return res
    res1 = walk_value(slv, x1, transient, keep, label1)
    return res1 if res1.ok or res1.steps >= res.steps else res
