"""The simplest walking model (Garcia et al. 1998) with feet of radius R as a hybrid model: stance -> heel-strike.

State y = [theta1, theta2, dtheta1, dtheta2]: the stance and swing leg angles
from the vertical, positive with the hip ahead (downhill) of the leg's lower
end, as for the compass.  Garcia's angles are theta = gamma - theta1 (stance
leg from the slope normal) and phi = theta2 - theta1 (between the legs).

Stance: the leading order in m / M of the compass (kernel ``accel``; for R = 0
Garcia's theta'' = sin(theta - gamma) and phi'' = theta'' + theta'^2 sin phi
- cos(theta - gamma) sin phi).  Guard: 2 gamma - theta1 - theta2 (phi = 2 theta)
crossing from > 0 to <= 0 while armed (theta1 - theta2 > 2 min_alpha; the
swing foot's scuffing near mid-stance is ignored, as in Garcia's model).
Falls: |theta_i - gamma| >= pi/2.  Reset: the leading-order heel-strike
(kernel ``heel_strike``: the hip's angular momentum about the landing
contact; the massless leg's rate from the order-m balance) with the impact
parameters (the second half of the engine vector); the legs swap.  Section:
just after it, x = (theta1+, dtheta1+, dtheta2+) with theta2+ = 2 gamma - theta1+.

Passive only: a hip torque on a massless swing leg would move it at once.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from semifoot_gen.hybrid import layout as L
from semifoot_gen.hybrid import small as SM
from semifoot_gen.hybrid import variational as V
from semifoot_gen.models.base import Flow, HybridModel, MapAxes, StepGeometry, Variational, two_leg_half_angle
from semifoot_gen.models.simplest import impact
from semifoot_gen.models.simplest.kernels import K
from semifoot_gen.models.simplest.params import SimplestParams
from semifoot_gen.models.drawing import STANCE, SWING, Drawing, round_feet

NP = K.N_PARAMS  # the engine vector is [params (NP), impact params (NP)]
HALF_PI = 0.5 * math.pi
TH1, TH2, W1, W2 = K.X_THETA1, K.X_THETA2, K.X_DTHETA1, K.X_DTHETA2
NH = K.N_HS_JAC  # rows of the heel-strike Jacobians: dtheta1+, dtheta2+, Delta E


def rhs(mode, t, y, p, c, dy):
    dd = np.empty(2)
    K.accel(y[TH1 : TH2 + 1], y[W1 : W2 + 1], p, dd)
    dy[TH1] = y[W1]
    dy[TH2] = y[W2]
    dy[W1] = dd[0]
    dy[W2] = dd[1]
    return 0


def guard(mode, t, y, p, c):
    return K.heel_strike_guard(y[TH1 : TH2 + 1], p)


def check(mode, t, y, p, c):
    gam = p[K.P_GAMMA]
    if abs(y[TH1] - gam) >= HALF_PI or abs(y[TH2] - gam) >= HALF_PI:
        return L.CHECK_FELL
    return 1 if y[TH1] - y[TH2] > 2.0 * c[L.C_MIN_ALPHA] else 0


def reset(mode, t, y, p, c, y_new, aux):
    if mode == L.ENTRY:
        SM.put(y_new, 0, y)
        return 0
    hs = np.empty(len(K.HS_NAMES))
    K.heel_strike(y[TH1 : TH2 + 1], y[W1 : W2 + 1], p[NP:], hs)
    y_new[TH1] = y[TH2]
    y_new[TH2] = y[TH1]
    y_new[W1] = hs[K.HS_DTHETA1_PLUS]
    y_new[W2] = hs[K.HS_DTHETA2_PLUS]
    aux[0] = hs[K.HS_DELTA_E]
    aux[1] = hs[K.HS_CONTACT_X]
    aux[2] = hs[K.HS_CONTACT_Z]
    return 0 | L.STEP_END


def to_full(x, p, y):
    y[TH1] = x[0]
    y[TH2] = 2.0 * p[K.P_GAMMA] - x[0]
    y[W1] = x[1]
    y[W2] = x[2]
    return 0


def to_section(y, p, x):
    x[0] = y[TH1]
    x[1] = y[W1]
    x[2] = y[W2]
    return 0


def output(mode, t, y, p, c, out):
    th = y[TH1 : TH2 + 1]
    out[L.OUT_U] = 0.0
    out[L.OUT_E] = K.energy(th, y[W1 : W2 + 1], p)
    out[L.OUT_X] = K.com_x(th, p)
    out[L.OUT_Z] = K.com_z(th, p)
    out[L.OUT_CLEARANCE] = K.swing_clearance(th, p)
    return 0


# ------------------------------------------------------------------ exact derivatives
# Two variants (hybrid/layout.py): flow_jac, jump_jac fill the state columns only (Newton's exact Jacobian;
# no parameter kernel is compiled), the *_wide ones also the parameter columns; section_jac serves both.
@nb.njit(cache=True, nogil=True, inline="always")
def flow_state(y, p, F):
    """f and the state columns of J (F = [f (4); J (4 rows of width w)], J zeroed first)."""
    n = 4
    w = F.shape[0] // n - 1
    J = F[n:]
    SM.fill(J, 0.0)
    th, dth = y[TH1 : TH2 + 1], y[W1 : W2 + 1]
    dd = np.empty(2)
    K.accel(th, dth, p, dd)
    F[TH1], F[TH2], F[W1], F[W2] = y[W1], y[W2], dd[0], dd[1]
    Ja = np.empty((2, 4))
    K.accel_jacobian(th, dth, p, Ja)
    J[TH1 * w + W1] = 1.0
    J[TH2 * w + W2] = 1.0
    for j in range(4):
        J[W1 * w + j] = Ja[0, j]
        J[W2 * w + j] = Ja[1, j]


def flow_jac(mode, t, y, p, c, F):
    """flow_jac of hybrid/layout.py, the state columns only (w = n; a wider F gets J all NaN)."""
    flow_state(y, p, F)
    V.state_only_flow(F, 4)
    return 0


def flow_jac_wide(mode, t, y, p, c, F):
    """flow_jac with the parameter columns when F is wider than the state's (the flow reads p[:NP] only)."""
    flow_state(y, p, F)
    w = F.shape[0] // 4 - 1
    if w > 4:
        Jp = np.empty((2, NP))
        K.accel_parameter_jacobian(y[TH1 : TH2 + 1], y[W1 : W2 + 1], p, Jp)
        J = F[4:]
        for k in range(NP):
            J[W1 * w + 4 + k] = Jp[0, k]
            J[W2 * w + 4 + k] = Jp[1, k]
    return 0


@nb.njit(cache=True, nogil=True, inline="always")
def jump_state(mode, y, p, G, D):
    """G's theta columns and D's state columns (G, D zeroed first); the entry reset's identity. True for the entry."""
    w = G.shape[0]
    SM.fill(G, 0.0)
    SM.fill(D, 0.0)
    if mode == L.ENTRY:
        for i in range(4):
            D[i * w + i] = 1.0
        return True
    th, dth = y[TH1 : TH2 + 1].copy(), y[W1 : W2 + 1].copy()
    gg = np.empty(2)
    K.heel_strike_guard_gradient(th, p, gg)
    G[TH1], G[TH2] = gg[0], gg[1]
    Jh = np.empty((NH, 4))
    K.heel_strike_jacobian(th, dth, p[NP:], Jh)
    D[TH1 * w + TH2] = 1.0  # the legs swap
    D[TH2 * w + TH1] = 1.0
    for r, row in ((W1, K.HS_DTHETA1_PLUS), (W2, K.HS_DTHETA2_PLUS), (4, K.HS_DELTA_E)):
        for j in range(4):
            D[r * w + j] = Jh[row, j]
    return False


def jump_jac(mode, t, y, p, c, G, D):
    """jump_jac of hybrid/layout.py, the state columns only (w = n); D's energy row NaN (all of D if w > n)."""
    jump_state(mode, y, p, G, D)
    V.state_only_jump(G, D, 4)
    return 0


def jump_jac_wide(mode, t, y, p, c, G, D):
    """jump_jac with the energy row, and the parameter columns when G is wider than the state.

    The guard reads the walker's parameters (columns 4 ..), the heel-strike the impact parameters (4 + NP ..).
    """
    w = G.shape[0]
    if jump_state(mode, y, p, G, D) or w <= 4:
        return 0
    th, dth = y[TH1 : TH2 + 1].copy(), y[W1 : W2 + 1].copy()
    gp = np.empty(NP)
    K.heel_strike_guard_parameter_gradient(th, p, gp)
    SM.put(G, 4, gp)
    Jp = np.empty((NH, NP))
    K.heel_strike_parameter_jacobian(th, dth, p[NP:], Jp)
    for r, row in ((W1, K.HS_DTHETA1_PLUS), (W2, K.HS_DTHETA2_PLUS), (4, K.HS_DELTA_E)):
        for k in range(NP):
            D[r * w + 4 + NP + k] = Jp[row, k]
    return 0


def section_jac(x, y, p, F, S):
    """section_jac of hybrid/layout.py (both variants: its parameter column, theta2 = 2 gamma - theta1, is a constant)."""
    n, d = 4, 3
    wf = F.shape[0] // n
    ws = S.shape[0] // d
    SM.fill(F, 0.0)
    SM.fill(S, 0.0)
    F[TH1 * wf + 0] = 1.0
    F[TH2 * wf + 0] = -1.0
    F[TH2 * wf + d + K.P_GAMMA] = 2.0
    F[W1 * wf + 1] = 1.0
    F[W2 * wf + 2] = 1.0
    S[0 * ws + TH1] = 1.0
    S[1 * ws + W1] = 1.0
    S[2 * ws + W2] = 1.0
    return 0


# ------------------------------------------------------------------ description
# Garcia's gaits scale as gamma^(1/3) for small slopes: theta* = a gamma^(1/3), theta'* = -b gamma^(1/3)
# (in sqrt(g / l)); (a, b) of the long-period gait (first: the stable one) and the short-period one at gamma = 0.009,
# then two wider starts.  Round feet lengthen the step: along the long-period family at gamma = 0.009 (R / l up to
# 0.5) theta* grows about as (1 - R / l)^-0.8 and theta'* as (1 - R / l)^-0.65; the starts follow it.
GAIT_SCALING = ((0.963, 0.961), (0.932, 0.980), (0.90, 0.90), (1.0, 1.0))
FOOT_EXPONENTS = (0.8, 0.65)


def engine_vector(params, impact_params) -> np.ndarray:
    return np.concatenate([MODEL.vector(params), MODEL.vector(impact_params)])


def guesses(params, controller) -> list:
    """Post-impact section points (theta1+, dtheta1+, dtheta2+) near Garcia's gaits, scaled to gamma, R / l, g and l.

    The swing rate follows the point-foot impact, dtheta2+ = cos(2 theta) dtheta1+.  With round feet the
    point-foot starts come after the scaled ones.
    """
    c = abs(params.gamma) ** (1.0 / 3.0)
    s = math.sqrt(params.g / params.l)
    k = 1.0 - params.R / params.l
    feet = [(k ** -FOOT_EXPONENTS[0], k ** -FOOT_EXPONENTS[1])] + ([(1.0, 1.0)] if params.R > 0.0 else [])
    out = []
    for ft, fw in feet:
        for a, b in GAIT_SCALING:
            theta = a * c * ft
            w1 = b * c * fw * s
            out.append(np.array([params.gamma - theta, w1, math.cos(2.0 * theta) * w1]))
    return out


def anchors(params, controller) -> list:
    """Nearby passive walkers whose gaits the guesses find: point feet, and Garcia's slope 0.009 (analysis/search.py).

    Always passive (the model walks with no other controller), whatever ``controller`` is asked about.
    """
    from semifoot_gen.controllers import Passive

    return [(params.replace(R=0.0), Passive()), (params.replace(R=0.0, gamma=0.009), Passive())]


MODEL = HybridModel(
    name="simplest",
    params_class=SimplestParams,
    kernels=K,
    modes=("stance",),
    events=("heel_strike",),
    flow=Flow(rhs, guard, check, reset, to_full, to_section, output),
    variational=Variational(flow_jac, jump_jac, section_jac),
    wide_variational=Variational(flow_jac_wide, jump_jac_wide, section_jac),
    n_section=3,
    section_names=("theta1", "dtheta1", "dtheta2"),
    n_aux=3,
    statuses={L.FAILED: "integration_failed", L.STEP_LIMIT: "step_limit", L.NO_EVENT + 0: "no_heel_strike",
              L.CHECKED - L.CHECK_FELL: "fell"},
    engine_vector=engine_vector,
    impact_model=lambda params: params,
    guesses=guesses,
    anchors=anchors,
    geometry=StepGeometry("stance_foot", "swing_foot", two_leg_half_angle(TH1, TH2), ground_impulse=(0, 1)),
    map_axes=MapAxes(("R", 0.0, lambda p: 0.5 * p.l, 11), ("gamma", 0.002, 0.015, 14)),
    foot_field="R",
    R_max=lambda params: params.l,
    controllers=("passive",),
    links=(("stance_foot", "hip"), ("hip", "swing_foot")),
    drawing=Drawing((STANCE, SWING), round_feet("R", ((STANCE, "stance_foot", 0), (SWING, "swing_foot", 1))),
                    ("hip", "stance_foot", "swing_foot")),
    capabilities={"contact_force": True, "clearance": True, **impact.capabilities()},
    description="the simplest walking model (Garcia et al. 1998) with feet of radius R: m/M -> 0 of the compass",
)
