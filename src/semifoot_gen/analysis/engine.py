"""One validated bundle of what the compiled engine needs: model, vectors and options.

Every analysis builds its engine inputs here, so every option is checked the
same way, before any work starts, and every problem is reported at once.
"""

from __future__ import annotations

import dataclasses
import math
from numbers import Integral, Real

import numpy as np

from semifoot_gen import _checks
from semifoot_gen.controllers import CONTROLLERS, controller_vector
from semifoot_gen.errors import InputError, InputTypeError, ParameterError
from semifoot_gen.hybrid import loop as LP
from semifoot_gen.hybrid import variational as V
from semifoot_gen.models.registry import model_of
from semifoot_gen.warm import ensure_compiled

MAX_STEPS_PER_PHASE = 200_000  # integrator steps in one phase before the run stops with "step_limit"
MAX_WALK_STEPS = 1_000_000


@dataclasses.dataclass(frozen=True)
class Engine:
    """The model, the parameters and the float vectors the compiled functions read."""

    model: object
    params: object
    controller: object
    impact_params: object
    p: np.ndarray  # engine vector (model.engine_vector)
    c: np.ndarray  # controller vector + model options (hybrid/layout.py)
    opts: np.ndarray  # [t_max, rtol, atol, h_max, max_steps]
    options: dict  # the model options, by name

    @property
    def funcs(self) -> tuple:
        f = self.model.funcs
        return f.rhs, f.guard, f.check, f.reset

    @property
    def jac_funcs(self) -> tuple:
        """The model's compiled state-only exact derivatives, or the engine's stand-ins for a model without them."""
        return self.model.jac_funcs if self.model.variational else V.NULLS

    @property
    def wide_jac_funcs(self) -> tuple:
        """The model's compiled derivatives with the parameter columns (compiled on first use), or the stand-ins."""
        return self.model.wide_jac_funcs if self.model.variational else V.NULLS

    def walk(self, y0, steps, record=False):
        """(status, steps walked, T, Y, MS, EV) of the compiled walk loop, without derivatives (hybrid/loop.py)."""
        n = self.model.n_state
        out = LP.walk(*self.funcs, V.NULL_FLOW_JAC, V.NULL_JUMP_JAC, y0, np.zeros((n, 0)), 0, self.p, self.c,
                      int(steps), self.opts, self.model.n_aux, bool(record))
        return out[:6]


def _is_real(v) -> bool:
    return isinstance(v, Real) and not isinstance(v, bool)


def option_problems(t_max, rtol, atol, h_max, min_alpha, max_steps) -> list[str]:
    problems = _checks.option_problems(positive=(("t_max", t_max), ("rtol", rtol), ("atol", atol), ("h_max", h_max)))
    if _is_real(rtol) and math.isfinite(rtol) and 0 < rtol < 1e-14:
        problems.append(f"rtol={rtol} is below 1e-14 (unreachable in float64)")
    if not (_is_real(min_alpha) and 0.0 <= min_alpha < 0.5 * math.pi):
        problems.append(f"min_alpha={min_alpha!r} must lie in [0, pi/2) rad")
    if not (isinstance(max_steps, Integral) and not isinstance(max_steps, bool) and max_steps >= 1):
        problems.append(f"max_steps={max_steps!r} must be an integer >= 1 (integrator steps per phase)")
    return problems


def prepare(params, controller, *, impact_params=None, t_max=10.0, rtol=1e-10, atol=1e-12, h_max=0.05,
            min_alpha=0.01, max_steps=MAX_STEPS_PER_PHASE, model_options=None) -> Engine:
    """Validate everything and build the engine inputs (InputError / ParameterError listing every problem)."""
    model = model_of(params)
    ip = params if impact_params is None else impact_params
    if type(ip) is not model.params_class:
        raise InputTypeError(f"impact_params must be {model.params_class.__name__} like params; got {type(ip).__name__}")
    if type(controller) in CONTROLLERS:
        model.check_controller(controller)
    problems = [] if model.walk_problems is None else model.walk_problems(params)
    if impact_params is not None and model.walk_problems is not None:
        problems += [f"impact_params: {q}" for q in model.walk_problems(ip)]
    if problems:
        raise ParameterError(f"cannot walk the {model.name} model: " + "; ".join(problems))
    problems = option_problems(t_max, rtol, atol, h_max, min_alpha, max_steps)
    given = dict(model_options or {})
    known = {o.name: o for o in model.options}
    unknown = sorted(set(given) - set(known))
    if unknown:
        names = ", ".join(sorted(known)) or "none"
        problems.append(f"unknown option(s) {', '.join(unknown)} for the {model.name} model (its options: {names})")
    values, encoded = {}, []
    for o in model.options:
        v = given.get(o.name, o.default)
        try:
            encoded.append(o.encode(v))
            values[o.name] = v
        except InputError as exc:
            problems.append(str(exc))
    if problems:
        raise InputError("invalid options: " + "; ".join(problems))
    c = np.concatenate([controller_vector(controller, params, float(min_alpha)), np.array(encoded, float)])
    opts = np.array([t_max, rtol, atol, h_max, max_steps], float)
    ensure_compiled(model)  # a cold cache: the engine and this model compiled side by side, once
    return Engine(model, params, controller, ip, model.engine_vector(params, ip), c, opts, values)


def check_steps(steps) -> int:
    if not (isinstance(steps, Integral) and not isinstance(steps, bool) and 1 <= steps <= MAX_WALK_STEPS):
        raise InputError(f"steps={steps!r} must be an integer in [1, {MAX_WALK_STEPS}]")
    return int(steps)


def full_state(model, state, name="state0") -> np.ndarray:
    """One full state of the model as a float array, checked (shape, finite, the model's own rules)."""
    arr, single = _checks.rows(state, model.n_state, name)
    if not single:
        names = ", ".join(model.state_names)
        raise InputError(f"{name} must be one state [{names}] of shape ({model.n_state},); got shape {np.shape(state)}")
    y = arr[0]
    if model.check_state is not None:
        model.check_state(y)
    return y


def check_axis(params, name: str, values) -> None:
    """InputError unless every value of a parameter grid gives valid parameters (checked at both ends)."""
    for v in (float(np.min(values)), float(np.max(values))):
        try:
            params.replace(**{name: v})
        except ParameterError as exc:
            raise InputError(f"{name}={v:g} in the grid is outside the model's range: {exc}") from None
