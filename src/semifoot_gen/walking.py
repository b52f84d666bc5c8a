"""Hybrid simulation of the compass walker: stance phases, heel-strikes, statuses.

Stance phase: eq. (1), M ddtheta + C dtheta + g = S u_H, integrated by the
generic DOP853 core of integrate.py through the cfuncs below.

Heel-strike guard.  The swing foot circle touches the slope when its centre
is at height R over it, i.e. (for R < l) when

    clearance = (l - R) (cos(theta1 - gamma) - cos(theta2 - gamma))
              = 2 (l - R) sin(gamma - (theta1 + theta2)/2) sin(theta_H / 2) = 0,

theta_H = theta1 - theta2 (kernel ``swing_clearance``).  It vanishes both at
theta_H = 0 (legs side by side: mid-stance foot scuffing, ignored, as in every
compass-gait study) and on theta1 + theta2 = 2 gamma (legs symmetric about the
slope normal: heel-strike).  The rule used here: the guard

    e(theta) = 2 gamma - theta1 - theta2

must cross from > 0 to <= 0 (swing foot coming down onto the ground) while the
event is *armed*, i.e. while the swing leg is ahead of the stance leg by more
than the threshold, theta_H > 2 min_alpha (default min_alpha = 0.01 rad).  The
guard does not depend on R, so it also serves R = l, where the foot centres sit
at the hip and the clearance kernel is identically zero.

Falls: a run stops with status "fell" when a leg passes the horizontal of the
slope, |theta_i - gamma| >= pi/2 (for the stance leg: the hip drops below the
stance foot centre).

After the event the heel-strike map of impact.py (eqs. 10-15) gives the new
rates; the legs swap: theta+ = [theta2-, theta1-].
"""

from __future__ import annotations

import dataclasses
import math

import numba as nb
import numpy as np

from semifoot_gen import _checks
from semifoot_gen._kernels import compass as K
from semifoot_gen.controllers import controller_vector
from semifoot_gen.errors import InputError, ParameterError, WalkingError
from semifoot_gen.impact import heel_strike_core
from semifoot_gen.integrate import (
    ABORT,
    CHECK,
    CHECK_SIG,
    EVENT,
    EVENT_SIG,
    RHS_SIG,
    T_MAX,
    integrate_event,
)
from semifoot_gen.params import CompassParams

# Statuses (integers in arrays, names for people).
WALKED, FELL, NO_STRIKE, SINGULAR, FAILED = 0, 1, 2, 3, 4
STATUS_NAMES = ("walked", "fell", "no_heel_strike", "singular", "integration_failed")
HALF_PI = 0.5 * math.pi
RHS_SINGULAR = 1  # rhs abort code: the UVPDW law is singular (|dtheta_H| small)
CHECK_FELL = -1


# ------------------------------------------------------------------ cfuncs
@nb.njit(cache=True, nogil=True)
def compass_accel(y, p, c, dy):
    """dy = f(y) of eq. (1) with the controller c; returns 0 or RHS_SINGULAR."""
    th = y[0:2]
    dth = y[2:4]
    M = np.empty((2, 2))
    b = np.empty(2)
    K.mass_matrix(th, p, M)
    K.bias(th, dth, p, b)
    u = hip_torque(y, p, c)
    if not math.isfinite(u):
        return RHS_SINGULAR
    r0 = u - b[0]
    r1 = -u - b[1]
    det = M[0, 0] * M[1, 1] - M[0, 1] * M[1, 0]
    dy[0] = y[2]
    dy[1] = y[3]
    dy[2] = (M[1, 1] * r0 - M[0, 1] * r1) / det
    dy[3] = (M[0, 0] * r1 - M[1, 0] * r0) / det
    return 0


@nb.njit(cache=True, nogil=True)
def hip_torque(y, p, c):
    """u_H [N m]: 0 (passive) or eq. (4); NaN where |dtheta_H| < c[2] (singular)."""
    if c[0] == 0.0:
        return 0.0
    dthH = y[2] - y[3]
    if abs(dthH) < c[2]:
        return math.nan
    return c[1] * K.com_x_dot(y[0:2], y[2:4], p) / dthH


@nb.cfunc(RHS_SIG, cache=True)
def compass_rhs(t, y, p, c, dy):
    return compass_accel(y, p, c, dy)


@nb.cfunc(EVENT_SIG, cache=True)
def compass_event(t, y, p, c):
    return 2.0 * p[6] - y[0] - y[1]


@nb.cfunc(CHECK_SIG, cache=True)
def compass_check(t, y, p, c):
    if abs(y[0] - p[6]) >= HALF_PI or abs(y[1] - p[6]) >= HALF_PI:
        return CHECK_FELL
    return 1 if y[0] - y[1] > 2.0 * c[3] else 0


# ------------------------------------------------------------------ hybrid loop
@nb.njit(cache=True, nogil=True)
def _status_of(outcome, code):
    if outcome == EVENT:
        return WALKED
    if outcome == T_MAX:
        return NO_STRIKE
    if outcome == ABORT:
        return SINGULAR if code == RHS_SINGULAR else FAILED
    if outcome == CHECK:
        return FELL
    return FAILED


@nb.njit(cache=True, nogil=True)
def walk_core(rhs, event, check, y0, p, pimp, c, steps, t_max, rtol, atol, h_max, record):
    """Up to ``steps`` stance phases + heel-strikes from post-impact state y0.

    Returns (status, n_steps, T, Y, seg, imp) with T, Y the recorded samples
    (only the phase ends when not ``record``), seg the step index of each
    sample and imp[k] = [t, th1-, th2-, dth1-, dth2-, dth1+, dth2+, dE, lam0..3].
    """
    n = y0.shape[0]
    y = y0.copy()
    t = 0.0
    cap = 1024 if record else 2 * steps + 2
    T = np.empty(cap)
    Y = np.empty((cap, n))
    seg = np.empty(cap, dtype=np.int64)
    imp = np.empty((steps, 12))
    nrec = 0
    status = WALKED
    k = 0
    if check(t, y, p, c) < 0:
        T[0] = t
        Y[0] = y
        seg[0] = 0
        return FELL, 0, T[:1], Y[:1], seg[:1], imp[:0]
    while k < steps:
        out, code, t_end, y_end, ts, ys, m, _ = integrate_event(
            rhs, event, check, t, y, p, c, t + t_max, rtol, atol, h_max, record
        )
        if nrec + m > T.shape[0]:
            new = max(2 * T.shape[0], nrec + m)
            T2 = np.empty(new)
            Y2 = np.empty((new, n))
            s2 = np.empty(new, dtype=np.int64)
            T2[:nrec] = T[:nrec]
            Y2[:nrec] = Y[:nrec]
            s2[:nrec] = seg[:nrec]
            T, Y, seg = T2, Y2, s2
        for i in range(m):
            T[nrec + i] = ts[i]
            Y[nrec + i] = ys[i]
            seg[nrec + i] = k
        nrec += m
        status = _status_of(out, code)
        if status != WALKED:
            break
        th = np.array([y_end[0], y_end[1]])
        dth = np.array([y_end[2], y_end[3]])
        dthp, dE, lam = heel_strike_core(th, dth, pimp)
        imp[k, 0] = t_end
        imp[k, 1:5] = y_end
        imp[k, 5] = dthp[0]
        imp[k, 6] = dthp[1]
        imp[k, 7] = dE
        imp[k, 8:12] = lam
        y = np.array([th[1], th[0], dthp[0], dthp[1]])
        t = t_end
        k += 1
        ok = True
        for i in range(n):
            if not math.isfinite(y[i]):
                ok = False
        if not ok:
            status = FAILED
            break
    if status == WALKED and record:
        # the final post-impact state opens the (unwalked) next step
        if nrec == T.shape[0]:
            T = np.append(T, 0.0)
            Y = np.vstack((Y, np.zeros((1, n))))
            seg = np.append(seg, 0)
        T[nrec] = t
        Y[nrec] = y
        seg[nrec] = k
        nrec += 1
    return status, k, T[:nrec], Y[:nrec], seg[:nrec], imp[:k]


@nb.njit(cache=True, nogil=True)
def _outputs(Y, seg, p, c, off):
    """u_H, E and X_g per sample; off[k] = world (X, Z) of step k's stance frame origin."""
    n = Y.shape[0]
    u = np.empty(n)
    E = np.empty(n)
    X = np.empty(n)
    Mg = (p[0] + 2.0 * p[1]) * p[5]
    for i in range(n):
        th = Y[i, 0:2]
        dth = Y[i, 2:4]
        u[i] = hip_torque(Y[i], p, c)
        E[i] = K.energy(th, dth, p) + Mg * off[seg[i], 1]
        X[i] = K.com_x(th, p) + off[seg[i], 0]
    return u, E, X


# ------------------------------------------------------------------ public API
@dataclasses.dataclass(frozen=True)
class Impacts:
    """Heel-strikes of a run, one row per step (legs swapped after each)."""

    t: np.ndarray  # time of the heel-strike [s]
    theta_minus: np.ndarray  # (k, 2) pre-impact angles [rad]
    dtheta_minus: np.ndarray  # (k, 2) pre-impact rates [rad/s]
    dtheta_plus: np.ndarray  # (k, 2) post-impact rates, legs swapped [rad/s]
    energy_change: np.ndarray  # Delta E_hs of eq. (12) [J], <= 0
    impulse: np.ndarray  # (k, 4) lambda_I of eq. (13) [N s]

    @property
    def alpha(self) -> np.ndarray:
        """Half inter-leg angle at each impact, eq. (19) [rad]."""
        return 0.5 * (self.theta_minus[:, 0] - self.theta_minus[:, 1])

    def ground_impulse(self, gamma: float) -> np.ndarray:
        """(k, 2) impulse of the ground on the landing foot [N s]: [along the slope, normal to it].

        The impulsive force is -J_I^T lambda_I (eq. 10); its ground part acts on
        the landing foot centre (rows 3-4 of J_I).  The model is consistent only
        while the normal part is > 0 (the ground pushes, it cannot pull).
        """
        f = -self.impulse[:, 2:4]
        t_dir = np.array([math.cos(gamma), -math.sin(gamma)])
        n_dir = np.array([math.sin(gamma), math.cos(gamma)])
        return np.column_stack([f @ t_dir, f @ n_dir])


@dataclasses.dataclass(frozen=True)
class Trajectory:
    """Samples of a run (every accepted integrator step, plus each heel-strike state).

    A heel-strike appears twice: the pre-impact sample ends step k, the
    post-impact sample (legs swapped) starts step k + 1 (after the last
    heel-strike of a complete run, that one sample is step ``steps``).  E and X_g are in the
    world frame (X along the ground's horizontal, potential energy zero at the
    first stance frame's origin), so they are continuous across the leg swap
    except for the impact loss in E.
    """

    t: np.ndarray  # [s]
    theta: np.ndarray  # (N, 2) [rad], theta[:, 0] the stance leg of that step
    dtheta: np.ndarray  # (N, 2) [rad/s]
    u_H: np.ndarray  # hip torque [N m]
    E: np.ndarray  # total mechanical energy [J]
    X_g: np.ndarray  # CoM X-position [m]
    step: np.ndarray  # index of the stance phase of each sample
    status: str
    steps: int  # heel-strikes completed
    impacts: Impacts
    message: str

    @property
    def ok(self) -> bool:
        return self.status == "walked"


def contact_forces(params, traj: Trajectory) -> np.ndarray:
    """(N, 2) ground reaction on the stance foot along a compass trajectory [N]: [along the slope, normal].

    The stance foot stays down only while the normal part is > 0; it rolls
    without slipping only while |along| / normal is below the friction
    coefficient.  Uses the sampled u_H, so it holds for any controller.
    """
    from semifoot_gen.dynamics import acceleration, contact_force

    ddth = acceleration(params, traj.theta, traj.dtheta, traj.u_H)
    return contact_force(params, traj.theta, traj.dtheta, ddth)


def _check_state(state0) -> np.ndarray:
    arr, single = _checks.rows(state0, 4, "state0")
    if not single:
        raise InputError(f"state0 must be one state [theta1, theta2, dtheta1, dtheta2] of shape (4,); got shape {np.shape(state0)}")
    return arr[0]


def _check_options(steps, t_max, rtol, atol, min_alpha, h_max):
    problems = []
    if not (isinstance(steps, (int, np.integer)) and steps >= 1):
        problems.append(f"steps={steps!r} must be an integer >= 1")
    problems += _checks.option_problems(positive=(("t_max", t_max), ("rtol", rtol), ("atol", atol), ("h_max", h_max)))
    if not (isinstance(min_alpha, (int, float, np.floating)) and 0.0 <= min_alpha < HALF_PI):
        problems.append(f"min_alpha={min_alpha!r} must lie in [0, pi/2) rad")
    if isinstance(rtol, float) and rtol < 1e-14:
        problems.append(f"rtol={rtol} is below 1e-14 (unreachable in float64)")
    if problems:
        raise InputError("invalid simulation options: " + "; ".join(problems))


def _check_params(params, impact_params):
    if not isinstance(params, CompassParams):
        raise TypeError(f"walking needs CompassParams; got {type(params).__name__}")
    if params.m == 0.0 and params.I == 0.0:
        raise ParameterError("walking needs massive legs (m > 0 or I > 0): the stance dynamics and the heel-strike are singular otherwise")
    ip = params if impact_params is None else impact_params
    if not isinstance(ip, CompassParams):
        raise TypeError(f"impact_params must be CompassParams; got {type(ip).__name__}")
    return ip


def frame_offsets(params, impacts_theta_minus) -> np.ndarray:
    """World (X, Z) of each stance frame's origin; row k for step k (row 0 = 0)."""
    p = params.vector()
    k = impacts_theta_minus.shape[0]
    off = np.zeros((k + 1, 2))
    P = np.empty((5, 2))
    for i in range(k):
        thm = np.ascontiguousarray(impacts_theta_minus[i])
        K.points(thm, p, P)
        landing = P[4].copy()  # new stance foot centre, old frame
        K.points(np.ascontiguousarray(thm[::-1]), p, P)
        off[i + 1] = off[i] + landing - P[0]
    return off


def simulate(
    params,
    controller,
    state0,
    steps: int = 10,
    *,
    t_max: float = 10.0,
    rtol: float = 1e-10,
    atol: float = 1e-12,
    min_alpha: float = 0.01,
    h_max: float = 0.05,
    record: bool = True,
    impact_params=None,
    check: bool = True,
) -> Trajectory:
    """Walk ``steps`` steps from ``state0`` = [theta1, theta2, dtheta1, dtheta2] (rad, rad/s).

    ``controller``: :class:`Passive` (slope gamma of ``params``) or
    :class:`UVPDW` (level ground).  ``t_max`` [s] bounds each stance phase;
    ``min_alpha`` [rad] arms the heel-strike guard (module docstring).
    ``impact_params`` (default ``params``) are used for the heel-strike map
    only: a model whose feet roll with R in stance but collide as if R were
    different (speed-gain decomposition).  Raises :class:`WalkingError` (with
    the partial trajectory as ``.result``) unless the run walked every step;
    ``check=False`` returns the trajectory with its status instead.
    :class:`KneedParams` run the kneed walker (kneed_walking.simulate_kneed,
    state0 of shape (6,), no impact_params).
    """
    from semifoot_gen.kneed_params import KneedParams  # issue 4

    if isinstance(params, KneedParams):
        from semifoot_gen.kneed_walking import simulate_kneed

        if impact_params is not None:
            raise TypeError("impact_params is not supported for KneedParams (the heel-strike is the two-link model)")
        return simulate_kneed(params, controller, state0, steps, t_max=t_max, rtol=rtol, atol=atol, min_alpha=min_alpha,
                              h_max=h_max, record=record, check=check)
    ip = _check_params(params, impact_params)
    _check_options(steps, t_max, rtol, atol, min_alpha, h_max)
    y0 = _check_state(state0)
    c = controller_vector(controller, params, float(min_alpha))
    p = params.vector()
    status, k, T, Y, seg, imp = walk_core(
        compass_rhs, compass_event, compass_check, y0, p, ip.vector(), c, int(steps), float(t_max),
        float(rtol), float(atol), float(h_max), bool(record),
    )
    impacts = Impacts(
        t=imp[:, 0].copy(),
        theta_minus=imp[:, 1:3].copy(),
        dtheta_minus=imp[:, 3:5].copy(),
        dtheta_plus=imp[:, 5:7].copy(),
        energy_change=imp[:, 7].copy(),
        impulse=imp[:, 8:12].copy(),
    )
    off = frame_offsets(params, impacts.theta_minus)
    u, E, X = _outputs(Y, seg, p, c, off)
    name = STATUS_NAMES[status]
    msg = _message(name, k, steps, T, Y, controller, t_max)
    traj = Trajectory(T, Y[:, :2].copy(), Y[:, 2:].copy(), u, E, X, seg, name, int(k), impacts, msg)
    if check and name != "walked":
        raise WalkingError(msg, traj)
    return traj


def _message(name, k, steps, T, Y, controller, t_max):
    if name == "walked":
        return f"walked {k} steps"
    at = f"in step {k + 1} at t={T[-1]:.6g} s, state {np.array2string(Y[-1], precision=5)}"
    why = {
        "fell": "fell (a leg passed the horizontal of the ground)",
        "no_heel_strike": f"no heel-strike within t_max={t_max} s",
        "singular": f"the controller {controller.describe()} is singular (|dtheta1 - dtheta2| below its threshold)",
        "integration_failed": "integration failed (step size underflow or non-finite state)",
    }[name]
    return f"{why} {at}; {k} of {steps} steps completed"
