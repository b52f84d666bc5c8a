"""Hybrid simulation of the kneed walker (Sec. II-C): free-knee swing, knee-strike, locked swing, heel-strike.

One step, from the state just after a heel-strike (knee straight, free):

1. Free-knee phase: eq. (7), M ddtheta + C dtheta + g = S u_H with
   S = [1, -1, 0], state [th1, th2, th3, dth1, dth2, dth3].  If at its start
   the knee is pushed into hyperextension (ddth3 < ddth2 with th3 = th2,
   dth3 = dth2) the phase has zero length: the knee stays locked.
   Event: knee-strike, the knee angle e_k = th3 - th2 (> 0 while the knee is
   bent) crossing from > 0 to <= 0.  Checks: fall (a link past the
   horizontal of the ground); the swing sole below the ground,
   clearance < -scuff_tol [m] (kernel ``swing_clearance``): "foot_scuffs",
   or "knee_never_extends" if the swing leg is already ahead
   (th1 - th2 > 2 min_alpha: the foot lands before the knee extends);
   t_max without knee-strike: "knee_never_extends".
2. Knee-strike (kneed.py: knee_strike_core): the knee locks, th3 = th2.
3. Locked phase: exactly the compass model of
   :meth:`KneedParams.heel_strike_params` (tests/test_kneed.py checks the
   reduction), integrated with walking.py's compass right-hand side and
   heel-strike guard (2 gamma - th1 - th2 crossing downwards while
   th1 - th2 > 2 min_alpha).  Check: clearance < -scuff_tol before the
   guard is armed (the straight leg scuffs at mid-stance): "foot_scuffs";
   a negative clearance already at the knee-strike: "foot_scuffs".
4. Heel-strike: the two-link model with leg inertia (Sec. III); the legs
   swap and the new swing knee is free: th3+ = th2+, dth3+ = dth2+.

``allow_scuff=True`` records scuffs (Trajectory.scuffs, min_clearance) and
walks on through the ground instead of stopping: Fig. 4 needs the clearance
curve of gaits that lose clearance.  It is never the default.
"""

from __future__ import annotations

import dataclasses
import math

import numba as nb
import numpy as np

from semifoot_gen import _checks
from semifoot_gen._kernels import compass as KC
from semifoot_gen._kernels import kneed as K
from semifoot_gen.controllers import controller_vector
from semifoot_gen.errors import InputError
from semifoot_gen.impact import heel_strike_core
from semifoot_gen.integrate import ABORT, CHECK, CHECK_SIG, EVENT, EVENT_SIG, RHS_SIG, T_MAX, integrate_event
from semifoot_gen.kneed import knee_strike_core
from semifoot_gen.kneed_params import KneedParams
from semifoot_gen.errors import WalkingError
from semifoot_gen.walking import compass_event, compass_rhs, frame_offsets

WALKED, FELL, NO_STRIKE, SINGULAR, FAILED, NO_KNEE, SCUFF = 0, 1, 2, 3, 4, 5, 6
STATUS_NAMES = ("walked", "fell", "no_heel_strike", "singular", "integration_failed", "knee_never_extends", "foot_scuffs")
HALF_PI = 0.5 * math.pi
RHS_SINGULAR = 1
CHECK_FELL = -1
CHECK_SCUFF = -2
CHECK_LANDED = -3  # the foot lands ahead with the knee bent
# c = [kind, M g tan phi, singular threshold, min_alpha, scuff_tol, allow_scuff]
C_SCUFF_TOL, C_ALLOW = 4, 5


# ------------------------------------------------------------------ cfuncs
@nb.njit(cache=True, nogil=True)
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
def kneed_torque(y, p, c):
    """u_H [N m]: 0 (passive) or eq. (4) with the kneed CoM; NaN where |dtheta_H| < c[2]."""
    if c[0] == 0.0:
        return 0.0
    dthH = y[3] - y[4]
    if abs(dthH) < c[2]:
        return math.nan
    return c[1] * K.com_x_dot(y[0:3], y[3:6], p) / dthH


@nb.njit(cache=True, nogil=True)
def kneed_accel(y, p, c, dy):
    M = np.empty((3, 3))
    b = np.empty(3)
    K.mass_matrix(y[0:3], p, M)
    K.bias(y[0:3], y[3:6], p, b)
    u = kneed_torque(y, p, c)
    if not math.isfinite(u):
        return RHS_SINGULAR
    r = np.empty(3)
    r[0] = u - b[0]
    r[1] = -u - b[1]
    r[2] = -b[2]
    acc = np.empty(3)
    _solve3(M, r, acc)
    dy[0] = y[3]
    dy[1] = y[4]
    dy[2] = y[5]
    dy[3] = acc[0]
    dy[4] = acc[1]
    dy[5] = acc[2]
    return 0


@nb.cfunc(RHS_SIG, cache=True)
def free_rhs(t, y, p, c, dy):
    return kneed_accel(y, p, c, dy)


@nb.cfunc(EVENT_SIG, cache=True)
def knee_event(t, y, p, c):
    return y[2] - y[1]


@nb.cfunc(CHECK_SIG, cache=True)
def free_check(t, y, p, c):
    gam = p[11]
    if abs(y[0] - gam) >= HALF_PI or abs(y[1] - gam) >= HALF_PI or abs(y[2] - gam) >= HALF_PI:
        return CHECK_FELL
    if K.swing_clearance(y[0:3], p) < -c[C_SCUFF_TOL]:
        if y[0] - y[1] > 2.0 * c[3]:
            return CHECK_LANDED
        if c[C_ALLOW] == 0.0:
            return CHECK_SCUFF
    return 1


@nb.cfunc(CHECK_SIG, cache=True)
def locked_check(t, y, p, c):
    """Compass-model check for the locked phase (p: the compass vector), with scuff detection."""
    if abs(y[0] - p[6]) >= HALF_PI or abs(y[1] - p[6]) >= HALF_PI:
        return CHECK_FELL
    if y[0] - y[1] > 2.0 * c[3]:
        return 1
    if c[C_ALLOW] == 0.0 and KC.swing_clearance(y[0:2], p) < -c[C_SCUFF_TOL]:
        return CHECK_SCUFF
    return 0


# ------------------------------------------------------------------ hybrid loop
@nb.njit(cache=True, nogil=True)
def _phase_status(outcome, code):
    if outcome == EVENT:
        return WALKED
    if outcome == T_MAX:
        return NO_STRIKE
    if outcome == ABORT:
        return SINGULAR if code == RHS_SINGULAR else FAILED
    if outcome == CHECK:
        if code == CHECK_FELL:
            return FELL
        if code == CHECK_SCUFF:
            return SCUFF
        if code == CHECK_LANDED:
            return NO_KNEE
        return FAILED
    return FAILED


@nb.njit(cache=True, nogil=True)
def _append(T, Y, info, nrec, ts, ys, m, step, phase, locked):
    if nrec + m > T.shape[0]:
        new = max(2 * T.shape[0], nrec + m)
        T2 = np.empty(new)
        Y2 = np.empty((new, 6))
        I2 = np.empty((new, 2), dtype=np.int64)
        T2[:nrec] = T[:nrec]
        Y2[:nrec] = Y[:nrec]
        I2[:nrec] = info[:nrec]
        T, Y, info = T2, Y2, I2
    for i in range(m):
        T[nrec + i] = ts[i]
        if locked:
            Y[nrec + i, 0] = ys[i, 0]
            Y[nrec + i, 1] = ys[i, 1]
            Y[nrec + i, 2] = ys[i, 1]
            Y[nrec + i, 3] = ys[i, 2]
            Y[nrec + i, 4] = ys[i, 3]
            Y[nrec + i, 5] = ys[i, 3]
        else:
            Y[nrec + i] = ys[i]
        info[nrec + i, 0] = step
        info[nrec + i, 1] = phase
    return T, Y, info, nrec + m


@nb.njit(cache=True, nogil=True)
def kneed_walk_core(frhs, fevent, fcheck, lrhs, levent, lcheck, y0, p, hp, c, steps, t_max, rtol, atol, h_max, record):
    """Up to ``steps`` kneed steps from the post-heel-strike state y0 (6,).

    Returns (status, n_steps, T, Y, info, ks, hs, nscuff, min_clear):
    info[:, 0] step index, info[:, 1] phase (0 free knee, 1 locked);
    ks[k] = [t, th1, th2, dth1-, dth2-, dth3-, dth1+, dth2+, dE, lambda];
    hs[k] = [t, th1-, th2-, dth1-, dth2-, dth1+, dth2+, dE, lam0..3].
    """
    y = y0.copy()
    t = 0.0
    cap = 1024 if record else 4 * steps + 4
    T = np.empty(cap)
    Y = np.empty((cap, 6))
    info = np.empty((cap, 2), dtype=np.int64)
    ks = np.empty((steps, 10))
    hs = np.empty((steps, 12))
    nrec = 0
    k = 0
    status = WALKED
    nscuff = 0
    min_clear = np.inf
    tmp = np.empty(6)
    while k < steps:
        # ---- free-knee phase (skipped when the knee is pushed into hyperextension)
        code = kneed_accel(y, p, c, tmp)
        if code != 0:
            status = SINGULAR
            break
        skip = y[2] == y[1] and y[5] == y[4] and tmp[5] - tmp[4] < 0.0
        if not skip:
            out, code, t_end, y_end, ts, ys, m, _ = integrate_event(
                frhs, fevent, fcheck, t, y, p, c, t + t_max, rtol, atol, h_max, record
            )
            T, Y, info, nrec = _append(T, Y, info, nrec, ts, ys, m, k, 0, False)
            if record:
                for i in range(m):
                    cl = K.swing_clearance(ys[i, 0:3], p)
                    if i > 0 and cl < min_clear:
                        min_clear = cl
                    if cl < -c[C_SCUFF_TOL]:
                        nscuff += 1
            status = _phase_status(out, code)
            if out == T_MAX:
                status = NO_KNEE
            if status != WALKED:
                break
        else:
            t_end = t
            y_end = y.copy()
        # ---- knee-strike
        th = y_end[0:3].copy()
        th[2] = th[1]
        dthp, dE, lam = knee_strike_core(th, y_end[3:6].copy(), p)
        ks[k, 0] = t_end
        ks[k, 1] = th[0]
        ks[k, 2] = th[1]
        ks[k, 3:6] = y_end[3:6]
        ks[k, 6] = dthp[0]
        ks[k, 7] = dthp[1]
        ks[k, 8] = dE
        ks[k, 9] = lam
        yl = np.array([th[0], th[1], dthp[0], dthp[1]])
        cl = KC.swing_clearance(yl[0:2], hp)
        if cl < min_clear:
            min_clear = cl
        if cl < -c[C_SCUFF_TOL]:
            nscuff += 1
            if c[C_ALLOW] == 0.0 or th[0] - th[1] > 2.0 * c[3]:
                status = SCUFF
                break
        # ---- locked phase: the compass model of heel_strike_params
        out, code, t_end, y_end, ts, ys, m, _ = integrate_event(
            lrhs, levent, lcheck, t_end, yl, hp, c, t_end + t_max, rtol, atol, h_max, record
        )
        T, Y, info, nrec = _append(T, Y, info, nrec, ts, ys, m, k, 1, True)
        if record:
            for i in range(m):
                cl = KC.swing_clearance(ys[i, 0:2], hp)
                if ys[i, 0] - ys[i, 1] <= 2.0 * c[3]:
                    if cl < min_clear:
                        min_clear = cl
                    if cl < -c[C_SCUFF_TOL]:
                        nscuff += 1
        status = _phase_status(out, code)
        if status != WALKED:
            break
        # ---- heel-strike
        thm = y_end[0:2].copy()
        dthm = y_end[2:4].copy()
        dthp2, dE2, lam2 = heel_strike_core(thm, dthm, hp)
        hs[k, 0] = t_end
        hs[k, 1:5] = y_end
        hs[k, 5] = dthp2[0]
        hs[k, 6] = dthp2[1]
        hs[k, 7] = dE2
        hs[k, 8:12] = lam2
        y = np.array([thm[1], thm[0], thm[0], dthp2[0], dthp2[1], dthp2[1]])
        t = t_end
        k += 1
        for i in range(6):
            if not math.isfinite(y[i]):
                status = FAILED
        if status != WALKED:
            break
    return status, k, T[:nrec], Y[:nrec], info[:nrec], ks[:k], hs[:k], nscuff, min_clear


@nb.njit(cache=True, nogil=True)
def _outputs(Y, info, p, c, off):
    n = Y.shape[0]
    u = np.empty(n)
    E = np.empty(n)
    X = np.empty(n)
    clr = np.empty(n)
    Mg = (p[0] + p[1] + p[2] + p[3]) * p[10]
    for i in range(n):
        th = Y[i, 0:3]
        dth = Y[i, 3:6]
        u[i] = kneed_torque(Y[i], p, c)
        E[i] = K.energy(th, dth, p) + Mg * off[info[i, 0], 1]
        X[i] = K.com_x(th, p) + off[info[i, 0], 0]
        clr[i] = K.swing_clearance(th, p)
    return u, E, X, clr


# ------------------------------------------------------------------ public API
@dataclasses.dataclass(frozen=True)
class KneedImpacts:
    """Knee-strikes and heel-strikes of a run, one row per completed step."""

    knee_t: np.ndarray  # time of each knee-strike [s]
    knee_theta: np.ndarray  # (k, 2) [th1, th2 = th3] at the knee-strike [rad]
    knee_dtheta_minus: np.ndarray  # (k, 3) [rad/s]
    knee_dtheta_plus: np.ndarray  # (k, 2) locked rates after it [rad/s]
    knee_energy_change: np.ndarray  # [J], <= 0
    heel_t: np.ndarray  # time of each heel-strike [s]
    theta_minus: np.ndarray  # (k, 2) pre-heel-strike [th1, th2] (knee locked) [rad]
    dtheta_minus: np.ndarray  # (k, 2) [rad/s]
    dtheta_plus: np.ndarray  # (k, 2) post-impact, legs swapped [rad/s]
    energy_change: np.ndarray  # heel-strike Delta E_hs [J], <= 0

    @property
    def alpha(self) -> np.ndarray:
        return 0.5 * (self.theta_minus[:, 0] - self.theta_minus[:, 1])


@dataclasses.dataclass(frozen=True)
class KneedTrajectory:
    """Samples of a kneed run; theta (N, 3) even in the locked phase (th3 = th2 there).

    E and X_g are in the world frame (as in walking.Trajectory); clearance is
    the swing sole's height over the ground [m]; phase is 0 (free knee) or 1
    (locked).  scuffs counts samples with clearance < -scuff_tol (only
    nonzero with allow_scuff=True, or at the sample that stopped the run);
    min_clearance: :func:`swing_min_clearance` (with record=False, the
    minimum over the phase ends and the knee-strike).
    """

    t: np.ndarray
    theta: np.ndarray
    dtheta: np.ndarray
    u_H: np.ndarray
    E: np.ndarray
    X_g: np.ndarray
    clearance: np.ndarray
    step: np.ndarray
    phase: np.ndarray
    status: str
    steps: int
    impacts: KneedImpacts
    scuffs: int
    min_clearance: float
    message: str

    @property
    def ok(self) -> bool:
        return self.status == "walked"


def _check_kneed_state(state0) -> np.ndarray:
    arr, single = _checks.rows(state0, 6, "state0")
    if not single:
        raise InputError(f"state0 must be one state [th1, th2, th3, dth1, dth2, dth3] of shape (6,); got {np.shape(state0)}")
    y = arr[0]
    if y[2] - y[1] < 0.0:
        raise InputError(f"state0 has a hyperextended knee: theta3 - theta2 = {y[2] - y[1]:.3g} rad < 0")
    return y


def _check_kneed_options(steps, t_max, rtol, atol, min_alpha, h_max, scuff_tol):
    from semifoot_gen.walking import _check_options

    _check_options(steps, t_max, rtol, atol, min_alpha, h_max)
    problems = _checks.option_problems(nonnegative=(("scuff_tol", scuff_tol),))
    if problems:
        raise InputError("invalid simulation options: " + "; ".join(problems))


def simulate_kneed(
    params: KneedParams,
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
    scuff_tol: float = 1e-9,
    allow_scuff: bool = False,
    check: bool = True,
) -> KneedTrajectory:
    """Walk ``steps`` kneed steps from state0 = [th1, th2, th3, dth1, dth2, dth3] (rad, rad/s).

    Options as :func:`semifoot_gen.walking.simulate`; ``scuff_tol`` [m] is the
    depth below the ground at which the swing sole counts as scuffing,
    ``allow_scuff`` walks on through scuffs (module docstring).  Raises
    :class:`WalkingError` unless every step was walked (``check=False``
    returns the trajectory with its status).
    """
    if not isinstance(params, KneedParams):
        raise TypeError(f"simulate_kneed needs KneedParams; got {type(params).__name__}")
    _check_kneed_options(steps, t_max, rtol, atol, min_alpha, h_max, scuff_tol)
    y0 = _check_kneed_state(state0)
    c = np.concatenate([controller_vector(controller, params, float(min_alpha)), [float(scuff_tol), 1.0 if allow_scuff else 0.0]])
    p = params.vector()
    hp = params.heel_strike_params().vector()
    status, k, T, Y, info, ks, hs, nscuff, min_clear = kneed_walk_core(
        free_rhs, knee_event, free_check, compass_rhs, compass_event, locked_check,
        y0, p, hp, c, int(steps), float(t_max), float(rtol), float(atol), float(h_max), bool(record),
    )
    ks = ks[:k]
    impacts = KneedImpacts(
        knee_t=ks[:, 0].copy(), knee_theta=ks[:, 1:3].copy(), knee_dtheta_minus=ks[:, 3:6].copy(),
        knee_dtheta_plus=ks[:, 6:8].copy(), knee_energy_change=ks[:, 8].copy(),
        heel_t=hs[:, 0].copy(), theta_minus=hs[:, 1:3].copy(), dtheta_minus=hs[:, 3:5].copy(),
        dtheta_plus=hs[:, 5:7].copy(), energy_change=hs[:, 7].copy(),
    )
    off = frame_offsets(params.heel_strike_params(), impacts.theta_minus)
    u, E, X, clr = _outputs(Y, info, p, c, off)
    name = STATUS_NAMES[status]
    msg = _message(name, k, steps, T, Y, controller, t_max)
    traj = KneedTrajectory(
        T, Y[:, :3].copy(), Y[:, 3:].copy(), u, E, X, clr, info[:, 0].copy(), info[:, 1].copy(), name, int(k),
        impacts, int(nscuff), swing_min_clearance(clr, info[:, 0]) if record else float(min_clear), msg,
    )
    if check and name != "walked":
        raise WalkingError(msg, traj)
    return traj


def swing_min_clearance(clearance, step) -> float:
    """Lowest swing-sole clearance [m] over each step after its lift-off peak (the first local maximum).

    The clearance starts at 0 (the foot leaves the ground) and ends at 0
    (heel-strike); the minimum in between, past the first rise, is where the
    foot may scuff (Fig. 4).  NaN when no step has an interior sample.
    """
    best = math.inf
    for k in np.unique(step):
        c = clearance[step == k][:-1]
        if c.size < 3:
            continue
        d = np.diff(c)
        peaks = np.flatnonzero((d[:-1] > 0) & (d[1:] <= 0))
        if peaks.size:
            best = min(best, float(c[peaks[0] + 1 :].min()))
    return best if math.isfinite(best) else math.nan


def _message(name, k, steps, T, Y, controller, t_max):
    if name == "walked":
        return f"walked {k} steps"
    at = f"in step {k + 1} at t={T[-1]:.6g} s, state {np.array2string(Y[-1], precision=5)}" if T.size else f"in step {k + 1}"
    why = {
        "fell": "fell (a link passed the horizontal of the ground)",
        "no_heel_strike": f"no heel-strike within t_max={t_max} s of the knee-strike",
        "singular": f"the controller {controller.describe()} is singular (|dtheta1 - dtheta2| below its threshold)",
        "integration_failed": "integration failed (step size underflow, non-finite state or knee hyperextension)",
        "knee_never_extends": f"the swing knee did not extend (no knee-strike within t_max={t_max} s, or the foot landed with the knee bent)",
        "foot_scuffs": "the swing foot scuffed the ground before heel-strike (clearance below -scuff_tol)",
    }[name]
    return f"{why} {at}; {k} of {steps} steps completed"
