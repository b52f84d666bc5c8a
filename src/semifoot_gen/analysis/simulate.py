"""Hybrid simulation of any registered model: its modes, resets, statuses and outputs (hybrid/loop.py)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from semifoot_gen.analysis.engine import MAX_STEPS_PER_PHASE, check_steps, full_state, prepare
from semifoot_gen.errors import InputError, WalkingError
from semifoot_gen.hybrid import layout as L
from semifoot_gen.hybrid.loop import outputs


@dataclasses.dataclass(frozen=True)
class Events:
    """Every reset of a run, in order (knee-strikes, heel-strikes, ...)."""

    kind: np.ndarray  # event name per row (the model's ``events`` of the mode that ended)
    t: np.ndarray  # [s]
    step: np.ndarray  # index of the step the event belongs to
    state_minus: np.ndarray  # (k, n) full state before the reset
    state_plus: np.ndarray  # (k, n) full state after it (legs swapped after a heel-strike)
    energy_change: np.ndarray  # Delta E [J], <= 0
    impulse: np.ndarray  # (k, n_aux - 1) the model's impulses (heel-strike: lambda_I of eq. 13 [N s])

    def of(self, kind: str) -> "Events":
        """The rows of one kind of event (copies)."""
        sel = self.kind == kind
        return Events(self.kind[sel], self.t[sel], self.step[sel], self.state_minus[sel], self.state_plus[sel],
                      self.energy_change[sel], self.impulse[sel])


@dataclasses.dataclass(frozen=True)
class Impacts:
    """Heel-strikes of a run, one row per step (legs swapped after each); angles [theta1 stance, theta2 swing, ...].

    The columns are the model's: a two-legged walker has (k, 2) angles [stance, swing] (the kneed walker's
    heel-strike sees its locked legs), a one-legged one (the rimless wheel) (k, 1).
    """

    t: np.ndarray  # time of the heel-strike [s]
    theta_minus: np.ndarray  # (k, d) pre-impact angles [rad]
    dtheta_minus: np.ndarray  # (k, d) pre-impact rates [rad/s]
    dtheta_plus: np.ndarray  # (k, d) post-impact rates, legs swapped [rad/s]
    energy_change: np.ndarray  # Delta E_hs of eq. (12) [J], <= 0
    impulse: np.ndarray  # (k, .) the model's impulse record (two-link models: lambda_I of eq. 13 [N s])
    alpha: np.ndarray  # (k,) half inter-leg angle at each impact, eq. (19) [rad]
    ground_columns: tuple | None = None  # columns of impulse that are the ground's impulse (X, Z), stance frame

    def ground_impulse(self, gamma: float) -> np.ndarray:
        """(k, 2) impulse of the ground on the landing foot [N s]: [along the slope, normal to it].

        The impulsive force is -J_I^T lambda_I (eq. 10); its ground part acts on
        the landing foot (the model's ground-impulse columns).  The model is consistent only while
        the normal part is > 0 (the ground pushes, it cannot pull).
        """
        if self.ground_columns is None:
            from semifoot_gen.errors import CapabilityError

            raise CapabilityError("this model's impact record has no ground impulse")
        f = -self.impulse[:, list(self.ground_columns)]
        t_dir = np.array([math.cos(gamma), -math.sin(gamma)])
        n_dir = np.array([math.sin(gamma), math.cos(gamma)])
        return np.column_stack([f @ t_dir, f @ n_dir])


@dataclasses.dataclass(frozen=True)
class Trajectory:
    """Samples of a run (every accepted integrator step, plus each reset's states).

    A reset appears twice: the pre-event sample ends a phase, the post-event
    sample starts the next (after the last heel-strike of a complete run that
    one sample opens step ``steps``).  E and X_g are in the world frame (X
    along the ground's horizontal, potential energy zero at the first stance
    frame's origin), so they are continuous across the leg swap except for the
    impact losses in E.  ``clearance`` is the swing sole's height over the
    ground [m]; ``phase`` the mode index of each sample (``modes`` names them).
    ``scuffs`` counts samples whose clearance is below -scuff_tol and
    ``min_clearance`` is :func:`swing_min_clearance`, for models that check
    scuffing (the kneed walker); None for models that ignore it by design
    (the compass gait passes its swing foot through the ground at mid-stance).
    """

    t: np.ndarray  # [s]
    theta: np.ndarray  # (N, n_dof) [rad], theta[:, 0] the stance leg of that step
    dtheta: np.ndarray  # (N, n_dof) [rad/s]
    u_H: np.ndarray  # hip torque [N m]
    E: np.ndarray  # total mechanical energy [J]
    X_g: np.ndarray  # CoM X-position [m]
    clearance: np.ndarray  # swing-sole height [m]
    step: np.ndarray  # index of the step of each sample
    phase: np.ndarray  # mode index of each sample
    modes: tuple  # the model's mode names
    status: str
    steps: int  # steps completed
    impacts: Impacts
    events: Events
    scuffs: int | None
    min_clearance: float | None
    offsets: np.ndarray  # (steps + 1, 2) world (X, Z) of each step's stance frame origin [m]
    message: str
    params: object = None  # the parameters of the run
    controller: object = None  # its controller (Passive, UVPDW, ...)
    disturbances: np.ndarray | None = None  # per-step ground of a terrain walk (slope [rad] or height [m])

    @property
    def ok(self) -> bool:
        return self.status == "walked"

    @property
    def state(self) -> np.ndarray:
        return np.hstack([self.theta, self.dtheta])

    def animate(self, path=None, **kw):
        """The walk as an animation (reporting/animation.py ``animate``): inline in a notebook, or written to ``path``."""
        from semifoot_gen.reporting.animation import animate

        return animate(self, path, **kw)


def events_of(model, EV) -> Events:
    n = model.n_state
    y0 = L.EV_Y
    if model.event_kind is None:
        names = [model.events[int(m)] for m in EV[:, L.EV_MODE]]
    else:
        names = [model.event_kind(int(r[L.EV_MODE]), r[-1]) for r in EV]
    kinds = np.array(names, dtype=object).astype(str)
    return Events(kinds, EV[:, L.EV_T].copy(), EV[:, L.EV_STEP].astype(int), EV[:, y0 : y0 + n].copy(),
                  EV[:, y0 + n : y0 + 2 * n].copy(), EV[:, y0 + 2 * n].copy(), EV[:, y0 + 2 * n + 1 :].copy())


def heel_strikes(model, params, hs: Events) -> Impacts:
    """The heel-strike rows hs (``Events.of("heel_strike")``) as Impacts (the angles of the impact's legs)."""
    th = list(model.geometry.angles)
    d = len(th)
    w = [model.n_dof + i for i in th]
    alpha = np.array([model.half_angle(y, params) for y in hs.state_minus], float)
    cols = model.geometry.ground_impulse
    width = max(4, max(cols) + 1) if cols else hs.impulse.shape[1]
    return Impacts(hs.t, hs.state_minus[:, th].reshape(-1, d), hs.state_minus[:, w].reshape(-1, d),
                   hs.state_plus[:, w].reshape(-1, d), hs.energy_change, hs.impulse[:, :width], alpha, cols)


def frame_offsets(model, params, impacts: Events) -> np.ndarray:
    """World (X, Z) of each stance frame's origin: row k for step k (row 0 = 0).

    At heel-strike k the new stance frame's foot is the old frame's swing foot.
    """
    p = model.vector(params)
    nd = model.n_dof
    i_land, i_start = model.point_index(model.geometry.landing_point), model.point_index(model.geometry.stance_point)
    off = np.zeros((impacts.t.size + 1, 2))
    for i in range(impacts.t.size):
        landing = model.landmark_values(impacts.state_minus[i, :nd], p)[0][i_land]
        start = model.landmark_values(impacts.state_plus[i, :nd], p)[0][i_start]
        off[i + 1] = off[i] + landing - start
    return off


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


def simulate(params, controller, state0, steps: int = 10, *, t_max: float = 10.0, rtol: float = 1e-10,
             atol: float = 1e-12, min_alpha: float = 0.01, h_max: float = 0.05, record: bool = True,
             impact_params=None, check: bool = True, max_steps: int = MAX_STEPS_PER_PHASE, terrain=None, seed=None,
             disturbances=None, **model_options) -> Trajectory:
    """Walk ``steps`` steps of any registered model from the full state ``state0`` (rad, rad/s).

    ``controller``: :class:`Passive` (slope gamma of ``params``) or :class:`UVPDW`
    (level ground).  ``t_max`` [s] bounds each phase, ``max_steps`` the
    integrator steps of each phase (status "step_limit" past it);
    ``min_alpha`` [rad] arms the heel-strike guard.  ``impact_params`` (same
    class as ``params``, default ``params``) are used for the heel-strike map
    only: a walker whose feet roll with one R in stance but collide with
    another (speed.py).  Model options (kneed: ``scuff_tol``, ``allow_scuff``)
    are keywords.  Raises :class:`WalkingError` (with the partial trajectory
    as ``.result``) unless the run walked every step; ``check=False`` returns
    the trajectory with its status instead.

    ``terrain`` (analysis/terrain.py: ``slope_terrain(sigma)``, ``height_terrain(sigma)``) walks step k on
    its own ground, drawn with ``numpy.random.default_rng(seed)`` (the same seed, the same ground), or
    the given ``disturbances`` (one per step).  The trajectory's ``disturbances`` records them; its world
    quantities (E, X_g, offsets, clearance) are those of the mean ground's frame.
    """
    try:
        n_steps = check_steps(steps)
        bad_steps = None
    except InputError as exc:
        bad_steps = exc
    try:
        eng = prepare(params, controller, impact_params=impact_params, t_max=t_max, rtol=rtol, atol=atol, h_max=h_max,
                      min_alpha=min_alpha, max_steps=max_steps, model_options=model_options)
    except InputError as exc:  # one error naming the steps too
        if bad_steps is None or isinstance(exc, TypeError):
            raise
        raise InputError(f"{exc}; {bad_steps}") from None
    if bad_steps is not None:
        raise bad_steps
    model = eng.model
    y0 = full_state(model, state0)
    ground = None
    if terrain is None and disturbances is not None:
        raise InputError("disturbances need a terrain (slope_terrain(...) or height_terrain(...)) to say what they are")
    if terrain is not None:
        from semifoot_gen.analysis import terrain as TR

        TR.check_terrain(terrain)
        ground = TR.disturbance_sequence(terrain, params, n_steps, seed, disturbances)
        status, k, T, Y, MS, EV = TR.walk_terrain(eng, terrain.kind, y0, ground, record)
    else:
        status, k, T, Y, MS, EV = eng.walk(y0, n_steps, record)
    traj = _trajectory(eng, status, int(k), T, Y, MS, EV, n_steps, float(t_max))
    if ground is not None:
        traj = dataclasses.replace(traj, disturbances=ground)
    if check and traj.status != "walked":
        raise WalkingError(traj.message, traj)
    return traj


def _trajectory(eng, status, k, T, Y, MS, EV, steps, t_max) -> Trajectory:
    model, params = eng.model, eng.params
    ev = events_of(model, EV)
    hs = ev.of("heel_strike")
    imp = heel_strikes(model, params, hs)
    off = frame_offsets(model, params, hs)
    out = outputs(model.output_func, Y, MS, eng.p, eng.c)
    seg = MS[:, 1]
    E = out[:, L.OUT_E] + params.M * params.g * off[seg, 1]
    X = out[:, L.OUT_X] + off[seg, 0]
    clr = out[:, L.OUT_CLEARANCE]
    nd = model.n_dof
    if "scuff_tol" in eng.options:
        scuffs = int(np.count_nonzero(clr < -eng.options["scuff_tol"]))
        min_clear = swing_min_clearance(clr, seg)
    else:
        scuffs = min_clear = None
    name = model.status_name(status)
    msg = _message(model, eng.controller, name, status, k, steps, T, Y, MS, t_max)
    return Trajectory(T, Y[:, :nd].copy(), Y[:, nd:].copy(), out[:, L.OUT_U].copy(), E, X, clr.copy(), seg.copy(),
                      MS[:, 0].copy(), model.modes, name, k, imp, ev, scuffs, min_clear, off, msg, params, eng.controller)


_WHY = {
    "fell": "fell (a link passed the horizontal of the ground)",
    "singular": "the controller {ctrl} is singular (|dtheta1 - dtheta2| below its threshold)",
    "integration_failed": "integration failed (step size underflow or non-finite state)",
    "step_limit": "the integrator needed more than max_steps steps in one phase (h_max too small, or a standstill)",
    "knee_never_extends": "the swing knee did not extend (no knee-strike within t_max={t_max} s, or the foot landed with the knee bent)",
    "foot_scuffs": "the swing foot scuffed the ground before heel-strike (clearance below -scuff_tol)",
    "rolled_back": "rolled back: too slow to vault over the stance contact (the rate reached 0 before the next impact)",
}


def _message(model, controller, name, status, k, steps, T, Y, MS, t_max) -> str:
    if name == "walked":
        return f"walked {k} steps"
    if status >= L.NO_EVENT and status < L.ABORTED and name not in _WHY:
        why = f"no {model.events[status - L.NO_EVENT].replace('_', '-')} within t_max={t_max} s"
    else:
        why = _WHY.get(name, name).format(ctrl=controller.describe(), t_max=t_max)
    at = f"in step {k + 1}"
    if T.size:
        at += f" ({model.modes[int(MS[-1, 0])]}) at t={T[-1]:.6g} s, state {np.array2string(Y[-1], precision=5)}"
    return f"{why} {at}; {k} of {steps} steps completed"
