"""Parameter sensitivities of a gait, by the implicit-function theorem on its fixed point.

One step from the fixed point x* with the variational equations in the
engine and controller vectors z = [p, c] (hybrid/newton.py: step_map_var)
gives dP/dx, dP/dz and the derivatives of every event's state, time and
energy change.  Then, for user parameters theta (fields of the parameter
class or the controller) with z = z(theta):

    dx*/dtheta = (I - dP/dx)^-1 dP/dz dz/dtheta,

and each gait quantity follows by the chain rule through the same step.
What is not integrated: dz/dtheta (the algebra that builds the engine and
controller vectors from the dataclasses, e.g. M g tan(phi)) and the step
length's dependence on the event states (landmark positions) are central
differences of those closed-form functions, accurate to ~1e-10 relative;
d max|multiplier| needs second derivatives of the step map, so it is the
central difference of the exact multipliers at fixed points re-solved at
theta +- h (two Newton solves per parameter, from the predicted x*).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from semifoot_gen.analysis.parameters import set_parameter
from semifoot_gen.analysis.engine import prepare
from semifoot_gen.analysis.metrics import step_geometry
from semifoot_gen.errors import CapabilityError, InputError, ParameterError, WalkingError
from semifoot_gen.hybrid import layout as L

QUANTITIES = ("period", "step_length", "speed", "energy_loss", "heel_strike_loss", "max_multiplier")
_FIXED = {"singular_threshold"}  # controller fields that are thresholds, not parameters


@dataclasses.dataclass(frozen=True)
class Sensitivities:
    """d(quantity)/d(parameter) at one gait; column k of every array belongs to ``parameters[k]``.

    state            (n_state, k): d(post-impact state)/d(parameter) [rad, rad/s per unit]
    section          (n_section, k): d(section point x*)/d(parameter)
    period, step_length, speed, energy_loss, heel_strike_loss, max_multiplier: (k,) [their units per unit]
    """

    parameters: tuple
    state: np.ndarray
    section: np.ndarray
    period: np.ndarray
    step_length: np.ndarray
    speed: np.ndarray
    energy_loss: np.ndarray
    heel_strike_loss: np.ndarray
    max_multiplier: np.ndarray

    def of(self, parameter: str) -> dict:
        """{quantity: derivative} for one parameter."""
        if parameter not in self.parameters:
            raise InputError(f"no sensitivities for {parameter!r}: have {', '.join(self.parameters)}")
        k = self.parameters.index(parameter)
        out = {q: float(getattr(self, q)[k]) for q in QUANTITIES}
        out["state"] = self.state[:, k].copy()
        return out


def default_parameters(params, controller) -> tuple:
    """Every field of the parameters (gamma only off level-ground controllers; not the whole-number fields, such
    as a wheel's number of spokes, which have no derivative) and of the controller."""
    whole = set(getattr(params, "INTEGER_FIELDS", ()))
    names = [f for f in params.as_dict() if not (f == "gamma" and controller.name == "uvpdw") and f not in whole]
    names += [f.name for f in dataclasses.fields(controller) if f.name not in _FIXED]
    return tuple(names)


def _vectors(eng, params, controller):
    """z = [engine vector, controller vector] of (params, controller) with eng's impact parameters rule."""
    ip = None if eng.impact_params is eng.params else eng.impact_params
    e2 = prepare(params, controller, impact_params=ip, min_alpha=float(eng.c[L.C_MIN_ALPHA]), model_options=eng.options)
    return np.concatenate([e2.p, e2.c])


def _valid(eng, name, value):
    try:
        P, C = set_parameter(eng.params, eng.controller, name, value)
        return P, C, _vectors(eng, P, C)
    except (ParameterError, InputError):
        return None


def _derivative(f, name, v0, h):
    """d f/d value at v0: central where both sides are valid, else the 3-point one-sided formula."""
    fp, fm = f(v0 + h), f(v0 - h)
    if fp is not None and fm is not None:
        return (fp - fm) / (2 * h)
    f0 = f(v0)
    for s in (1.0, -1.0):
        f1, f2 = f(v0 + s * h), f(v0 + 2 * s * h)
        if f1 is not None and f2 is not None:
            return s * (-3 * f0 + 4 * f1 - f2) / (2 * h)
    raise InputError(f"cannot differentiate in {name!r} at {v0}: the parameters are invalid on both sides")


def z_derivative(eng, name, v0):
    """dz/d(name) at value v0: the engine and controller vectors' dependence on one field (closed-form algebra)."""
    return _derivative(lambda v: (r := _valid(eng, name, v)) and r[2], name, v0, _step_h(v0))


def _value_of(eng, name):
    d = {**eng.params.as_dict(), **dataclasses.asdict(eng.controller)}
    if name not in d:
        set_parameter(eng.params, eng.controller, name, 0.0)  # raises the clear unknown-parameter error
    return float(d[name])


def _step_h(v):
    return 1e-6 * max(1.0, abs(v))


def gait_sensitivities_of(slv, gait, parameters=None) -> Sensitivities:
    """Sensitivities of a converged gait of the solver's engine (analysis/gait.py: Solver)."""
    eng, model = slv.eng, slv.model
    if not model.variational:
        raise CapabilityError(f"the {model.name} model has no exact derivatives: sensitivities need them")
    if not gait.converged:
        raise InputError(f"sensitivities need a converged gait; this one failed ({gait.status})")
    names = default_parameters(eng.params, eng.controller) if parameters is None else tuple(parameters)
    n, d, npar = model.n_state, model.n_section, eng.p.size
    x = slv.section(gait.state)
    m = d + npar + eng.c.size
    st, xn, DP, EV, DEV = slv.step(x, m)
    if st != L.WALKED:
        raise WalkingError(f"the step from the gait failed ({model.status_name(st)})")
    DEV = DEV.reshape(DEV.shape[0], n + 2, m)
    Z = np.empty((m - d, len(names)))
    for k, name in enumerate(names):
        v0 = _value_of(eng, name)
        Z[:, k] = z_derivative(eng, name, v0)
    A = np.eye(d) - DP[:, :d]
    X = np.linalg.solve(A, DP[:, d:] @ Z)
    V = np.vstack([X, Z])  # d[x*, z]/d theta
    F, S = np.empty(n * (d + npar)), np.empty(d * (n + npar))
    eng.wide_jac_funcs.section_jac(x, gait.state, eng.p, F, S)
    F = F.reshape(n, d + npar)
    dy0 = F[:, :d] @ X + F[:, d:] @ Z[:npar]
    period = DEV[-1, n] @ V
    dE = DEV[:, n + 1] @ V  # d(energy change) of every event of the step
    y_minus = EV[-1, L.EV_Y : L.EV_Y + n]
    dym = DEV[-1, :n] @ V
    step = np.array([_step_length_derivative(slv, names[k], gait, y_minus, dym[:, k], dy0[:, k]) for k in range(len(names))])
    s0 = gait.step_length
    speed = (step * gait.period - s0 * period) / gait.period**2
    mult = np.array([_multiplier_derivative(slv, names[k], x, X[:, k]) for k in range(len(names))])
    return Sensitivities(names, dy0, X, period, step, speed, -dE.sum(axis=0), -dE[-1], mult)


def _step_length_derivative(slv, name, gait, ym, dym, dy0):
    """d step_length along (dy-, dy0, d theta): central difference of the closed-form geometry."""
    eng, model = slv.eng, slv.model
    v0 = _value_of(eng, name)
    h = _step_h(v0)

    def f(v):
        r = _valid(eng, name, v)
        if r is None:
            return None
        t = (v - v0)
        return np.array([step_geometry(model, r[0], ym + t * dym, gait.state + t * dy0)[0]])

    return float(_derivative(f, name, v0, h)[0])


def _multiplier_derivative(slv, name, x, dx):
    """d max|multiplier|: central difference of the exact multipliers at re-solved fixed points."""
    eng = slv.eng
    v0 = _value_of(eng, name)
    h = 1e-5 * max(1.0, abs(v0))

    def f(v):
        r = _valid(eng, name, v)
        if r is None:
            return None
        s2 = slv.rebound(r[0], r[1])
        ok, xs = s2.newton_only(x + (v - v0) * dx)
        if not ok:
            return None
        st, J = s2.jacobian(xs)
        if st != L.WALKED:
            return None
        return np.array([np.max(np.abs(np.linalg.eigvals(J)))])

    try:
        return float(_derivative(f, name, v0, h)[0])
    except InputError:
        return math.nan
