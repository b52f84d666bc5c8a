"""The records of :func:`bifurcations`: a followed period-n branch and its events, and its input checks."""

from __future__ import annotations

import dataclasses
from numbers import Integral, Real

import numpy as np

from semifoot_gen.analysis.parameters import set_parameter
from semifoot_gen.errors import InputError


@dataclasses.dataclass(frozen=True)
class Event:
    """One bifurcation on a branch.

    kind         "fold" (a multiplier of P^n through +1), "flip" (through -1), "torus" (a complex pair through |mu| = 1)
    value        the parameter there (refined; the field's unit)
    parameter    the field's name
    period       n of the branch's P^n
    gait         the period-n gait at ``value`` (find_gait from the refined point)
    multipliers  the multipliers of D(P^n) at the refined point (by decreasing modulus)
    eigenvector  the critical multiplier's eigenvector (section coordinates; the branch-switching direction of a flip)
    critical     the critical multiplier itself (-1, +1 or e^{+-i omega} to the refinement's accuracy)
    accuracy     the parameter's last move in the refinement (its error bound in practice)
    turns        the branch turns back in the parameter there (a fold proper, not a branch point)
    params, controller  the parameters and controller at ``value``
    """

    kind: str
    value: float
    parameter: str
    period: int
    gait: object
    multipliers: np.ndarray
    eigenvector: np.ndarray
    critical: complex
    accuracy: float
    turns: bool = False
    params: object = None
    controller: object = None

    def as_dict(self) -> dict:
        return dict(kind=self.kind, value=self.value, parameter=self.parameter, period=self.period,
                    multipliers=[[float(m.real), float(m.imag)] for m in self.multipliers],
                    critical=[float(self.critical.real), float(self.critical.imag)], accuracy=self.accuracy,
                    turns=self.turns, state=[float(v) for v in self.gait.state] if self.gait.converged else None,
                    gait_status=self.gait.status)


@dataclasses.dataclass(frozen=True)
class BifurcationBranch:
    """A period-n branch followed in one parameter, its test functions and events.

    values       (N,) the parameter at each branch point (need not be monotone past a fold)
    points       (N, d) the section points of the orbit's first state
    multipliers  (N, d) complex multipliers of D(P^n) (by decreasing modulus)
    tests        (N, 3) the test functions psi_fold, psi_flip, psi_torus (analysis/bifurcation.py)
    events       the refined Events, in branch order
    ended        "end" (reached the far end of the values), "stopped" (the branch cannot be continued:
                 end_reason says why), "until" (the first event of the kind asked for) or "max_points"
    end_reason   a sentence: where the branch ended and why
    start        the period-n Gait the branch started from
    """

    parameter: str
    period: int
    values: np.ndarray
    points: np.ndarray
    multipliers: np.ndarray
    tests: np.ndarray
    events: tuple
    ended: str
    end_reason: str
    start: object
    model: str = ""

    @property
    def stable(self) -> np.ndarray:
        return np.max(np.abs(self.multipliers), axis=1) < 1.0

    @property
    def end_value(self) -> float:
        return float(self.values[-1])

    def of_kind(self, kind: str) -> tuple:
        return tuple(e for e in self.events if e.kind == kind)

    def as_dict(self) -> dict:
        return dict(parameter=self.parameter, period=self.period, model=self.model, values=self.values.tolist(),
                    points=self.points.tolist(), max_multiplier=np.max(np.abs(self.multipliers), axis=1).tolist(),
                    multipliers_re=self.multipliers.real.tolist(), multipliers_im=self.multipliers.imag.tolist(),
                    tests=self.tests.tolist(), stable=self.stable.tolist(), events=[e.as_dict() for e in self.events],
                    ended=self.ended, end_reason=self.end_reason, end_value=self.end_value)


def branch_problems(params, controller, name, values, max_points, ds_max, ds_min) -> np.ndarray:
    """The values as a float array, or one InputError listing every problem with the arguments."""
    out = []
    if not isinstance(name, str):
        out.append(f"the parameter must be a field name (str); got {name!r}")
    else:
        try:
            now = {**params.as_dict(), **{f.name: getattr(controller, f.name) for f in dataclasses.fields(controller)}}
            set_parameter(params, controller, name, now.get(name, 0.0))
        except InputError as exc:
            out.append(str(exc))
    vals = None
    try:
        vals = np.asarray(values, dtype=float).ravel()
        if vals.size < 2:
            out.append(f"values must hold at least two parameter values; got {vals.size}")
        elif not np.all(np.isfinite(vals)):
            out.append(f"values must be finite; got {vals[~np.isfinite(vals)][:3].tolist()}")
        elif vals[0] == vals[-1]:
            out.append("values must not start and end at the same parameter value")
    except (TypeError, ValueError):
        out.append(f"values={values!r} must be a sequence of numbers")
    if not isinstance(max_points, Integral) or isinstance(max_points, bool) or not 2 <= max_points <= 1_000_000:
        out.append(f"max_points={max_points!r} must be an integer in [2, 1000000]")
    if not all(isinstance(v, Real) and np.isfinite(v) for v in (ds_max, ds_min)) or not 0 < ds_min < ds_max:
        out.append(f"need finite 0 < ds_min < ds_max; got ds_min={ds_min!r}, ds_max={ds_max!r}")
    if out:
        raise InputError("invalid bifurcations arguments: " + "; ".join(out))
    return vals


_WHY = {"invalid": "the parameters leave the model's valid range",
        "corrector": "the corrector did not converge (the branch turns too sharply, or an event changes its kind)"}


def end_sentence(fam, ended, last, target) -> str:
    """Where the branch ended and why, in words."""
    at = f"{fam.name}={last:.12g}"
    if ended == "end" and abs(last - target) <= 1e-12 * max(1.0, abs(target)):
        return f"reached the end of the values at {at}"
    if ended == "end":
        return f"the branch turned back and left the range of the values at {at}"
    if ended == "until":
        return f"stopped at the first event asked for, at {at}"
    if ended == "max_points":
        return f"stopped after max_points points at {at}"
    st = fam.last_status
    why = _WHY.get(st) if isinstance(st, str) else fam.slv.model.status_name(st)
    return f"the period-{fam.n} branch cannot be continued past {at}: {why}"
