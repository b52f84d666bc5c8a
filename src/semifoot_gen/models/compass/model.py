"""The compass-like biped with semicircular feet (Fig. 1) as a hybrid model: one mode, stance -> heel-strike.

Stance: eq. (1), M ddtheta + C dtheta + g = S u_H, S = [1, -1].

Heel-strike guard.  The swing foot circle touches the slope when its centre
is at height R over it, i.e. (for R < l) when

    clearance = 2 (l - R) sin(gamma - (theta1 + theta2)/2) sin(theta_H / 2) = 0,

theta_H = theta1 - theta2 (kernel ``swing_clearance``).  It vanishes both at
theta_H = 0 (legs side by side: mid-stance foot scuffing, ignored, as in every
compass-gait study) and on theta1 + theta2 = 2 gamma (heel-strike).  The guard
is e(theta) = 2 gamma - theta1 - theta2 crossing from > 0 to <= 0 while the
event is armed, theta_H > 2 min_alpha (default 0.01 rad).  It does not depend
on R, so it also serves R = l, where the clearance kernel is identically 0.
Falls: |theta_i - gamma| >= pi/2 (a leg past the horizontal of the slope).

Reset: the heel-strike of Sec. III (eqs. 10-15) with the impact parameters
(the second half of the engine vector, for the split walkers of speed.py);
the legs swap.  Section: just after it, theta1 + theta2 = 2 gamma, so
x = (theta1+, dtheta1+, dtheta2+).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from semifoot_gen.models.compass.kernels import K
from semifoot_gen.hybrid import control as CL
from semifoot_gen.hybrid import layout as L
from semifoot_gen.hybrid import small as SM
from semifoot_gen.hybrid import variational as V
from semifoot_gen.models.compass import impact as two_link
from semifoot_gen.models.compass.impact import heel_strike_core
from semifoot_gen.models._starts import TABLE_I_STARTS, section_starts
from semifoot_gen.models.base import (FOOTHOLD_OPTION, Flow, FootholdHeight, HybridModel, MapAxes, StepGeometry,
                                     Variational, two_leg_half_angle)
from semifoot_gen.models.compass.params import CompassParams
from semifoot_gen.models.drawing import STANCE, SWING, Drawing, round_feet

NP = K.N_PARAMS  # the engine vector is [params (NP), impact params (NP)]
HALF_PI = 0.5 * math.pi
TH1, TH2, W1, W2 = K.X_THETA1, K.X_THETA2, K.X_DTHETA1, K.X_DTHETA2


@nb.njit(cache=True, nogil=True, inline="always")
def hip_torque(y, p, c):
    """u_H [N m] of the controller (hybrid/control.py: 0, a constant, or eq. 4 with this model's dX_g/dt)."""
    vx = K.com_x_dot(y[TH1 : TH2 + 1], y[W1 : W2 + 1], p) if CL.reads_com_velocity(c) else 0.0
    return CL.hip_torque(c, vx, y[W1] - y[W2])


@nb.njit(cache=True, nogil=True)
def accel(y, p, c, dy):
    """dy = f(y) of eq. (1) under the controller c; 0 or layout.ABORT_SINGULAR."""
    s = np.empty(6)  # one allocation for M and b: this runs at every stage of every step
    return accel_with(y, p, c, dy, s[:4].reshape((2, 2)), s[4:])


@nb.njit(cache=True, nogil=True, inline="always")
def accel_with(y, p, c, dy, M, b):
    """accel with scratch M (2 x 2, left holding M(theta): the flow's Jacobian reuses it) and b (2)."""
    K.mass_matrix(y[TH1 : TH2 + 1], p, M)
    K.bias(y[TH1 : TH2 + 1], y[W1 : W2 + 1], p, b)
    u = hip_torque(y, p, c)
    if not math.isfinite(u):
        return L.ABORT_SINGULAR
    r0 = u - b[0]
    r1 = -u - b[1]
    det = M[0, 0] * M[1, 1] - M[0, 1] * M[1, 0]
    dy[TH1] = y[W1]
    dy[TH2] = y[W2]
    dy[W1] = (M[1, 1] * r0 - M[0, 1] * r1) / det
    dy[W2] = (M[0, 0] * r1 - M[1, 0] * r0) / det
    return 0


def rhs(mode, t, y, p, c, dy):
    return accel(y, p, c, dy)


def guard(mode, t, y, p, c):
    h = c[L.C_MODEL]
    if h == 0.0:
        return K.heel_strike_guard(y[TH1 : TH2 + 1], p)
    # a raised foothold: clearance = 2 (l - R) sin(gamma - (theta1 + theta2)/2) sin(theta_H / 2) = h,
    # divided by 2 (l - R) sin(theta_H / 2) > 0 (the guard is armed only while theta_H > 2 min_alpha)
    span = 2.0 * (p[K.P_L] - p[K.P_R]) * math.sin(0.5 * (y[TH1] - y[TH2]))
    if span <= 0.0:
        return 1.0
    return math.sin(p[K.P_GAMMA] - 0.5 * (y[TH1] + y[TH2])) - h / span


def check(mode, t, y, p, c):
    gam = p[K.P_GAMMA]
    if abs(y[TH1] - gam) >= HALF_PI or abs(y[TH2] - gam) >= HALF_PI:
        return L.CHECK_FELL
    return 1 if y[TH1] - y[TH2] > 2.0 * c[L.C_MIN_ALPHA] else 0


def reset(mode, t, y, p, c, y_new, aux):
    if mode == L.ENTRY:
        SM.put(y_new, 0, y)
        return 0
    th = y[TH1 : TH2 + 1].copy()
    dth = y[W1 : W2 + 1].copy()
    dthp, dE, lam = heel_strike_core(th, dth, p[NP:])
    y_new[TH1] = th[1]
    y_new[TH2] = th[0]
    y_new[W1] = dthp[0]
    y_new[W2] = dthp[1]
    aux[0] = dE
    SM.put(aux, 1, lam)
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
    out[L.OUT_U] = hip_torque(y, p, c)
    out[L.OUT_E] = K.energy(th, y[W1 : W2 + 1], p)
    out[L.OUT_X] = K.com_x(th, p)
    out[L.OUT_Z] = K.com_z(th, p)
    out[L.OUT_CLEARANCE] = K.swing_clearance(th, p)
    return 0


# ------------------------------------------------------------------ exact derivatives
# Two variants (hybrid/layout.py): flow_jac, jump_jac fill the state columns only (Newton's exact Jacobian;
# no parameter kernel is compiled), the *_wide ones also the parameter columns; section_jac serves both.
N_SCRATCH = 25 + NP  # flow_state's scratch: M (4), b (2), ddtheta (2), Er (8), gs (4), du (5 + NP)


@nb.njit(cache=True, nogil=True, inline="always")
def torque_gradient(y, p, c, du, gs):
    """du[:4] = d u_H/d[theta (2), dtheta (2)] of the controller (hybrid/control.py); the rest of du zeroed; gs: scratch (4)."""
    SM.fill(du, 0.0)
    if CL.reads_com_velocity(c):
        th, dth = y[TH1 : TH2 + 1], y[W1 : W2 + 1]
        K.com_x_dot_jacobian(th, dth, p, gs)
        CL.state_gradient(c, K.com_x_dot(th, dth, p), y[W1] - y[W2], gs, W1, W2, du)


@nb.njit(cache=True, nogil=True, inline="always")
def torque_parameter_gradient(y, p, c, du):
    """du[4:] = d u_H/d[p[:NP] (NP), C_GAIN] of the controller (the parameter columns)."""
    th, dth = y[TH1 : TH2 + 1], y[W1 : W2 + 1]
    gp = np.zeros(NP)
    vx = 0.0
    if CL.reads_com_velocity(c):
        K.com_x_dot_parameter_jacobian(th, dth, p, gp)
        vx = K.com_x_dot(th, dth, p)
    CL.parameter_gradient(c, vx, y[W1] - y[W2], gp, du, 4, 4 + NP)


@nb.njit(cache=True, nogil=True, inline="always")
def _rate_column(J, w, col, M, v0, v1):
    """Column col of the rate rows of J: M^-1 [v0, v1] (v = S du - dr)."""
    det = M[0, 0] * M[1, 1] - M[0, 1] * M[1, 0]
    J[W1 * w + col] = (M[1, 1] * v0 - M[0, 1] * v1) / det
    J[W2 * w + col] = (M[0, 0] * v1 - M[1, 0] * v0) / det


@nb.njit(cache=True, nogil=True, inline="always")
def flow_state(y, p, c, F, S):
    """f and the state columns of J (F = [f (4); J (4 rows of width w)], J zeroed first); 0 or the rhs code.

    S (N_SCRATCH) is left holding M, ddtheta and du for flow_parameters.
    """
    n = 4
    w = F.shape[0] // n - 1
    M = S[:4].reshape((2, 2))
    code = accel_with(y, p, c, F[:n], M, S[4:6])
    if code != 0:
        return code
    J = F[n:]
    dd = S[6:8]
    dd[0], dd[1] = F[W1], F[W2]
    Er = S[8:16].reshape((2, 4))
    K.eom_jacobian(y[TH1 : TH2 + 1], y[W1 : W2 + 1], dd, p, Er)
    du = S[20:]
    torque_gradient(y, p, c, du, S[16:20])
    SM.fill(J, 0.0)
    J[TH1 * w + W1] = 1.0
    J[TH2 * w + W2] = 1.0
    for j in range(4):
        _rate_column(J, w, j, M, du[j] - Er[0, j], -du[j] - Er[1, j])
    return 0


@nb.njit(cache=True, nogil=True, inline="always")
def flow_parameters(y, p, c, F, S):
    """The parameter columns of J (width w > 4) after flow_state(y, p, c, F, S) returned 0."""
    n = 4
    w = F.shape[0] // n - 1
    J = F[n:]
    M = S[:4].reshape((2, 2))
    du = S[20:]
    torque_parameter_gradient(y, p, c, du)
    Ep = np.empty((2, NP))
    K.eom_parameter_jacobian(y[TH1 : TH2 + 1], y[W1 : W2 + 1], S[6:8], p, Ep)
    for k in range(NP):  # the impact parameters p[NP:] do not enter the flow
        _rate_column(J, w, n + k, M, du[4 + k] - Ep[0, k], -du[4 + k] - Ep[1, k])
    _rate_column(J, w, n + p.shape[0] + L.C_GAIN, M, du[4 + NP], -du[4 + NP])


def flow_jac(mode, t, y, p, c, F):
    """flow_jac of hybrid/layout.py, the state columns only (w = n; a wider F gets J all NaN)."""
    code = flow_state(y, p, c, F, np.empty(N_SCRATCH))
    if code == 0:
        V.state_only_flow(F, 4)
    return code


def flow_jac_wide(mode, t, y, p, c, F):
    """flow_jac of hybrid/layout.py with the parameter columns when F is wider than the state's."""
    S = np.empty(N_SCRATCH)
    code = flow_state(y, p, c, F, S)
    if code == 0 and F.shape[0] > 4 * (4 + 1):
        flow_parameters(y, p, c, F, S)
    return code


@nb.njit(cache=True, nogil=True, inline="always")
def jump_start(mode, y, p, G, D):
    """G and D zeroed; then the entry reset's identity (returns True) or the guard's theta gradient (False)."""
    w = G.shape[0]
    SM.fill(G, 0.0)
    SM.fill(D, 0.0)
    if mode == L.ENTRY:
        for i in range(4):
            D[i * w + i] = 1.0
        return True
    gg = np.empty(2)
    K.heel_strike_guard_gradient(y[TH1 : TH2 + 1].copy(), p, gg)
    G[TH1], G[TH2] = gg[0], gg[1]
    return False


@nb.njit(cache=True, nogil=True, inline="always")
def heel_strike_rows(D, w, Jh):
    """D's heel-strike rows from two_link's Jacobian Jh (the legs swap): the rates' rows, and Jh's energy row
    and impact-parameter columns when Jh has them (heel_strike_jac_wide)."""
    D[TH1 * w + TH2] = 1.0
    D[TH2 * w + TH1] = 1.0
    two_link.place_rows(D, w, Jh, ((W1, 0), (W2, 1), (4, 2)), (TH1, TH2, W1, W2), 4 + NP)


def jump_jac(mode, t, y, p, c, G, D):
    """jump_jac of hybrid/layout.py, the state columns only (w = n); D's energy row NaN (all of D if w > n)."""
    if not jump_start(mode, y, p, G, D):
        _, _, Jh = two_link.heel_strike_jac(y[TH1 : TH2 + 1].copy(), y[W1 : W2 + 1].copy(), p[NP:])
        heel_strike_rows(D, G.shape[0], Jh)
    V.state_only_jump(G, D, 4)
    return 0


def jump_jac_wide(mode, t, y, p, c, G, D):
    """jump_jac of hybrid/layout.py with the energy row, and the parameter columns when G is wider than the state."""
    w = G.shape[0]
    if jump_start(mode, y, p, G, D):
        return 0
    th = y[TH1 : TH2 + 1].copy()
    _, _, Jh = two_link.heel_strike_jac_wide(th, y[W1 : W2 + 1].copy(), p[NP:])
    heel_strike_rows(D, w, Jh)
    if w > 4:
        gp = np.empty(NP)
        K.heel_strike_guard_parameter_gradient(th, p, gp)
        SM.put(G, 4, gp)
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


def full_over_height(x, h, p):
    """Full state just after landing on a foothold raised by h [m]: the trailing foot's clearance is -h."""
    gam, lr = p[K.P_GAMMA], p[K.P_L] - p[K.P_R]
    c2 = math.cos(x[0] - gam) + h / lr
    if not (lr > 0 and -1.0 <= c2 <= 1.0):
        return np.full(4, np.nan)
    return np.array([x[0], gam - math.copysign(math.acos(c2), x[0] - gam), x[1], x[2]])


def height_rate(y, p):
    """d clearance/dt [m/s] of the swing foot at the state y (clearance = (l - R)(cos(theta1 - gamma) - cos(theta2 - gamma)))."""
    gam, lr = p[K.P_GAMMA], p[K.P_L] - p[K.P_R]
    return lr * (-math.sin(y[TH1] - gam) * y[W1] + math.sin(y[TH2] - gam) * y[W2])


# ------------------------------------------------------------------ description
SECTION_NAMES = ("theta1", "dtheta1", "dtheta2")  # just after heel-strike; theta2 = 2 gamma - theta1
GEOMETRY = StepGeometry("stance_foot", "swing_foot", two_leg_half_angle(TH1, TH2), (K.L_CONTACT_X, K.L_CONTACT_Z))
MAP_AXES = MapAxes(("R", 0.0, lambda p: 0.9 * p.l, 10), ("phi", 0.005, 0.03, 6))


def engine_vector(params, impact_params) -> np.ndarray:
    return np.concatenate([MODEL.vector(params), MODEL.vector(impact_params)])


def guesses(params, controller) -> list:
    """Post-impact section points (theta1+, dtheta1+, dtheta2+) near the compass gaits of Table I (rates in sqrt(g / l))."""
    return section_starts(params.gamma, TABLE_I_STARTS, params.g, params.l)


def anchors(params, controller) -> list:
    """Nearby walkers whose gaits the guesses find, to continue from (analysis/search.py)."""
    from semifoot_gen.controllers import UVPDW

    if controller.name == "uvpdw":
        return [(params.replace(R=min(0.3, params.l), gamma=0.0), UVPDW(phi=0.02, singular_threshold=controller.singular_threshold))]
    return [(params.replace(R=0.0), controller), (params.replace(R=0.0, gamma=math.radians(3.0)), controller)]


def walk_problems(params) -> list:
    if params.m == 0.0 and params.I == 0.0:
        return ["walking needs massive legs (m > 0 or I > 0): the stance dynamics and the heel-strike are singular otherwise"]
    return []


def _heel_strike(params, theta, dtheta):
    return two_link.heel_strike(params, theta, dtheta)


MODEL = HybridModel(
    name="compass",
    params_class=CompassParams,
    kernels=K,
    modes=("stance",),
    events=("heel_strike",),
    flow=Flow(rhs, guard, check, reset, to_full, to_section, output),
    variational=Variational(flow_jac, jump_jac, section_jac),
    wide_variational=Variational(flow_jac_wide, jump_jac_wide, section_jac),
    n_section=3,
    section_names=SECTION_NAMES,
    n_aux=5,
    statuses={L.FAILED: "integration_failed", L.STEP_LIMIT: "step_limit", L.NO_EVENT + 0: "no_heel_strike",
              L.ABORTED + L.ABORT_SINGULAR: "singular", L.CHECKED - L.CHECK_FELL: "fell"},
    engine_vector=engine_vector,
    impact_model=lambda params: params,
    guesses=guesses,
    anchors=anchors,
    walk_problems=walk_problems,
    foot_field="R",
    R_max=lambda params: params.l,
    geometry=GEOMETRY,
    map_axes=MAP_AXES,
    links=(("stance_foot", "hip"), ("hip", "swing_foot")),
    drawing=Drawing((STANCE, SWING), round_feet("R", ((STANCE, "stance_foot", 0), (SWING, "swing_foot", 1))),
                    ("hip", "stance_mass", "swing_mass")),
    capabilities={
        "heel_strike": _heel_strike,
        "contact_force": True,
        "clearance": True,
        "foothold_height": FootholdHeight(full_over_height, height_rate),
        **two_link.capabilities(lambda params: params, lambda params: params.l),
    },
    options=(FOOTHOLD_OPTION,),
    description="compass-like biped with semicircular feet (Fig. 1, Table I)",
    default=True,
)
