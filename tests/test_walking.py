"""Hybrid simulation: integrator against SciPy, energy laws, guard, statuses, input errors."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from semifoot_gen import CompassParams
from semifoot_gen.models.compass.kernels import K as K
from semifoot_gen.controllers import UVPDW, Passive
from semifoot_gen.errors import InputError, ParameterError
from semifoot_gen.errors import WalkingError
from semifoot_gen.analysis.simulate import simulate
from semifoot_gen.models.compass.model import accel as compass_accel

GAMMA = math.radians(3.0)
# A post-impact state near the passive gait of Table I at 3 degrees (R = 0).
PASSIVE_START = [GAMMA - 0.27, GAMMA + 0.27, 1.1, 0.4]
UV_START = [-0.25, 0.25, 1.2, 0.3]
# Start states (not reference values) near the passive gaits with feet, 3 degrees.
PASSIVE_START_R = {0.2: [-0.286, 0.391, 1.286, 0.426], 0.4: [-0.399, 0.504, 1.594, 0.471]}


def _f(params, c):
    p = params.vector()

    def f(t, y):
        dy = np.empty(4)
        if compass_accel(np.ascontiguousarray(y), p, c, dy) != 0:
            raise AssertionError("rhs singular")
        return dy

    return f


@pytest.mark.parametrize(
    "params,ctrl,y0",
    [
        (CompassParams(gamma=GAMMA), Passive(), PASSIVE_START),
        (CompassParams(gamma=GAMMA, R=0.3), Passive(), PASSIVE_START),
        (CompassParams(R=0.3), UVPDW(phi=0.02), UV_START),
    ],
)
def test_heel_strike_state_matches_solve_ivp(params, ctrl, y0):
    """Reference: scipy DOP853 (rtol 1e-11) on the same vector field, its own event location."""
    tr = simulate(params, ctrl, y0, steps=1)
    c = ctrl.vector(params, 0.01)
    f = _f(params, c)
    # Phase 1 (no event) to the middle of the step, after the legs have passed each other.
    t_mid = 0.6 * tr.impacts.t[0]
    s1 = solve_ivp(f, (0.0, t_mid), y0, method="DOP853", rtol=1e-11, atol=1e-12)
    assert s1.y[0, -1] - s1.y[1, -1] > 0.02

    def ev(t, y):
        return 2 * params.gamma - y[0] - y[1]

    ev.terminal, ev.direction = True, -1
    s2 = solve_ivp(f, (t_mid, 10.0), s1.y[:, -1], method="DOP853", rtol=1e-11, atol=1e-12, events=ev)
    ref_t, ref_y = s2.t_events[0][0], s2.y_events[0][0]
    ours = np.r_[tr.impacts.theta_minus[0], tr.impacts.dtheta_minus[0]]
    np.testing.assert_allclose(ours, ref_y, atol=1e-8, rtol=0)
    assert abs(tr.impacts.t[0] - ref_t) < 1e-8


def test_passive_level_ground_conserves_energy_in_stance():
    """u_H = 0 and no slope: E is a constant of the stance motion (exact mechanics)."""
    p = CompassParams(R=0.2)
    # (it need not walk: the stance motion until it falls or strikes is what is checked)
    tr = simulate(p, Passive(), [-0.2, 0.2, 1.2, 0.5], steps=2, check=False)
    for k in range(tr.steps + 1):
        E = tr.E[tr.step == k]
        assert len(E) > 10
        assert np.max(np.abs(E - E[0])) < 1e-9 * abs(E[0])


def test_heel_strike_loss_is_the_energy_jump():
    p = CompassParams(R=0.2, gamma=GAMMA)
    tr = simulate(p, Passive(), PASSIVE_START_R[0.2], steps=3)
    for k in range(3):
        before = tr.E[tr.step == k][-1]
        after = tr.E[tr.step == k + 1][0]
        assert tr.impacts.energy_change[k] < 0
        assert abs((after - before) - tr.impacts.energy_change[k]) < 1e-9


@pytest.mark.parametrize("R", [0.0, 0.3, 0.6])
def test_uvpdw_energy_follows_virtual_slope(R):
    """Eq. (2): dE/dt = M g tan(phi) dX_g/dt, pointwise and integrated over each stance phase."""
    phi = 0.02
    p = CompassParams(R=R)
    tr = simulate(p, UVPDW(phi=phi), UV_START, steps=3, check=False)
    assert tr.steps >= 1
    Mgt = p.M * p.g * math.tan(phi)
    for k in range(tr.steps):
        sel = tr.step == k
        lhs = tr.E[sel] - tr.E[sel][0]
        rhs = Mgt * (tr.X_g[sel] - tr.X_g[sel][0])
        assert np.max(np.abs(lhs - rhs)) < 1e-8
    # Pointwise: dE/dt by a central difference of the energy kernel along the flow.
    c = UVPDW(phi=phi).vector(p, 0.01)
    pv = p.vector()
    for i in range(0, len(tr.t), 7):
        y = np.r_[tr.theta[i], tr.dtheta[i]]
        dy = np.empty(4)
        compass_accel(y, pv, c, dy)
        eps = 1e-6
        ya, yb = y + eps * dy, y - eps * dy
        dE = (K.energy(ya[:2], ya[2:], pv) - K.energy(yb[:2], yb[2:], pv)) / (2 * eps)
        dX = K.com_x_dot(y[:2], y[2:], pv)
        assert abs(dE - Mgt * dX) < 1e-6 * (1 + abs(dE))


def test_event_lies_on_the_ground_contact():
    """At the located heel-strike the swing circle touches the slope (clearance kernel = 0)."""
    p = CompassParams(R=0.4, gamma=GAMMA)
    tr = simulate(p, Passive(), PASSIVE_START_R[0.4], steps=2)
    pv = p.vector()
    for th in tr.impacts.theta_minus:
        assert abs(th[0] + th[1] - 2 * GAMMA) < 1e-12
        assert abs(K.swing_clearance(np.ascontiguousarray(th), pv)) < 1e-12
        assert th[0] - th[1] > 0.02


def test_trajectory_arrays_and_world_frame():
    p = CompassParams(R=0.3)
    tr = simulate(p, UVPDW(phi=0.02), UV_START, steps=4)
    n = len(tr.t)
    assert tr.theta.shape == (n, 2) and tr.dtheta.shape == (n, 2)
    assert tr.u_H.shape == tr.E.shape == tr.X_g.shape == tr.step.shape == (n,)
    assert np.all(np.diff(tr.t) >= 0) and np.all(np.isfinite(tr.u_H))
    # X_g is continuous across the leg swap (positions do not jump at impact).
    for k in range(3):
        assert abs(tr.X_g[tr.step == k][-1] - tr.X_g[tr.step == k + 1][0]) < 1e-12
    assert tr.X_g[-1] > tr.X_g[0] + 1.0


# ------------------------------------------------------------------ statuses
def test_fall_is_reported_and_raised():
    p = CompassParams(gamma=GAMMA)
    # Far too slow: the walker falls back.
    with pytest.raises(WalkingError, match="fell") as ei:
        simulate(p, Passive(), [GAMMA - 0.3, GAMMA + 0.3, 0.2, 0.0], steps=3)
    assert ei.value.result.status == "fell"
    tr = simulate(p, Passive(), [GAMMA - 0.3, GAMMA + 0.3, 0.2, 0.0], steps=3, check=False)
    assert tr.status == "fell" and tr.steps == 0
    assert abs(tr.theta[-1, 0] - GAMMA) >= math.pi / 2 - 1e-9 or abs(tr.theta[-1, 1] - GAMMA) >= math.pi / 2 - 1e-9


def test_no_heel_strike_within_t_max():
    p = CompassParams(gamma=GAMMA)
    tr = simulate(p, Passive(), PASSIVE_START, steps=1, t_max=0.1, check=False)
    assert tr.status == "no_heel_strike" and tr.steps == 0
    assert tr.t[-1] == pytest.approx(0.1)


def test_singular_controller_is_reported():
    p = CompassParams(R=0.3)
    # Equal leg rates: dtheta_H = 0 at the start, eq. (4) is singular.
    tr = simulate(p, UVPDW(phi=0.02), [-0.25, 0.25, 1.0, 1.0], steps=1, check=False)
    assert tr.status == "singular"
    assert np.all(np.isfinite(tr.theta))
    with pytest.raises(WalkingError, match="singular"):
        simulate(p, UVPDW(phi=0.02, singular_threshold=0.5), [-0.25, 0.25, 1.2, 0.9], steps=1)


def test_already_fallen_start():
    tr = simulate(CompassParams(), Passive(), [2.0, 0.0, 0.0, 0.0], check=False)
    assert tr.status == "fell" and tr.steps == 0


# ------------------------------------------------------------------ input errors
@pytest.mark.parametrize(
    "kwargs,match",
    [
        (dict(state0=[0.1, 0.2, 0.3]), "shape"),
        (dict(state0=[0.1, np.nan, 0.3, 0.4]), "not finite"),
        (dict(state0="abc"), "numeric"),
        (dict(steps=0), "steps"),
        (dict(t_max=-1.0), "t_max"),
        (dict(rtol=0.0), "rtol"),
        (dict(min_alpha=2.0), "min_alpha"),
    ],
)
def test_bad_input_names_the_problem(kwargs, match):
    args = dict(params=CompassParams(gamma=GAMMA), controller=Passive(), state0=PASSIVE_START, steps=1)
    args.update(kwargs)
    with pytest.raises(InputError, match=match):
        simulate(**args)


def test_bad_controller_and_params():
    with pytest.raises(ParameterError, match="phi"):
        UVPDW(phi=-0.1)
    with pytest.raises(ParameterError, match="phi"):
        UVPDW(phi=float("nan"))
    with pytest.raises(ParameterError, match="singular_threshold"):
        UVPDW(phi=0.1, singular_threshold=0.0)
    with pytest.raises(ParameterError, match="level ground"):
        simulate(CompassParams(gamma=0.05), UVPDW(phi=0.02), UV_START)
    with pytest.raises(TypeError, match="controller"):
        simulate(CompassParams(), "passive", UV_START)
    with pytest.raises(ParameterError, match="massive legs"):
        simulate(CompassParams(m=0.0, R=1.0), Passive(), UV_START)


def test_a_non_finite_start_stops_at_once_and_a_bad_derivative_width_is_refused():
    """A NaN (or inf) state makes every step size NaN: the integrator must stop at the first check, not after
    max_steps tries (here 10^9, hours).  Run in a subprocess so that a regression fails on its timeout, not by hanging.
    The compiled step fills 0, d or d + len(p) + len(c) derivative columns only: any other width is refused."""
    import subprocess
    import sys

    code = ("import numpy as np\n"
            "from semifoot_gen import CompassParams, Passive\n"
            "from semifoot_gen.analysis.engine import prepare\n"
            "eng = prepare(CompassParams(gamma=0.05), Passive(), max_steps=10**9)\n"
            "for bad in (np.nan, np.inf):\n"
            "    status, k = eng.walk(np.array([0.2, bad, -1.0, 0.5]), 3)[:2]\n"
            "    assert k == 0, k\n"
            "print('stopped')\n")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0 and "stopped" in r.stdout, r.stderr

    from semifoot_gen.analysis.engine import prepare
    from semifoot_gen.analysis.gait import Solver
    from semifoot_gen.hybrid import newton as NW

    slv = Solver(prepare(CompassParams(gamma=0.05), Passive()), 1e-10, 20, 1e-6, NW.EXACT, 4)
    with pytest.raises(InputError, match="m=4 derivative columns: 0, 3"):
        slv.step(np.array([0.2, -1.0, -0.5]), 4)
