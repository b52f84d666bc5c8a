"""The rimless wheel (McGeer 1990) with arc-ended spokes as a hybrid model: one mode, rolling -> spoke-strike.

Stance: one degree of freedom, the stance spoke's angle theta from the
vertical; its arc rolls on the slope (derive/models/rimless.py).  No hip, so
no torque: the wheel is passive only (``controllers``), and UVPDW is refused
with a CapabilityError before any work (analysis/engine.py).

Event: the next spoke's arc touches the slope at theta = gamma + alpha,
alpha = pi / n (guard alpha + gamma - theta, always armed).  The event keeps
the engine's name of a step-ending impact, "heel_strike".  Reset: the new
spoke becomes the stance spoke, theta+ = theta- - 2 alpha, and
w+ = ratio(theta-) w- from the angular momentum about the new contact
(kernel ``strike_ratio``), with the impact parameters (the second half of
the engine vector, for the split walkers of analysis/speed.py); aux =
[Delta E, lambda_x, lambda_z], the ground's impulse on the wheel being
-lambda (the compass model's record).

Falls: a wheel too slow to vault over its stance spoke stops and rolls
back; the run ends at once when the rate reaches 0 (status "rolled_back"),
instead of rocking until t_max.

Section: just after the strike theta = gamma - alpha, so the section is
one-dimensional, x = (dtheta+,).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from semifoot_gen.controllers import Passive
from semifoot_gen.hybrid import layout as L
from semifoot_gen.hybrid import small as SM
from semifoot_gen.hybrid import variational as V
from semifoot_gen.models.base import (FOOTHOLD_OPTION, Flow, FootholdHeight, HybridModel, MapAxes, StepGeometry,
                                     Variational)
from semifoot_gen.models.rimless.kernels import K
from semifoot_gen.models.rimless import terrain as exact_terrain
from semifoot_gen.models.rimless.params import RimlessParams
from semifoot_gen.models.drawing import BODY, Drawing, spoke_ring

NP = K.N_PARAMS  # the engine vector is [params (NP), impact params (NP)]
TH, W = K.X_THETA, K.X_DTHETA
N = K.N_STATE
CHECK_ROLLED_BACK = -2  # check code: the rate reached 0 before the strike


def rhs(mode, t, y, p, c, dy):
    dy[TH] = y[W]
    dy[W] = K.acceleration(y[TH], y[W], p)
    return 0


def guard(mode, t, y, p, c):
    h = c[L.C_MODEL]
    if h == 0.0:
        return K.strike_guard(y[TH], p)
    reach = 2.0 * (p[K.P_L] - p[K.P_R]) * math.sin(math.pi / p[K.P_N])
    if abs(h) >= reach:  # a foothold out of the next spoke's reach: it never lands
        return 1.0
    return K.strike_guard(y[TH], p) - math.asin(h / reach)  # clearance = h


def check(mode, t, y, p, c):
    return CHECK_ROLLED_BACK if y[W] <= 0.0 else 1


def reset(mode, t, y, p, c, y_new, aux):
    if mode == L.ENTRY:
        SM.put(y_new, 0, y)
        return 0
    th, w = y[TH], y[W]
    pi = p[NP:]
    y_new[TH] = K.next_angle(th, p)
    y_new[W] = K.strike_ratio(th, pi) * w
    aux[0] = K.strike_energy_change(th, w, pi)
    J = np.empty(2)
    K.strike_impulse(y[TH : TH + 1], pi, J)
    aux[1 + K.L_CONTACT_X] = -J[0] * w
    aux[1 + K.L_CONTACT_Z] = -J[1] * w
    return 0 | L.STEP_END


def to_full(x, p, y):
    y[TH] = K.section_angle(p)
    y[W] = x[0]
    return 0


def to_section(y, p, x):
    x[0] = y[W]
    return 0


def output(mode, t, y, p, c, out):
    th, dth = y[TH : TH + 1], y[W : W + 1]
    out[L.OUT_U] = 0.0
    out[L.OUT_E] = K.energy(th, dth, p)
    out[L.OUT_X] = K.com_x(th, p)
    out[L.OUT_Z] = K.com_z(th, p)
    out[L.OUT_CLEARANCE] = K.clearance(y[TH], p)
    return 0


# ------------------------------------------------------------------ exact derivatives
# Two variants (hybrid/layout.py): flow_jac and jump_jac fill the state columns only (Newton's exact
# Jacobian: no parameter kernel is compiled), the *_wide ones the parameter columns too; section_jac serves both.
@nb.njit(cache=True, nogil=True, inline="always")
def flow_state(y, p, F):
    """f and the state columns of J (F = [f (2); J (2 rows of width w)]); returns w."""
    w = F.shape[0] // N - 1
    F[TH] = y[W]
    F[W] = K.acceleration(y[TH], y[W], p)
    J = F[N:]
    SM.fill(J, 0.0)
    g = np.empty(2)
    K.acceleration_jacobian(y[TH], y[W], p, g)
    J[TH * w + W] = 1.0
    J[W * w + TH] = g[0]
    J[W * w + W] = g[1]
    return w


def flow_jac(mode, t, y, p, c, F):
    """flow_jac of hybrid/layout.py, the state columns only (w = n; a wider F gets J all NaN)."""
    flow_state(y, p, F)
    V.state_only_flow(F, N)
    return 0


def flow_jac_wide(mode, t, y, p, c, F):
    """flow_jac of hybrid/layout.py with the parameter columns when F is wider than the state's."""
    w = flow_state(y, p, F)
    if w > N:
        gp = np.empty(NP)
        K.acceleration_parameter_jacobian(y[TH], y[W], p, gp)
        J = F[N:]
        for k in range(NP):  # the impact parameters p[NP:] and the controller do not enter the flow
            J[W * w + N + k] = gp[k]
    return 0


@nb.njit(cache=True, nogil=True, inline="always")
def jump_state(mode, y, p, G, D):
    """G and D zeroed, then their state columns (the entry's identity, or the strike's); True at the entry."""
    w = G.shape[0]
    SM.fill(G, 0.0)
    SM.fill(D, 0.0)
    if mode == L.ENTRY:
        for i in range(N):
            D[i * w + i] = 1.0
        return True
    th, dth = y[TH], y[W]
    pi = p[NP:]
    G[TH] = -1.0  # d(alpha + gamma - theta)/d theta
    D[TH * w + TH] = 1.0  # theta+ = theta- - 2 alpha
    D[W * w + TH] = K.strike_ratio_gradient(th, pi) * dth
    D[W * w + W] = K.strike_ratio(th, pi)
    return False


def jump_jac(mode, t, y, p, c, G, D):
    """jump_jac of hybrid/layout.py, the state columns only (w = n); D's energy row NaN (all of D if w > n)."""
    jump_state(mode, y, p, G, D)
    V.state_only_jump(G, D, N)
    return 0


def jump_jac_wide(mode, t, y, p, c, G, D):
    """jump_jac of hybrid/layout.py with the energy row, and the parameter columns when G is wider than the state."""
    w = G.shape[0]
    if jump_state(mode, y, p, G, D):
        return 0
    th, dth = y[TH], y[W]
    pi = p[NP:]
    e = np.empty(2)
    K.strike_energy_gradient(th, dth, pi, e)
    D[N * w + TH] = e[0]
    D[N * w + W] = e[1]
    if w > N:
        gp, ap, rp, ep = np.empty(NP), np.empty(NP), np.empty(NP), np.empty(NP)
        K.strike_guard_parameter_gradient(th, p, gp)
        K.next_angle_parameter_gradient(th, p, ap)
        K.strike_ratio_parameter_gradient(th, pi, rp)
        K.strike_energy_parameter_gradient(th, dth, pi, ep)
        for k in range(NP):  # the guard and the new angle read p, the strike the impact parameters p[NP:]
            G[N + k] = gp[k]
            D[TH * w + N + k] = ap[k]
            D[W * w + N + NP + k] = rp[k] * dth
            D[N * w + N + NP + k] = ep[k]
    return 0


def section_jac(x, y, p, F, S):
    """section_jac of hybrid/layout.py (both variants): theta = gamma - alpha(n) on the section, x = (dtheta,)."""
    d = 1
    wf = F.shape[0] // N
    ws = S.shape[0] // d
    SM.fill(F, 0.0)
    SM.fill(S, 0.0)
    gp = np.empty(NP)
    K.section_angle_parameter_gradient(p, gp)
    for k in range(NP):
        F[TH * wf + d + k] = gp[k]
    F[W * wf + 0] = 1.0
    S[0 * ws + W] = 1.0
    return 0


def full_over_height(x, h, p):
    """Full state just after landing on a foothold raised by h [m]: theta+ = gamma - alpha - asin(h / reach)."""
    reach = 2.0 * (p[K.P_L] - p[K.P_R]) * math.sin(math.pi / p[K.P_N])
    return np.array([K.section_angle(p) - math.asin(h / reach), float(x[0])])


def height_rate(y, p):
    """d clearance/dt [m/s] of the next spoke's arc at the state y."""
    a = math.pi / p[K.P_N]
    return -2.0 * (p[K.P_L] - p[K.P_R]) * math.sin(a) * math.cos(p[K.P_GAMMA] + a - y[TH]) * y[W]


# ------------------------------------------------------------------ description
SECTION_NAMES = ("dtheta",)  # just after the strike; theta = gamma - alpha
GEOMETRY = StepGeometry("stance_contact", "next_contact", lambda y, params: math.pi / params.n,
                        (K.L_CONTACT_X, K.L_CONTACT_Z), (TH,))
MAP_AXES = MapAxes(("R", 0.0, lambda p: 0.9 * p.l, 10), ("gamma", 0.02, 0.2, 6))
STARTS = (1.0, 0.5, 2.0)  # post-strike rates in the wheel's own unit sqrt(g / l) [rad/s]


def engine_vector(params, impact_params) -> np.ndarray:
    return np.concatenate([MODEL.vector(params), MODEL.vector(impact_params)])


def guesses(params, controller) -> list:
    """Post-strike rates (dtheta+,) of a few sizes, in the wheel's own time unit sqrt(l / g)."""
    s = math.sqrt(params.g / params.l)
    return [np.array([s * r]) for r in STARTS]


def anchors(params, controller) -> list:
    """Nearby wheels whose gaits the guesses find (analysis/search.py): arc-ended spokes on a steeper slope."""
    return [(params.replace(R=0.2 * params.l, gamma=0.1), Passive()), (params.replace(R=0.0, gamma=0.1), Passive())]


def trailing_velocity(params, theta_minus, dtheta_plus) -> np.ndarray:
    """Velocity (X, Z) [m/s] of the old spoke's arc centre just after the strike (contact_check)."""
    v = np.empty(2)
    K.trailing_velocity(np.ascontiguousarray(theta_minus, dtype=float), params.vector(), v)
    return v * float(np.asarray(dtheta_plus)[0])


MODEL = HybridModel(
    name="rimless",
    params_class=RimlessParams,
    kernels=K,
    modes=("rolling",),
    events=("heel_strike",),
    flow=Flow(rhs, guard, check, reset, to_full, to_section, output),
    variational=Variational(flow_jac, jump_jac, section_jac),
    wide_variational=Variational(flow_jac_wide, jump_jac_wide, section_jac),
    n_section=1,
    section_names=SECTION_NAMES,
    n_aux=3,
    statuses={L.FAILED: "integration_failed", L.STEP_LIMIT: "step_limit", L.NO_EVENT + 0: "no_heel_strike",
              L.CHECKED - CHECK_ROLLED_BACK: "rolled_back"},
    engine_vector=engine_vector,
    impact_model=lambda params: params,
    guesses=guesses,
    anchors=anchors,
    foot_field="R",
    R_max=lambda params: params.l,
    controllers=("passive",),
    geometry=GEOMETRY,
    map_axes=MAP_AXES,
    links=(("stance_contact", "hub"), ("hub", "next_contact")),
    drawing=Drawing((BODY, None), spoke_ring("hub", "n", "l", "R"), ("hub",)),  # the ring draws the next spoke
    capabilities={"contact_force": True, "clearance": True, "trailing_foot_velocity": trailing_velocity,
                  "exact_terrain": exact_terrain, "foothold_height": FootholdHeight(full_over_height, height_rate)},
    options=(FOOTHOLD_OPTION,),
    description="rimless wheel with arc-ended spokes (McGeer 1990), passive",
)
