"""Period-1 gaits: step-to-step map, Newton, Floquet multipliers, gait metrics.

Poincare section: just after heel-strike.  There theta1 + theta2 = 2 gamma
(the legs are symmetric about the slope normal), so the section is
three-dimensional and the map acts on the reduced state

    x = (theta1+, dtheta1+, dtheta2+),   theta2+ = 2 gamma - theta1+.

P(x) is one stance phase plus one heel-strike (walking.walk_core).  A gait is
a fixed point P(x*) = x*, found by Newton's method on F(x) = P(x) - x with a
forward finite-difference Jacobian (step sqrt(fd_step * 1e-3) relative) and
step halving (at most 12 times) when P fails (the walker
falls or never strikes) or F grows.  The multipliers are the eigenvalues of
the 3 x 3 central-difference Jacobian DP(x*) (step fd_step relative; the fourth, along the section's normal, is 0);
the gait is stable when all have modulus < 1.

Everything inside the Newton loop runs in numba (no Python per step); the
cfuncs are passed in from Python (integrate.py explains why).
"""

from __future__ import annotations

import dataclasses
import math
from typing import NamedTuple

import numba as nb
import numpy as np

from semifoot_gen import _checks
from semifoot_gen._kernels import compass as K
from semifoot_gen.controllers import UVPDW, Passive, controller_vector
from semifoot_gen.errors import InputError
from semifoot_gen.walking import (
    STATUS_NAMES,
    WALKED,
    _check_params,
    compass_check,
    compass_event,
    compass_rhs,
    contact_forces,
    simulate,
    walk_core,
)

# Newton outcomes
CONVERGED, STEP_FAILED, SINGULAR_JACOBIAN, MAX_ITER, NO_PROGRESS = 0, 1, 2, 3, 4
NEWTON_NAMES = ("converged", "step_failed", "singular_jacobian", "max_iterations", "no_progress")


@nb.njit(cache=True, nogil=True)
def full_state(x, gamma):
    return np.array([x[0], 2.0 * gamma - x[0], x[1], x[2]])


@nb.njit(cache=True, nogil=True)
def step_map(rhs, event, check, x, p, pimp, c, opts):
    """One step from the reduced post-impact state x.

    opts = [t_max, rtol, atol, h_max].  Returns (status, x_next, info) with
    info = [t_strike, th1-, th2-, dth1-, dth2-, dE_hs].
    """
    y0 = full_state(x, p[6])
    status, k, T, Y, seg, imp = walk_core(rhs, event, check, y0, p, pimp, c, 1, opts[0], opts[1], opts[2], opts[3], False)
    xn = np.empty(3)
    info = np.full(6, np.nan)
    if status != WALKED:
        xn[:] = np.nan
        return status, xn, info
    # post-impact: theta1+ = theta2-, rates from the impact
    xn[0] = imp[0, 2]
    xn[1] = imp[0, 5]
    xn[2] = imp[0, 6]
    info[0] = imp[0, 0]
    info[1:5] = imp[0, 1:5]
    info[5] = imp[0, 7]
    return WALKED, xn, info


@nb.njit(cache=True, nogil=True)
def jacobian(rhs, event, check, x, p, pimp, c, opts, fd):
    """Central-difference DP(x) (3 x 3); status != WALKED if any probe failed."""
    J = np.empty((3, 3))
    for j in range(3):
        hj = fd * max(1.0, abs(x[j]))
        xp = x.copy()
        xm = x.copy()
        xp[j] += hj
        xm[j] -= hj
        sp, fp, _ = step_map(rhs, event, check, xp, p, pimp, c, opts)
        if sp != WALKED:
            return sp, J
        sm, fm, _ = step_map(rhs, event, check, xm, p, pimp, c, opts)
        if sm != WALKED:
            return sm, J
        for i in range(3):
            J[i, j] = (fp[i] - fm[i]) / (2.0 * hj)
    return WALKED, J


@nb.njit(cache=True, nogil=True)
def jacobian_forward(rhs, event, check, x, fx, p, pimp, c, opts, fd):
    """Forward-difference DP(x) from P(x) = fx (3 step maps; Newton's inner Jacobian)."""
    J = np.empty((3, 3))
    for j in range(3):
        hj = fd * max(1.0, abs(x[j]))
        xp = x.copy()
        xp[j] += hj
        sp, fp, _ = step_map(rhs, event, check, xp, p, pimp, c, opts)
        if sp != WALKED:
            xp[j] = x[j] - hj
            sp, fp, _ = step_map(rhs, event, check, xp, p, pimp, c, opts)
            if sp != WALKED:
                return sp, J
            hj = -hj
        for i in range(3):
            J[i, j] = (fp[i] - fx[i]) / hj
    return WALKED, J


@nb.njit(cache=True, nogil=True)
def _inf(v):
    r = 0.0
    for i in range(v.shape[0]):
        r = max(r, abs(v[i]))
    return r


@nb.njit(cache=True, nogil=True)
def newton(rhs, event, check, x0, p, pimp, c, opts, tol, max_iter, fd):
    """Newton on P(x) - x.  Returns (outcome, walk_status, x, residual, iterations)."""
    x = x0.copy()
    st, fx, _ = step_map(rhs, event, check, x, p, pimp, c, opts)
    if st != WALKED:
        return STEP_FAILED, st, x, math.inf, 0
    F = fx - x
    res = _inf(F)
    for it in range(max_iter):
        if res < tol:
            return CONVERGED, WALKED, x, res, it
        sj, J = jacobian_forward(rhs, event, check, x, F + x, p, pimp, c, opts, math.sqrt(fd * 1e-3))
        if sj != WALKED:
            return STEP_FAILED, sj, x, res, it
        A = J - np.eye(3)
        if abs(np.linalg.det(A)) < 1e-14:
            return SINGULAR_JACOBIAN, WALKED, x, res, it
        dx = np.linalg.solve(A, -F)
        # keep the angle step modest; halve while the map fails or F grows
        scale = min(1.0, 0.2 / max(abs(dx[0]), 1e-300), 2.0 / max(_inf(dx), 1e-300))
        lam = scale
        accepted = False
        for _ in range(12):
            xt = x + lam * dx
            st, ft, _ = step_map(rhs, event, check, xt, p, pimp, c, opts)
            if st == WALKED:
                Ft = ft - xt
                rt = _inf(Ft)
                if rt < res or rt < tol:
                    x, F, res = xt, Ft, rt
                    accepted = True
                    break
            lam *= 0.5
        if not accepted:
            if res < 100.0 * tol:
                return CONVERGED, WALKED, x, res, it + 1
            return NO_PROGRESS, st, x, res, it + 1
    if res < tol:
        return CONVERGED, WALKED, x, res, max_iter
    return MAX_ITER, WALKED, x, res, max_iter


# ------------------------------------------------------------------ results
@dataclasses.dataclass(frozen=True)
class Gait:
    """A period-1 gait (or a failed search: ``converged`` False and ``reason``).

    state          post-impact [theta1, theta2, dtheta1, dtheta2] (rad, rad/s)
    period         step period [s]
    step_length    advance of the contact point along the ground per step [m]
    speed          step_length / period [m/s]
    alpha          half inter-leg angle at heel-strike, eq. (19) [rad]
    energy_loss    |Delta E_hs| per step [J]
    multipliers    eigenvalues of the step map's 3 x 3 Jacobian (complex)
    residual       max |P(x) - x| at the returned state
    converged      Newton reached the tolerance
    status         "converged" or why not ("step_failed: fell", "max_iterations", ...)
    com_advance    CoM advance per step: X for UVPDW, along the slope for passive [m]
    energy_input   energy fed in per step: M g tan(phi) dX_g (UVPDW) or
                   M g (vertical CoM drop) = M g sin(gamma) com_advance (passive) [J]
    balance_residual  energy_input - energy_loss [J] (0 on a steady gait)
    pre_impact     the state just before heel-strike
    loss_fraction  energy_loss over the pre-impact kinetic energy (of the impact model)
    knee_strike_loss  kneed walker: |Delta E| of the knee-strike per step [J], included in
                   energy_loss (the heel-strike's is the difference); NaN for the compass
    """

    state: np.ndarray
    period: float
    step_length: float
    speed: float
    alpha: float
    energy_loss: float
    multipliers: np.ndarray
    residual: float
    converged: bool
    status: str
    com_advance: float = math.nan
    energy_input: float = math.nan
    balance_residual: float = math.nan
    jacobian: np.ndarray = None
    iterations: int = 0
    reason: str = ""
    pre_impact: np.ndarray = None  # [theta1-, theta2-, dtheta1-, dtheta2-] at heel-strike
    loss_fraction: float = math.nan  # energy_loss / pre-impact kinetic energy (impact model)
    knee_strike_loss: float = math.nan  # kneed: |Delta E| of the knee-strike per step [J]

    @property
    def stable(self) -> bool:
        return bool(self.converged and np.max(np.abs(self.multipliers)) < 1.0)

    @property
    def max_multiplier(self) -> float:
        return float(np.max(np.abs(self.multipliers))) if self.converged else math.nan


class ContactCheck(NamedTuple):
    """Is a gait realisable by a foot that can only push on the ground? (:func:`contact_check`)"""

    min_normal_force: float  # [N] smallest ground reaction normal to the slope over the stance phase
    max_friction_ratio: float  # max |along| / normal over the stance phase: the friction the rolling needs
    normal_impulse: float  # [N s] ground impulse normal to the slope at heel-strike
    trailing_lift_speed: float  # [m/s] the trailing foot's speed away from the ground just after heel-strike

    @property
    def ok(self) -> bool:
        """The ground pushes throughout and the trailing foot leaves it; friction is not judged."""
        return self.min_normal_force > 0.0 and self.normal_impulse > 0.0 and self.trailing_lift_speed > 0.0


def contact_check(params, controller, gait, impact_params=None) -> ContactCheck:
    """Contact forces of one step of a compass gait (walking.contact_forces, Impacts.ground_impulse).

    The gait model assumes the stance foot stays on the ground, the ground
    impulse at heel-strike pushes and the trailing foot lifts off at once (no
    double support); this says whether the found gait honours that.  The
    trailing foot's contact point moves away from the ground as fast as its
    foot centre does (the rotation moves it along the ground), taken from
    dq+ = H+ w+ of the null-space impact derivation.
    """
    if not gait.converged:
        raise InputError(f"contact_check needs a converged gait; this one failed: {gait.reason}")
    tr = simulate(params, controller, gait.state, steps=1, impact_params=impact_params)
    F = contact_forces(params, tr)
    Fn = F[:, 1]
    J = tr.impacts.ground_impulse(params.gamma)
    ip = params if impact_params is None else impact_params
    Hp = np.empty((6, 2))
    K.post_impact_basis(np.ascontiguousarray(tr.impacts.theta_minus[0]), ip.vector(), Hp)
    w = tr.impacts.dtheta_plus[0][::-1]  # extended order: old stance leg (now swing), landing leg
    v_trailing = (Hp @ w)[0:2]
    n_dir = np.array([math.sin(params.gamma), math.cos(params.gamma)])
    return ContactCheck(float(Fn.min()), float(np.max(np.abs(F[:, 0]) / Fn)), float(J[0, 1]), float(n_dir @ v_trailing))


def _failed(state, status, reason, residual=math.inf, iterations=0):
    nan = math.nan
    return Gait(np.asarray(state, float), nan, nan, nan, nan, nan, np.full(3, np.nan + 0j), float(residual), False,
                status, reason=reason, iterations=int(iterations))


def _newton_failure(state, outcome, wst, res, its, status_names) -> Gait:
    """The Gait of a Newton search that did not converge, with the walker's status when a step failed."""
    why = NEWTON_NAMES[outcome]
    if outcome == STEP_FAILED or (outcome == NO_PROGRESS and wst != WALKED):
        why = f"{why}: {status_names[wst]}"
    return _failed(state, why, f"Newton did not converge ({why}) after {its} iterations, residual {res:.3g}", res, its)


def _settings(params, controller, impact_params, min_alpha, t_max, rtol, atol, h_max):
    ip = _check_params(params, impact_params)
    c = controller_vector(controller, params, float(min_alpha))
    problems = _checks.option_problems(positive=(("t_max", t_max), ("rtol", rtol), ("atol", atol), ("h_max", h_max)))
    if problems:
        raise InputError("invalid options: " + "; ".join(problems))
    return params.vector(), ip.vector(), c, np.array([t_max, rtol, atol, h_max], float)


def _default_guesses(params, controller):
    """Post-impact states to start from: near the compass gaits of Table I."""
    g = params.gamma
    out = []
    for a, w1, w2 in ((0.27, 1.1, 0.38), (0.2, 1.0, 0.3), (0.35, 1.3, 0.5), (0.15, 0.8, 0.1), (0.3, 1.5, 0.8)):
        out.append(np.array([g - a, g + a, w1, w2]))
    return out


def _metrics(params, controller, x, info, p, pimp=None):
    """Period, lengths, energy loss and the energy balance from one step's data."""
    period = float(info[0])
    thm = np.ascontiguousarray(info[1:3])
    thp = np.array([x[0], 2 * params.gamma - x[0]])
    P = np.empty((5, 2))
    K.points(thm, p, P)
    landing = P[4].copy()
    K.points(thp, p, P)
    start_foot = P[0].copy()
    tang = np.array([math.cos(params.gamma), -math.sin(params.gamma)])
    step_length = float(tang @ (landing - start_foot))
    # CoM displacement over the stance phase (same frame: positions do not jump at impact)
    com = lambda th: np.array([K.com_x(th, p), _com_z(th, p)])
    d = com(thm) - com(thp)
    loss = -float(info[5])
    Mg = params.M * params.g
    if isinstance(controller, UVPDW):
        advance = float(d[0])
        inp = Mg * math.tan(controller.phi) * advance
    else:
        advance = float(tang @ d)
        inp = -Mg * float(d[1])  # M g (vertical drop)
    alpha = 0.5 * float(thm[0] - thm[1])
    Mm = np.empty((2, 2))
    K.mass_matrix(thm, p if pimp is None else pimp, Mm)
    dthm = np.asarray(info[3:5], float)
    kin = 0.5 * float(dthm @ Mm @ dthm)
    return dict(pre_impact=np.asarray(info[1:5], float).copy(), loss_fraction=loss / kin,
                period=period, step_length=step_length, speed=step_length / period, alpha=alpha, energy_loss=loss,
                com_advance=advance, energy_input=inp, balance_residual=inp - loss)


def _com_z(th, p):
    P = np.empty((5, 2))
    K.points(th, p, P)
    mH, m = p[0], p[1]
    return (mH * P[1, 1] + m * P[2, 1] + m * P[3, 1]) / (mH + 2 * m)


def _reduce(guess, params):
    if isinstance(guess, Gait):
        guess = guess.state
    arr, single = _checks.rows(guess, 4, "guess")
    if not single:
        raise InputError(f"guess must be one post-impact state of shape (4,); got shape {np.shape(guess)}")
    y = arr[0]
    return np.array([y[0], y[2], y[3]])


def _solve(p, pimp, c, opts, x0, tol, max_iter, fd):
    return newton(compass_rhs, compass_event, compass_check, x0, p, pimp, c, opts, tol, max_iter, fd)


def _finish(params, controller, p, pimp, c, opts, outcome, wst, x, res, its, fd):
    state = np.array([x[0], 2 * params.gamma - x[0], x[1], x[2]])
    if outcome != CONVERGED:
        return _newton_failure(state, outcome, wst, res, its, STATUS_NAMES)
    sj, J = jacobian(compass_rhs, compass_event, compass_check, x, p, pimp, c, opts, fd)
    st, xn, info = step_map(compass_rhs, compass_event, compass_check, x, p, pimp, c, opts)
    if sj != WALKED or st != WALKED:
        return _failed(state, "step_failed: " + STATUS_NAMES[sj if sj != WALKED else st],
                       "a probe of the converged state failed", res, its)
    mult = np.linalg.eigvals(J).astype(complex)
    mult = mult[np.argsort(-np.abs(mult))]
    res = float(np.max(np.abs(xn - x)))
    m = _metrics(params, controller, x, info, p, pimp)
    return Gait(state, m["period"], m["step_length"], m["speed"], m["alpha"], m["energy_loss"], mult, res, True,
                "converged", m["com_advance"], m["energy_input"], m["balance_residual"], J, int(its), "",
                m["pre_impact"], m["loss_fraction"])


def find_gait(
    params,
    controller,
    guess=None,
    *,
    impact_params=None,
    tol: float = 1e-11,
    max_iter: int = 40,
    fd_step: float = 1e-6,
    rtol: float = 1e-12,
    atol: float = 1e-13,
    min_alpha: float = 0.01,
    t_max: float = 10.0,
    h_max: float = 0.05,
    settle_steps: int = 20,
) -> Gait:
    """The period-1 gait of ``params`` under ``controller`` (Passive or UVPDW).

    ``guess``: a post-impact state [theta1, theta2, dtheta1, dtheta2] or a
    :class:`Gait` (continuation); by default a few states near the Table I
    compass gaits, each first walked ``settle_steps`` steps (a stable gait
    attracts them) and then polished by Newton.  Never raises for a gait that
    is not found: the result has ``converged`` False and the reason.
    ``impact_params`` as in :func:`semifoot_gen.simulate`.
    :class:`KneedParams` go to kneed_gait.find_kneed_gait (issue 4).
    """
    from semifoot_gen.kneed_params import KneedParams  # issue 4

    if isinstance(params, KneedParams):
        from semifoot_gen.kneed_gait import find_kneed_gait

        if impact_params is not None:
            raise TypeError("impact_params is not supported for KneedParams")
        return find_kneed_gait(params, controller, guess, tol=tol, max_iter=max_iter, fd_step=fd_step, rtol=rtol, atol=atol,
                               min_alpha=min_alpha, t_max=t_max, h_max=h_max, settle_steps=settle_steps)
    p, pimp, c, opts = _settings(params, controller, impact_params, min_alpha, t_max, rtol, atol, h_max)
    if not (isinstance(max_iter, int) and max_iter >= 1):
        raise InputError(f"max_iter={max_iter!r} must be an integer >= 1")
    if not (isinstance(fd_step, float) and 0 < fd_step < 0.1):
        raise InputError(f"fd_step={fd_step!r} must be a float in (0, 0.1)")
    if guess is not None:
        x0 = _reduce(guess, params)
        return _finish(params, controller, p, pimp, c, opts, *_solve(p, pimp, c, opts, x0, tol, max_iter, fd_step), fd_step)
    best = None
    for y0 in _default_guesses(params, controller):
        x0 = np.array([y0[0], y0[2], y0[3]])
        if settle_steps:
            status, k, T, Y, seg, imp = walk_core(compass_rhs, compass_event, compass_check, y0, p, pimp, c,
                                                  int(settle_steps), opts[0], opts[1], opts[2], opts[3], False)
            if k >= 1:
                x0 = np.array([imp[k - 1, 2], imp[k - 1, 5], imp[k - 1, 6]])
        g = _finish(params, controller, p, pimp, c, opts, *_solve(p, pimp, c, opts, x0, tol, max_iter, fd_step), fd_step)
        if g.converged:
            return g
        if best is None or g.residual < best.residual:
            best = g
    return dataclasses.replace(best, reason=best.reason + " (from every default guess)")


def step_map_full(params, controller, state, *, impact_params=None, rtol=1e-12, atol=1e-13, min_alpha=0.01,
                  t_max=10.0, h_max=0.05):
    """P applied once to a post-impact state; returns (status name, next post-impact state)."""
    p, pimp, c, opts = _settings(params, controller, impact_params, min_alpha, t_max, rtol, atol, h_max)
    x = _reduce(state, params)
    st, xn, _ = step_map(compass_rhs, compass_event, compass_check, x, p, pimp, c, opts)
    return STATUS_NAMES[st], np.array([xn[0], 2 * params.gamma - xn[0], xn[1], xn[2]])


def floquet_multipliers(params, controller, state, fd_step=1e-6, **kw):
    """Eigenvalues of the finite-difference step-map Jacobian at a post-impact state."""
    p, pimp, c, opts = _settings(params, controller, kw.pop("impact_params", None), kw.pop("min_alpha", 0.01),
                                 kw.pop("t_max", 10.0), kw.pop("rtol", 1e-12), kw.pop("atol", 1e-13), kw.pop("h_max", 0.05))
    if kw:
        raise TypeError(f"unexpected options {sorted(kw)}")
    x = _reduce(state, params)
    sj, J = jacobian(compass_rhs, compass_event, compass_check, x, p, pimp, c, opts, float(fd_step))
    if sj != WALKED:
        raise InputError(f"the step map fails near this state ({STATUS_NAMES[sj]}) with fd_step={fd_step}")
    mult = np.linalg.eigvals(J).astype(complex)
    return mult[np.argsort(-np.abs(mult))]


__all__ = ["Gait", "find_gait", "floquet_multipliers", "step_map_full", "Passive", "UVPDW"]
