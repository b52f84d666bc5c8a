"""The kneed biped with semicircular feet (Sec. II-C, Fig. 2) as a hybrid model.

Two modes per step, from the state just after a heel-strike (knee straight, free):

0. free knee: eq. (7), M ddtheta + C dtheta + g = S u_H, S = [1, -1, 0],
   state [th1, th2, th3, dth1, dth2, dth3].  Event: knee-strike, the knee
   angle th3 - th2 (> 0 while bent) crossing from > 0 to <= 0.  Checks: a
   link past the horizontal ("fell"); the swing sole below the ground
   (clearance < -scuff_tol, kernel ``swing_clearance``): "foot_scuffs", or
   "knee_never_extends" if the swing leg is already ahead (th1 - th2 >
   2 min_alpha: the foot lands with the knee bent); no knee-strike within
   t_max: "knee_never_extends".  If the knee would be pushed into
   hyperextension at the start (th3 = th2, dth3 = dth2, ddth3 < ddth2) the
   phase has zero length (reset flag INSTANT): the knee stays locked.
1. locked knee: the same equations with th3 = th2, dth3 = dth2 imposed
   (S_k^T M S_k w' = S_k^T (S u_H - C dtheta - g), S_k = knee_lock_map), which
   is the compass model of :meth:`KneedParams.heel_strike_params` (the tests
   check the reduction).  Event: heel-strike, 2 gamma - th1 - th2 crossing
   downwards while th1 - th2 > 2 min_alpha.  Check: the straight leg scuffing
   at mid-stance before the guard is armed: "foot_scuffs".

Resets: the knee-strike (impact/knee_strike.py; a negative clearance at that
instant: "foot_scuffs") and the two-link heel-strike of Sec. III with the leg
inertia I1 (the impact parameters: second part of the engine vector); the
legs swap and the new swing knee is free but straight, th3+ = th2+.

``allow_scuff=True`` (a model option) records scuffs and walks on through
the ground instead of stopping: Fig. 4 needs the clearance curve of gaits
that lose clearance.  It is never the default.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from semifoot_gen._kernels import compass as KC
from semifoot_gen._kernels import kneed as K
from semifoot_gen.errors import InputError
from semifoot_gen.hybrid import layout as L
from semifoot_gen.hybrid import small as SM
from semifoot_gen.impact import knee as ks
from semifoot_gen.impact import two_link
from semifoot_gen.impact.two_link import heel_strike_core
from semifoot_gen.kneed_params import KneedParams
from semifoot_gen.models.base import HybridModel, ModelOption
from semifoot_gen.models.registry import register

NP = K.N_PARAMS  # the engine vector is [params (NP), two-link impact params (KC.N_PARAMS)]
FREE, LOCKED = 0, 1
HALF_PI = 0.5 * math.pi
TH1, TH2, TH3 = K.X_THETA1, K.X_THETA2, K.X_THETA3
W1, W2, W3 = K.X_DTHETA1, K.X_DTHETA2, K.X_DTHETA3
C_SCUFF_TOL, C_ALLOW = L.C_MODEL, L.C_MODEL + 1
CHECK_SCUFF, CHECK_LANDED = -2, -3
RESET_SCUFF, RESET_SINGULAR = -1, -2


@nb.njit(cache=True, nogil=True, inline="always")
def hip_torque(y, p, c):
    """u_H [N m]: 0 (passive) or eq. (4) with the kneed CoM; NaN where |dtheta_H| < the threshold."""
    if c[L.C_KIND] == L.KIND_PASSIVE:
        return 0.0
    if c[L.C_KIND] == L.KIND_TORQUE:
        return c[L.C_GAIN]
    dthH = y[W1] - y[W2]
    if abs(dthH) < c[L.C_SINGULAR]:
        return math.nan
    return c[L.C_GAIN] * K.com_x_dot(y[TH1 : TH3 + 1], y[W1 : W3 + 1], p) / dthH


@nb.njit(cache=True, nogil=True, inline="always")
def _solve3(M, r, out):
    """out = M^-1 r for a symmetric positive definite 3 x 3 M (Cramer)."""
    a, b, c = M[0, 0], M[0, 1], M[0, 2]
    d, e, f = M[1, 1], M[1, 2], M[2, 2]
    A = d * f - e * e
    B = c * e - b * f
    C = b * e - c * d
    det = a * A + b * B + c * C
    D = a * f - c * c
    E = b * c - a * e
    F = a * d - b * b
    out[0] = (A * r[0] + B * r[1] + C * r[2]) / det
    out[1] = (B * r[0] + D * r[1] + E * r[2]) / det
    out[2] = (C * r[0] + E * r[1] + F * r[2]) / det


@nb.njit(cache=True, nogil=True)
def accel(mode, y, p, c, dy):
    """dy of the free (3 dof) or locked (th3 = th2 imposed) phase; 0 or layout.ABORT_SINGULAR."""
    M = np.empty((3, 3))
    b = np.empty(3)
    K.mass_matrix(y[TH1 : TH3 + 1], p, M)
    K.bias(y[TH1 : TH3 + 1], y[W1 : W3 + 1], p, b)
    u = hip_torque(y, p, c)
    if not math.isfinite(u):
        return L.ABORT_SINGULAR
    dy[TH1] = y[W1]
    dy[TH2] = y[W2]
    dy[TH3] = y[W3]
    if mode == FREE:
        r = np.empty(3)
        r[0] = u - b[0]
        r[1] = -u - b[1]
        r[2] = -b[2]
        acc = np.empty(3)
        _solve3(M, r, acc)
        dy[W1], dy[W2], dy[W3] = acc[0], acc[1], acc[2]
        return 0
    a00 = M[0, 0]
    a01 = M[0, 1] + M[0, 2]
    a11 = M[1, 1] + 2.0 * M[1, 2] + M[2, 2]
    r0 = u - b[0]
    r1 = -u - b[1] - b[2]
    det = a00 * a11 - a01 * a01
    dy[W1] = (a11 * r0 - a01 * r1) / det
    dy[W2] = (a00 * r1 - a01 * r0) / det
    dy[W3] = dy[W2]
    return 0


@nb.cfunc(L.RHS_SIG, cache=True)
def rhs(mode, t, y, p, c, dy):
    return accel(mode, y, p, c, dy)


@nb.cfunc(L.GUARD_SIG, cache=True)
def guard(mode, t, y, p, c):
    if mode == FREE:
        return y[TH3] - y[TH2]
    return 2.0 * p[K.P_GAMMA] - y[TH1] - y[TH2]


@nb.cfunc(L.CHECK_SIG, cache=True)
def check(mode, t, y, p, c):
    gam = p[K.P_GAMMA]
    if abs(y[TH1] - gam) >= HALF_PI or abs(y[TH2] - gam) >= HALF_PI or abs(y[TH3] - gam) >= HALF_PI:
        return L.CHECK_FELL
    ahead = y[TH1] - y[TH2] > 2.0 * c[L.C_MIN_ALPHA]
    if mode == FREE:
        if K.swing_clearance(y[TH1 : TH3 + 1], p) < -c[C_SCUFF_TOL]:
            if ahead:
                return CHECK_LANDED
            if c[C_ALLOW] == 0.0:
                return CHECK_SCUFF
        return 1
    if ahead:
        return 1
    if c[C_ALLOW] == 0.0 and K.swing_clearance(y[TH1 : TH3 + 1], p) < -c[C_SCUFF_TOL]:
        return CHECK_SCUFF
    return 0


@nb.njit(cache=True, nogil=True, inline="always")
def _next_free(y, p, c):
    """FREE, or FREE | INSTANT when the straight knee would be pushed into hyperextension; < 0 if singular."""
    if y[TH3] != y[TH2] or y[W3] != y[W2]:
        return FREE
    dy = np.empty(6)
    if accel(FREE, y, p, c, dy) != 0:
        return RESET_SINGULAR
    return FREE | L.INSTANT if dy[W3] - dy[W2] < 0.0 else FREE


@nb.cfunc(L.RESET_SIG, cache=True)
def reset(mode, t, y, p, c, y_new, aux):
    if mode == L.ENTRY:
        SM.put(y_new, 0, y)
        return _next_free(y_new, p, c)
    if mode == FREE:
        th = y[TH1 : TH3 + 1].copy()
        th[2] = th[1]
        w, dE, lam = ks.knee_strike_core(th, y[W1 : W3 + 1].copy(), p[:NP])
        y_new[TH1], y_new[TH2], y_new[TH3] = th[0], th[1], th[1]
        y_new[W1], y_new[W2], y_new[W3] = w[0], w[1], w[1]
        aux[0] = dE
        aux[1] = lam
        if K.swing_clearance(th, p) < -c[C_SCUFF_TOL]:
            if c[C_ALLOW] == 0.0 or th[0] - th[1] > 2.0 * c[L.C_MIN_ALPHA]:
                return RESET_SCUFF
        return LOCKED
    thm = y[TH1 : TH2 + 1].copy()
    dthm = y[W1 : W2 + 1].copy()
    dthp, dE, lam = heel_strike_core(thm, dthm, p[NP:])
    y_new[TH1], y_new[TH2], y_new[TH3] = thm[1], thm[0], thm[0]
    y_new[W1], y_new[W2], y_new[W3] = dthp[0], dthp[1], dthp[1]
    aux[0] = dE
    SM.put(aux, 1, lam)
    nxt = _next_free(y_new, p, c)
    return nxt if nxt < 0 else nxt | L.STEP_END


@nb.cfunc(L.SECTION_SIG, cache=True)
def to_full(x, p, y):
    th2 = 2.0 * p[K.P_GAMMA] - x[0]
    y[TH1], y[TH2], y[TH3] = x[0], th2, th2
    y[W1], y[W2], y[W3] = x[1], x[2], x[2]
    return 0


@nb.cfunc(L.SECTION_SIG, cache=True)
def to_section(y, p, x):
    x[0] = y[TH1]
    x[1] = y[W1]
    x[2] = y[W2]
    return 0


@nb.cfunc(L.OUTPUT_SIG, cache=True)
def output(mode, t, y, p, c, out):
    th = y[TH1 : TH3 + 1]
    out[L.OUT_U] = hip_torque(y, p, c)
    out[L.OUT_E] = K.energy(th, y[W1 : W3 + 1], p)
    out[L.OUT_X] = K.com_x(th, p)
    out[L.OUT_Z] = K.com_z(th, p)
    out[L.OUT_CLEARANCE] = K.swing_clearance(th, p)
    return 0


# ------------------------------------------------------------------ description
def engine_vector(params, impact_params) -> np.ndarray:
    hp = impact_params.heel_strike_params()
    return np.concatenate([MODEL.vector(params), np.array([getattr(hp, f) for f in KC.PARAM_FIELDS], float)])


def guesses(params, controller) -> list:
    g = params.gamma
    return [np.array([g - a, w1, w2]) for a, w1, w2 in
            ((0.25, 1.2, 0.0), (0.25, 1.0, 0.4), (0.2, 1.0, 0.0), (0.3, 1.2, -0.4), (0.16, 0.9, 0.0))]


def anchors(params, controller) -> list:
    from semifoot_gen.controllers import UVPDW

    if controller.name == "uvpdw":
        return [(params.replace(R=min(0.4, params.l3), gamma=0.0), UVPDW(phi=0.015, singular_threshold=controller.singular_threshold))]
    return [(params.replace(R=min(0.4, params.l3)), controller)]


def _scuff_tol(v) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float, np.floating)) or not (math.isfinite(v) and v >= 0):
        raise InputError(f"scuff_tol={v!r} must be a finite number >= 0 m")
    return float(v)


def _allow(v) -> float:
    if not isinstance(v, (bool, np.bool_)):
        raise InputError(f"allow_scuff={v!r} must be True or False")
    return 1.0 if v else 0.0


def _check_state(y) -> None:
    if y[TH3] - y[TH2] < 0.0:
        raise InputError(f"state0 has a hyperextended knee: theta3 - theta2 = {y[TH3] - y[TH2]:.3g} rad < 0")


MODEL = HybridModel(
    name="kneed",
    params_class=KneedParams,
    kernels=K,
    modes=("free_knee", "locked_knee"),
    events=("knee_strike", "heel_strike"),
    funcs=(rhs, guard, check, reset, to_full, to_section, output),
    n_section=3,
    n_aux=5,
    statuses={L.FAILED: "integration_failed", L.STEP_LIMIT: "step_limit",
              L.NO_EVENT + FREE: "knee_never_extends", L.NO_EVENT + LOCKED: "no_heel_strike",
              L.ABORTED + L.ABORT_SINGULAR: "singular", L.CHECKED - L.CHECK_FELL: "fell",
              L.CHECKED - CHECK_SCUFF: "foot_scuffs", L.CHECKED - CHECK_LANDED: "knee_never_extends",
              L.RESET_FAILED - RESET_SCUFF: "foot_scuffs", L.RESET_FAILED - RESET_SINGULAR: "singular"},
    engine_vector=engine_vector,
    impact_model=lambda params: params.heel_strike_params(),
    guesses=guesses,
    anchors=anchors,
    options=(ModelOption("scuff_tol", 1e-9, "depth [m] below the ground at which the swing sole scuffs", _scuff_tol),
             ModelOption("allow_scuff", False, "walk on through scuffs (recorded) instead of stopping", _allow)),
    check_state=_check_state,
    R_max=lambda params: params.l3,
    links=(("stance_foot", "stance_knee"), ("stance_knee", "hip"), ("hip", "swing_knee"), ("swing_knee", "swing_foot")),
    capabilities={
        "heel_strike": ks.kneed_heel_strike,
        "knee_strike": ks.knee_strike,
        "contact_force": True,
        "clearance": True,
        **two_link.capabilities(lambda params: params.heel_strike_params(), lambda params: params.l3),
    },
    description="kneed biped with semicircular feet (Fig. 2)",
)
register(MODEL)
