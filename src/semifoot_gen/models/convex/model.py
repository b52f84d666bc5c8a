"""The compass biped with general convex feet as a hybrid model.

Modes (stance leg 1; psi1 = theta1 - gamma its tilt from the slope normal):

0. rolling: the stance sole rolls on s(psi1) (generated kernels mass_matrix, bias);
1. toe_pivot: psi1 reached psi_toe, the leg turns about its toe end s(psi_toe) as a point foot;
2. heel_pivot: psi1 < psi_heel (the foot landed on its heel end), the leg turns about s(psi_heel).

Every mode has one guard, the minimum of its components:

* the sole end switches (zero-jump resets, angles and rates continuous, recorded
  as events "toe_pivot" (rolling -> 1), "heel_pivot" (rolling -> 2) and
  "sole_roll" (1 or 2 -> rolling)): psi_toe - psi1 and psi1 - psi_heel while
  rolling, psi1 - psi_toe in mode 1, psi_heel - psi1 in mode 2;
* the heel-strike: the swing sole's clearance (swing_clearance_finite, the
  stance leg on s(c1)) divided by 2 sin(theta_H / 2) > 0, so the mid-stance
  root theta_H = 0 is gone; armed while theta_H = theta1 - theta2 > 2 min_alpha
  (else this component is +1).  Offset arcs: zero on theta1 + theta2 =
  2 gamma + 2 delta, tan delta = e / (l - rho0).

The arming sits in the guard, so ``check`` only stops falls (|theta_i - gamma|
>= pi/2).  Where the clearance is already negative when the guard arms (the
swing foot passes through the ground at mid-stance, as in every compass gait;
offset arcs with e < 0 do it past the arming angle) the guard jumps from +1 to
< 0: the reset sees it (reduced clearance < -1e-9 m, no real contact) and
records a zero-jump "guard_armed" event (code 6); the next phase starts
below zero, so only the later downward crossing is the heel-strike (the
compass model's semantics).

Reset of the heel-strike: impact.py (eqs. 10-15 at the actual
configuration; the second half of the engine vector holds the impact
parameters); the legs swap; the aux record is [Delta E, lambda_I (4),
contact code (0 sole, 1 heel end, 2 toe end)]; switch events record their
code 3 (toe_pivot), 4 (heel_pivot), 5 (sole_roll).  Section: just after the
heel-strike, on the guard: x = (theta1+, dtheta1+, dtheta2+), theta2+ from
impact.py: solve_theta2.

The stance dynamics and the guard components are in flow.py,
shared with the exact derivatives (flow_jac, jump_jac, section_jac of
hybrid/layout.py) in jac.py.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from semifoot_gen.models.convex.kernels import K
from semifoot_gen.models.convex.params import ConvexFootParams
from semifoot_gen.hybrid import layout as L
from semifoot_gen.hybrid import small as SM
from semifoot_gen.models.convex import impact as IC
from semifoot_gen.models.convex import info as INFO
from semifoot_gen.models.convex.flow import (  # noqa: F401  (the model's names, shared with jac)
    BELOW_TOL, EV_ARMED, EV_HEEL, EV_ROLL, EV_TOE, HALF_PI, HEEL, NP, ROLLING, TH1, TH2, TOE, W1, W2,
    accel, contact_of, hip_torque, mode_of, strike_gap, switch_gap,
)
from semifoot_gen.models.convex.jac import (
    flow_jac, flow_jac_wide, jump_jac, jump_jac_wide, section_jac, section_jac_wide,
)
from semifoot_gen.models.base import Flow, HybridModel, MapAxes, StepGeometry, Variational, two_leg_half_angle
from semifoot_gen.models.drawing import Drawing


def rhs(mode, t, y, p, c, dy):
    return accel(mode, y, p, c, dy)


def guard(mode, t, y, p, c):
    return min(switch_gap(mode, y, p), strike_gap(mode, y, p, c))


def check(mode, t, y, p, c):
    gam = p[K.P_GAMMA]
    if abs(y[TH1] - gam) >= HALF_PI or abs(y[TH2] - gam) >= HALF_PI:
        return L.CHECK_FELL
    return 1


@nb.njit(cache=True, nogil=True)
def _switch(mode, y, p, y_new, aux):
    SM.put(y_new, 0, y)
    if mode != ROLLING:
        aux[5] = EV_ROLL
        return ROLLING
    psi = y[TH1] - p[K.P_GAMMA]
    if p[K.P_PSI_TOE] - psi < psi - p[K.P_PSI_HEEL]:
        aux[5] = EV_TOE
        return TOE
    aux[5] = EV_HEEL
    return HEEL


def reset(mode, t, y, p, c, y_new, aux):
    if mode == L.ENTRY:
        SM.put(y_new, 0, y)
        return mode_of(y_new, p)
    sg = strike_gap(mode, y, p, c)
    if switch_gap(mode, y, p) < sg:
        return _switch(mode, y, p, y_new, aux)
    if sg < -BELOW_TOL:
        SM.put(y_new, 0, y)
        aux[5] = EV_ARMED
        return mode
    th = y[TH1 : TH2 + 1].copy()
    dth = y[W1 : W2 + 1].copy()
    pi = p[NP:]
    dthp, dE, lam = IC.impact_core(th, dth, contact_of(mode, y, pi), pi)
    y_new[TH1] = th[1]
    y_new[TH2] = th[0]
    y_new[W1] = dthp[0]
    y_new[W2] = dthp[1]
    aux[0] = dE
    SM.put(aux, 1, lam)
    aux[5] = IC.contact_code(th[1] - p[K.P_GAMMA], p)
    return mode_of(y_new, p) | L.STEP_END


def to_full(x, p, y):
    y[TH1] = x[0]
    y[TH2] = IC.solve_theta2(x[0], p)
    y[W1] = x[1]
    y[W2] = x[2]
    return 0 if math.isfinite(y[TH2]) else 1


def to_section(y, p, x):
    x[0] = y[TH1]
    x[1] = y[W1]
    x[2] = y[W2]
    return 0


def output(mode, t, y, p, c, out):
    th, w = y[TH1 : TH2 + 1], y[W1 : W2 + 1]
    c1 = contact_of(mode, y, p)
    out[L.OUT_U] = hip_torque(mode, y, p, c)
    if mode == ROLLING:
        out[L.OUT_E] = K.energy(th, w, p)
        out[L.OUT_X] = K.com_x(th, p)
        out[L.OUT_Z] = K.com_z(th, p)
    else:
        out[L.OUT_E] = K.energy_pivot(th, w, c1, p)
        out[L.OUT_X] = K.com_x_pivot(th, c1, p)
        out[L.OUT_Z] = K.com_z_pivot(th, c1, p)
    out[L.OUT_CLEARANCE] = K.swing_clearance_finite(th, c1, p)
    return 0


def _sole_outlines(theta, points, params, names):
    from semifoot_gen.models.convex.sole_figure import sole_outlines

    return sole_outlines(theta, points, params, names)


def event_kind(mode, code) -> str:
    """Name of the event of a record (its mode and aux[5] code)."""
    return {EV_TOE: "toe_pivot", EV_HEEL: "heel_pivot", EV_ROLL: "sole_roll", EV_ARMED: "guard_armed"}.get(int(code), "heel_strike")


MODEL = HybridModel(
    name="convex",
    params_class=ConvexFootParams,
    kernels=K,
    modes=("rolling", "toe_pivot", "heel_pivot"),
    events=("heel_strike", "heel_strike", "heel_strike"),
    flow=Flow(rhs, guard, check, reset, to_full, to_section, output),
    n_section=3,
    section_names=("theta1", "dtheta1", "dtheta2"),
    n_aux=6,
    statuses={L.FAILED: "integration_failed", L.STEP_LIMIT: "step_limit", L.NO_EVENT + ROLLING: "no_heel_strike",
              L.NO_EVENT + TOE: "no_heel_strike", L.NO_EVENT + HEEL: "no_heel_strike",
              L.ABORTED + L.ABORT_SINGULAR: "singular", L.CHECKED - L.CHECK_FELL: "fell"},
    engine_vector=lambda params, impact_params: np.concatenate([params.vector(), impact_params.vector()]),
    impact_model=lambda params: params,
    guesses=INFO.guesses,
    anchors=INFO.anchors,
    walk_problems=INFO.walk_problems,
    foot_field="rho0",
    R_max=lambda params: params.l,
    # lambda_I in the two-link order: hip X, Z, contact X, Z
    geometry=StepGeometry("stance_foot", "swing_foot", two_leg_half_angle(TH1, TH2), (2, 3)),
    map_axes=MapAxes(("rho0", 0.0, lambda p: 0.9 * p.l, 10), ("phi", 0.005, 0.03, 6)),
    links=(("stance_foot", "hip"), ("hip", "swing_foot")),
    drawing=Drawing((None, None), _sole_outlines, ("hip", "stance_mass", "swing_mass")),
    capabilities=INFO.capabilities(),
    event_kind=event_kind,
    landmarks=INFO.landmarks,
    description="compass biped with general convex feet: offset arcs, variable curvature, finite soles",
    variational=Variational(flow_jac, jump_jac, section_jac),
    wide_variational=Variational(flow_jac_wide, jump_jac_wide, section_jac_wide),
)
