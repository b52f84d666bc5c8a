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

Resets: the knee-strike (knee_strike.py; a negative clearance at that
instant: "foot_scuffs") and the two-link heel-strike of Sec. III with the leg
inertia I1 (the impact parameters: second part of the engine vector); the
legs swap and the new swing knee is free but straight, th3+ = th2+.

``allow_scuff=True`` (a model option) records scuffs and walks on through
the ground instead of stopping: Fig. 4 needs the clearance curve of gaits
that lose clearance.  It is never the default.

The flow core (hip torque, accelerations) is in flow.py; the exact
derivatives (``variational``: flow, event and section Jacobians, from the
derivation's derivative kernels) in jac.py.
"""

from __future__ import annotations

import math

import numpy as np

from semifoot_gen.models.kneed.kernels import K
from semifoot_gen.errors import InputError
from semifoot_gen.hybrid import layout as L
from semifoot_gen.hybrid import small as SM
from semifoot_gen.models.kneed import knee_strike as ks
from semifoot_gen.models.compass import impact as two_link
from semifoot_gen.models.compass.impact import heel_strike_core
from semifoot_gen.models.kneed.params import KneedParams
from semifoot_gen.models.drawing import STANCE, SWING, Drawing, round_feet
from semifoot_gen.models.kneed.flow import (  # noqa: F401  (hip_torque, accel: part of this model's API)
    FREE, LOCKED, NP, RESET_SINGULAR, TH1, TH2, TH3, W1, W2, W3, accel, hip_torque, next_free,
)
from semifoot_gen.models.kneed.jac import flow_jac, flow_jac_wide, jump_jac, jump_jac_wide, section_jac
from semifoot_gen.models._starts import section_starts
from semifoot_gen.models.base import Flow, HybridModel, MapAxes, ModelOption, StepGeometry, Variational, two_leg_half_angle

HALF_PI = 0.5 * math.pi
C_SCUFF_TOL, C_ALLOW = L.C_MODEL, L.C_MODEL + 1
CHECK_SCUFF, CHECK_LANDED = -2, -3
RESET_SCUFF = -1


def rhs(mode, t, y, p, c, dy):
    return accel(mode, y, p, c, dy)


def guard(mode, t, y, p, c):
    if mode == FREE:
        return y[TH3] - y[TH2]
    return 2.0 * p[K.P_GAMMA] - y[TH1] - y[TH2]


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


def reset(mode, t, y, p, c, y_new, aux):
    if mode == L.ENTRY:
        SM.put(y_new, 0, y)
        return next_free(y_new, p, c)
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
    nxt = next_free(y_new, p, c)
    return nxt if nxt < 0 else nxt | L.STEP_END


def to_full(x, p, y):
    th2 = 2.0 * p[K.P_GAMMA] - x[0]
    y[TH1], y[TH2], y[TH3] = x[0], th2, th2
    y[W1], y[W2], y[W3] = x[1], x[2], x[2]
    return 0


def to_section(y, p, x):
    x[0] = y[TH1]
    x[1] = y[W1]
    x[2] = y[W2]
    return 0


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
    return np.concatenate([MODEL.vector(params), hp.vector()])


def guesses(params, controller) -> list:
    """Post-impact section points (theta1+, dtheta1+, dtheta2+) near the kneed gaits (rates in sqrt(g / l1))."""
    return section_starts(params.gamma, ((0.25, 1.2, 0.0), (0.25, 1.0, 0.4), (0.2, 1.0, 0.0), (0.3, 1.2, -0.4),
                                         (0.16, 0.9, 0.0)), params.g, params.l1)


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
    flow=Flow(rhs, guard, check, reset, to_full, to_section, output),
    variational=Variational(flow_jac, jump_jac, section_jac),
    wide_variational=Variational(flow_jac_wide, jump_jac_wide, section_jac),
    n_section=3,
    section_names=("theta1", "dtheta1", "dtheta2"),  # just after heel-strike: theta2 = 2 gamma - theta1, knee straight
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
    foot_field="R",
    R_max=lambda params: params.l3,
    # the heel-strike's impulse record is the two-link model's lambda_I (hip X, Z, contact X, Z)
    geometry=StepGeometry("stance_foot", "swing_foot", two_leg_half_angle(TH1, TH2), (2, 3)),
    map_axes=MapAxes(("R", 0.0, lambda p: 0.9 * p.l3, 10), ("phi", 0.005, 0.03, 6)),
    links=(("stance_foot", "stance_knee"), ("stance_knee", "hip"), ("hip", "swing_knee"), ("swing_knee", "swing_foot")),
    drawing=Drawing((STANCE, STANCE, SWING, SWING), round_feet("R", ((STANCE, "stance_foot", 0), (SWING, "swing_foot", 2))),
                    ("hip", "stance_mass", "thigh_mass", "shank_mass")),
    capabilities={
        "heel_strike": ks.kneed_heel_strike,
        "knee_strike": ks.knee_strike,
        "contact_force": True,
        "clearance": True,
        **two_link.capabilities(lambda params: params.heel_strike_params(), lambda params: params.l3),
    },
    exports={"KneeStrike": ks.KneeStrike},
    description="kneed biped with semicircular feet (Fig. 2)",
)
