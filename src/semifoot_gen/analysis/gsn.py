"""The gait sensitivity norm (Hobbelen and Wisse 2007) from the exact step-map Jacobians.

Linearised about a period-1 gait, in the full post-impact state y (n
coordinates, so a ground disturbance that moves the section, a height step,
needs no special coordinates):

    y_{k+1} = A y_k + B e_k,     g_k = C y_k + D e_k,

e_k the disturbance of step k (its slope gamma_k - gamma [rad], its foothold
height h_k [m], or a push), g_k the gait indicators of step k.  A = dy+/dy0,
B = dy+/de, C = dg/dy0 and D = dg/de come from the variational walk of one
step (hybrid/variational.py: the exact saltation at every event):

``slope``   the engine vector's gamma columns of one step's derivatives (the
            guard, the flow of a rolling foot and its impact all read gamma);
``height``  the landing event moves by dt/dh = 1 / (d clearance/dt) at the
            pre-impact state (the model's ``foothold_height`` capability), so
            dy-/dh = f(y-) dt/dh and dy+/dh = (d reset/dy-) dy-/dh;
``push``    a unit change of the post-impact stance-leg rate [rad/s] at the
            start of the step (e = delta dtheta1+, the walker's first rate
            coordinate), i.e. B = A e_rate, D = C e_rate.

Indicators: ``step_time`` T_k [s], ``step_length`` L_k [m] (the distance
between the stance and the landing contact landmarks at the impact) and
``speed`` L_k / T_k [m/s].  The GSN is the H2 norm of the response to one
unit disturbance at step 0 from the gait: sqrt(sum_k |g_k|^2) over the steps
k >= 0 (g_0 = D, g_k = C A^(k-1) B), summed until the terms fall below 1e-15
of the total (a stable gait's A^k decays geometrically).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from semifoot_gen.analysis.engine import full_state, prepare
from semifoot_gen.analysis.terrain import Ground
from semifoot_gen.errors import CapabilityError, InputError, WalkingError
from semifoot_gen.hybrid import layout as L
from semifoot_gen.hybrid import loop as LP

DISTURBANCES = ("slope", "height", "push")
INDICATORS = ("step_time", "step_length", "speed")


@dataclasses.dataclass(frozen=True)
class GSN:
    """The gait sensitivity norm and its parts (see the module docstring).

    gsn          sqrt(sum_k |g_k|^2) [indicator units per disturbance unit]
    response     (K, n_ind) the indicator deviations g_k per unit disturbance, k = 0 .. K-1
    A, B, C, D   the linearisation (full post-impact state)
    """

    gsn: float
    disturbance: str
    indicators: tuple
    response: np.ndarray
    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray


def step_length(model, y_minus, p) -> float:
    """Distance [m] between the stance and the landing contact landmarks at the pre-impact state."""
    pts = model.landmark_values(y_minus[: model.n_dof], p)[0]
    a = pts[model.point_index(model.geometry.stance_point)]
    b = pts[model.point_index(model.geometry.landing_point)]
    return float(math.hypot(*(b - a)))


def _length_gradient(model, y_minus, p, h=1e-6):
    """d step_length / d y- (n,), central differences of the landmark geometry (error ~ h^2 ~ 1e-12 relative)."""
    g = np.zeros(model.n_state)
    for i in range(model.n_dof):
        e = np.zeros(model.n_state)
        e[i] = h
        g[i] = (step_length(model, y_minus + e, p) - step_length(model, y_minus - e, p)) / (2 * h)
    return g


def linearise(eng, y0, disturbance):
    """(A, B, rows of dT/d[y0, e], dL/d[y0, e], T, L) of one step from the full state y0 (module docstring)."""
    model = eng.model
    n, npar, nc = model.n_state, eng.p.size, eng.c.size
    m = n + npar + nc
    W0 = np.zeros((n, m))
    W0[:, :n] = np.eye(n)
    fjac, jjac, _ = eng.wide_jac_funcs
    f = model.funcs
    status, k, T, Y, MS, EV, W, DEV = LP.walk(f.rhs, f.guard, f.check, f.reset, fjac, jjac, np.asarray(y0, float), W0,
                                              n, eng.p, eng.c, 1, eng.opts, model.n_aux, False)
    if status != L.WALKED or k < 1:
        raise WalkingError(f"the gait's step failed in the variational walk ({model.status_name(status)})")
    dev = DEV[-1].reshape(n + 2, m)
    ym = EV[-1, L.EV_Y : L.EV_Y + n].copy()
    Tstep = float(EV[-1, L.EV_T])
    Lstep = step_length(model, ym, eng.p)
    gl = _length_gradient(model, ym, eng.p)
    dym, dT = dev[:n], dev[n]
    A = W[:, :n]
    rowT, rowL = np.append(dT[:n], 0.0), np.append(gl @ dym[:, :n], 0.0)
    if disturbance == "slope":
        slots = n + Ground(eng, "slope").slots
        B = W[:, slots].sum(axis=1)
        ep = np.zeros(npar)
        ep[slots - n] = 1e-6
        direct = (step_length(model, ym, eng.p + ep) - step_length(model, ym, eng.p - ep)) / 2e-6
        rowT[n], rowL[n] = dT[slots].sum(), gl @ dym[:, slots].sum(axis=1) + direct
    elif disturbance == "height":
        cap = model.capability("foothold_height")
        rate = cap.height_rate(ym, eng.p)
        fm = np.empty(n)
        model.flow.rhs(int(EV[-1, L.EV_MODE]), Tstep, ym, eng.p, eng.c, fm)
        G, Dj = np.empty(n), np.empty((n + 1) * n)
        model.variational.jump_jac(int(EV[-1, L.EV_MODE]), Tstep, ym, eng.p, eng.c, G, Dj)
        dt = 1.0 / rate
        B = Dj[: n * n].reshape(n, n) @ (fm * dt)
        rowT[n], rowL[n] = dt, gl @ (fm * dt)
    else:
        e = np.zeros(n)
        e[model.n_dof] = 1.0
        B = A @ e
        rowT[n], rowL[n] = rowT[:n] @ e, rowL[:n] @ e
    return A, B, rowT, rowL, Tstep, Lstep


def gait_sensitivity_norm(params, controller, gait, disturbance: str = "height", indicator="step_time", *,
                          max_steps: int = 10_000, rtol: float = 1e-12, atol: float = 1e-13,
                          min_alpha: float = 0.01) -> GSN:
    """Gait sensitivity norm of a period-1 gait to one kind of disturbance (module docstring).

    ``indicator``: one of step_time, step_length, speed, or a sequence of them (the norm over all).
    """
    if disturbance not in DISTURBANCES:
        raise InputError(f"disturbance={disturbance!r} must be one of {', '.join(DISTURBANCES)}")
    inds = (indicator,) if isinstance(indicator, str) else tuple(indicator)
    bad = [i for i in inds if i not in INDICATORS]
    if bad or not inds:
        raise InputError(f"indicator={indicator!r}: each must be one of {', '.join(INDICATORS)}")
    if np.ndim(getattr(gait, "states", None)) == 2 and np.shape(gait.states)[0] > 1:
        raise CapabilityError("the gait sensitivity norm here is of period-1 gaits (gait.period == 1)")
    if not getattr(gait, "converged", False):
        raise InputError("the gait did not converge: no gait to linearise about")
    eng = prepare(params, controller, rtol=rtol, atol=atol, min_alpha=min_alpha)
    if not eng.model.variational:
        raise CapabilityError(f"the {eng.model.name} model has no exact derivatives (gait sensitivity norm)")
    y0 = full_state(eng.model, gait.state)
    A, B, rowT, rowL, T, Ls = linearise(eng, y0, disturbance)
    rows = []
    n = A.shape[0]
    for name in inds:
        if name == "step_time":
            rows.append(rowT)
        elif name == "step_length":
            rows.append(rowL)
        else:
            rows.append((rowL - (Ls / T) * rowT) / T)
    CD = np.array(rows)
    C, D = CD[:, :n], CD[:, n]
    out = [D]
    v = B.copy()
    total = float(D @ D)
    for _ in range(int(max_steps)):
        g = C @ v
        out.append(g)
        total += float(g @ g)
        if float(g @ g) <= 1e-30 * max(total, 1e-300) and float(v @ v) <= 1e-30 * max(float(B @ B), 1e-300):
            break
        v = A @ v
    else:
        if np.max(np.abs(np.linalg.eigvals(A))) >= 1:
            raise WalkingError("the gait is not stable (a multiplier of modulus >= 1): its GSN is infinite")
    return GSN(math.sqrt(total), disturbance, inds, np.array(out), A, B, C, D)
