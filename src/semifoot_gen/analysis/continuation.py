"""Gait families of any registered model: natural-parameter continuation in one parameter.

The gait found at one value is the Newton guess at the next (moved along the
family's tangent when the gaits carry sensitivities, ``sensitivities=True``:
then :meth:`GaitFamily.derivative` gives d(quantity)/d(parameter) along the
family; analysis/arclength.py follows a family through its folds); after a failure
the next value restarts from the last converged gait and, failing that, from
find_gait's own search.  The family records each point's status, so a fold or
a fall ends nothing but that point; unstable gaits are recorded like stable
ones (``stable`` is a field, not a filter).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from semifoot_gen import _checks
from semifoot_gen.analysis.gait import Gait, check_find_options, failed_gait, find_gait
from semifoot_gen.analysis.parameters import set_parameter  # noqa: F401 (public here too)
from semifoot_gen.errors import InputError
from semifoot_gen.models.registry import model_of

GAIT_BYTES = 4096  # one Gait record (state, multipliers, sensitivities) per value [bytes]


@dataclasses.dataclass(frozen=True)
class GaitFamily:
    """Gaits along one parameter; arrays index the values (NaN where no gait)."""

    parameter: str
    values: np.ndarray
    gaits: tuple
    status: np.ndarray  # str per value

    def array(self, field: str) -> np.ndarray:
        return np.array([getattr(g, field) if g.converged else math.nan for g in self.gaits])

    @property
    def states(self) -> np.ndarray:
        n = max(len(g.state) for g in self.gaits)
        return np.array([g.state if g.converged else np.full(n, np.nan) for g in self.gaits])

    @property
    def converged(self) -> np.ndarray:
        return np.array([g.converged for g in self.gaits])

    @property
    def stable(self) -> np.ndarray:
        return np.array([g.stable for g in self.gaits])

    def derivative(self, quantity: str, parameter: str | None = None) -> np.ndarray:
        """d quantity/d parameter (default: the continuation parameter) at every value (NaN where unknown).

        quantity: a field of Sensitivities (period, step_length, speed, energy_loss,
        heel_strike_loss, max_multiplier) or "state" ((N, n_state) array); needs
        the family computed with ``sensitivities=True`` (or a list holding the parameter).
        """
        name = self.parameter if parameter is None else parameter
        rows = []
        for g in self.gaits:
            S = g.sensitivities
            if S is None or name not in S.parameters:
                rows.append(None)
                continue
            rows.append(S.of(name)[quantity])
        if all(r is None for r in rows):
            raise InputError(f"no sensitivities in {name!r}: compute the family with sensitivities=True")
        width = next(np.size(r) for r in rows if r is not None)
        out = np.array([np.full(width, np.nan) if r is None else np.atleast_1d(r) for r in rows], float)
        return out[:, 0] if quantity != "state" else out


def error_gait(model, exc) -> Gait:
    """The record of a point whose computation raised (kept, so a sweep carries on)."""
    return failed_gait(model, np.full(model.n_state, math.nan), f"error: {type(exc).__name__}", str(exc))


def continuation(params, controller, parameter: str, values, guess=None, progress: bool = False, **find_kw) -> GaitFamily:
    """Follow a gait family over ``values`` of ``parameter`` (any field of the parameters or the controller).

    ``guess`` starts the first point (a state or a Gait; default: find_gait's
    own search).  Options go to :func:`find_gait` and are checked once, before
    any work (InputError for an unknown or bad one); ``point_timeout`` [s]
    bounds each point (status "timeout").
    """
    from tqdm import tqdm

    model_of(params)
    set_parameter(params, controller, parameter, 0.0) if not isinstance(parameter, str) else None
    _checks.check_grid_memory(_checks.grid_points(values), GAIT_BYTES, f"continuation: the {parameter} values")
    vals = np.asarray(_checks.angles(values, str(parameter), -math.inf, math.inf), float)
    if vals.ndim != 1 or vals.size == 0:
        raise InputError(f"{parameter} values must be a non-empty 1-D array; got shape {vals.shape}")
    p0, c0 = set_parameter(params, controller, parameter, vals[0])
    check_find_options(p0, c0, **find_kw)
    model = model_of(params)
    gaits, status = [], []
    last = guess
    v_last = None
    for v in tqdm(vals, desc=f"continuation in {parameter}", unit="pt", disable=None if progress else True, leave=False):
        try:
            p, c = set_parameter(params, controller, parameter, v)
            g = find_gait(p, c, guess=_predict(last, parameter, v - v_last if v_last is not None else 0.0), **find_kw)
            if not g.converged and last is not None:
                g2 = find_gait(p, c, **find_kw)
                g = g2 if g2.converged else g
        except Exception as exc:  # noqa: BLE001  (a point's failure is data: e.g. a value outside the model's range)
            g = error_gait(model, exc)
        gaits.append(g)
        status.append(g.status)
        if g.converged:
            last, v_last = g, v
    return GaitFamily(parameter, vals, tuple(gaits), np.array(status))


def _predict(last, parameter, dv):
    """The next guess: the last gait moved along its tangent d state/d parameter when it has sensitivities."""
    if last is None or getattr(last, "sensitivities", None) is None or parameter not in last.sensitivities.parameters:
        return last
    return last.state + dv * last.sensitivities.of(parameter)["state"]
