"""Gaits: Goswami's compass gait (independent implementation), residuals, energy balance,
multipliers, continuation, maps that survive falls."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import fsolve

from semifoot_gen import CompassParams
from semifoot_gen.controllers import UVPDW, Passive
from semifoot_gen.errors import InputError
from semifoot_gen.analysis.gait import find_gait, floquet_multipliers, step_map_full
from semifoot_gen.analysis.gaitmap import GaitMap, continuation, gait_map

GAMMA = math.radians(3.0)


# ------------------------------------------------------------------ independent point-foot compass
class PointFootCompass:
    """The classical compass gait (Goswami, Thuilot & Espiau 1996), written from the textbook.

    Stance dynamics: Lagrangian of the double pendulum on a fixed point foot
    (their M, N, g), in this package's convention (angles from the vertical,
    positive with the hip ahead of the leg's end; the same signs as theirs for
    M and g).  Heel-strike: conservation of (i) the whole walker's angular
    momentum about the new contact point and (ii) the new swing leg's angular
    momentum about the hip (Goswami's Q+ / Q- relations), computed from the
    point-mass positions.  Guard: the swing foot's height over the slope
    line, l (cos th1 - cos th2) + tan(gamma) l (sin th1 - sin th2).
    """

    def __init__(self, mH=10.0, m=5.0, a=0.5, b=0.5, g=9.81, gamma=GAMMA):
        self.mH, self.m, self.a, self.b, self.l, self.g, self.gamma = mH, m, a, b, a + b, g, gamma

    def f(self, t, y):
        mH, m, a, b, l, g = self.mH, self.m, self.a, self.b, self.l, self.g
        t1, t2, w1, w2 = y
        c, s = math.cos(t1 - t2), math.sin(t1 - t2)
        M = np.array([[(mH + m) * l**2 + m * a**2, -m * l * b * c], [-m * l * b * c, m * b**2]])
        Cw = np.array([-m * l * b * s * w2**2, m * l * b * s * w1**2])
        G = np.array([-(mH * l + m * a + m * l) * g * math.sin(t1), m * b * g * math.sin(t2)])
        acc = np.linalg.solve(M, -Cw - G)
        return [w1, w2, acc[0], acc[1]]

    def clearance(self, t, y):
        l = self.l
        return l * (math.cos(y[0]) - math.cos(y[1])) + math.tan(self.gamma) * l * (math.sin(y[0]) - math.sin(y[1]))

    def _masses(self, t1, t2, w1, w2, origin):
        """(mass, position, velocity) of hip, stance mass, swing mass; stance foot at origin."""
        a, b, l = self.a, self.b, self.l
        e1 = np.array([math.sin(t1), math.cos(t1)])
        d1 = np.array([math.cos(t1), -math.sin(t1)]) * w1
        e2 = np.array([math.sin(t2), math.cos(t2)])
        d2 = np.array([math.cos(t2), -math.sin(t2)]) * w2
        hip, vhip = origin + l * e1, l * d1
        return [(self.mH, hip, vhip), (self.m, origin + a * e1, a * d1), (self.m, hip - b * e2, vhip - b * d2)]

    @staticmethod
    def _L(items, about):
        return sum(mm * ((r - about)[0] * v[1] - (r - about)[1] * v[0]) for mm, r, v in items)

    def impact(self, y):
        """Post-impact state (legs swapped) from the pre-impact state."""
        t1, t2, w1, w2 = y
        pre = self._masses(t1, t2, w1, w2, np.zeros(2))
        foot2 = pre[0][1] - self.l * np.array([math.sin(t2), math.cos(t2)])
        hip = pre[0][1]
        L_all = self._L(pre, foot2)
        L_leg = self._L([pre[1]], hip)  # old stance leg (becomes swing) about the hip
        # Unknown post rates (u1 new stance = old swing leg angle t2, u2 new swing = t1):
        # both momenta are linear in (u1, u2); build the 2 x 2 system column by column.
        A = np.empty((2, 2))
        for j, (u1, u2) in enumerate(((1.0, 0.0), (0.0, 1.0))):
            post = self._masses(t2, t1, u1, u2, foot2)
            A[0, j] = self._L(post, foot2)
            A[1, j] = self._L([post[2]], post[0][1])
        u = np.linalg.solve(A, [L_all, L_leg])
        return np.array([t2, t1, u[0], u[1]])

    def step(self, x):
        """Reduced map on (th1+, dth1+, dth2+); th2+ from the slope contact (th1 + th2 = 2 gamma)."""
        y0 = [x[0], 2 * self.gamma - x[0], x[1], x[2]]

        def armed(t, y):
            return y[0] - y[1] - 0.02

        armed.terminal, armed.direction = True, 1
        s1 = solve_ivp(self.f, (0, 10), y0, method="DOP853", rtol=1e-12, atol=1e-13, events=armed)
        ev = self.clearance
        ev.__func__.terminal = True
        ev.__func__.direction = -1
        s2 = solve_ivp(self.f, (s1.t[-1], 10), s1.y[:, -1], method="DOP853", rtol=1e-12, atol=1e-13, events=ev)
        yp = self.impact(s2.y_events[0][0])
        return np.array([yp[0], yp[2], yp[3]]), s2.t_events[0][0]


@pytest.mark.slow
def test_R0_passive_gait_is_goswamis_compass_gait():
    """R = 0, 3 degrees, Table I: fixed point, period and multipliers of the classical compass gait.

    Reference: the independent point-foot implementation above (Goswami et al.'s
    equations), its fixed point by scipy fsolve and its Jacobian by central
    differences -- no number from semifoot_gen enters the reference.
    """
    ref = PointFootCompass()
    x0 = np.array([GAMMA - 0.27, 1.1, 0.4])
    xs = fsolve(lambda x: ref.step(x)[0] - x, x0, xtol=1e-13)
    assert np.max(np.abs(ref.step(xs)[0] - xs)) < 1e-10
    period = ref.step(xs)[1]
    h = 1e-6
    J = np.empty((3, 3))
    for j in range(3):
        e = np.zeros(3)
        e[j] = h
        J[:, j] = (ref.step(xs + e)[0] - ref.step(xs - e)[0]) / (2 * h)
    ref_mult = np.sort_complex(np.linalg.eigvals(J))

    g = find_gait(CompassParams(gamma=GAMMA), Passive())
    assert g.converged and g.status == "converged"
    np.testing.assert_allclose(g.state, [xs[0], 2 * GAMMA - xs[0], xs[1], xs[2]], atol=1e-9, rtol=0)
    assert abs(g.period - period) < 1e-9
    np.testing.assert_allclose(np.sort_complex(g.multipliers), ref_mult, atol=2e-5)
    assert g.stable


def test_point_foot_reference_impact_matches_package_heel_strike():
    """The two heel-strike derivations (angular momentum vs eqs. 10-15) agree at R = 0."""
    from semifoot_gen import heel_strike

    ref = PointFootCompass()
    p = CompassParams(gamma=GAMMA)
    y = np.array([GAMMA + 0.27, GAMMA - 0.27, 1.3, -0.2])
    hs = heel_strike(p, y[:2], y[2:])
    np.testing.assert_allclose(np.r_[hs.theta, hs.dtheta], ref.impact(y), atol=1e-12)


# ------------------------------------------------------------------ fixed points
@pytest.mark.parametrize(
    "params,ctrl",
    [
        (CompassParams(gamma=GAMMA), Passive()),
        (CompassParams(gamma=GAMMA, R=0.3), Passive()),
        (CompassParams(R=0.3), UVPDW(phi=0.02)),
        (CompassParams(R=0.5), UVPDW(phi=0.03)),
    ],
)
def test_fixed_point_residual_and_energy_balance(params, ctrl):
    g = find_gait(params, ctrl)
    assert g.converged, g.reason
    assert g.residual < 1e-10
    # Independent re-application of the step map (public API) returns the state.
    st, nxt = step_map_full(params, ctrl, g.state)
    assert st == "walked"
    assert np.max(np.abs(nxt - g.state)) < 1e-10
    # Steady gait: the energy fed in per step equals the heel-strike loss.
    Mg = params.M * params.g
    if isinstance(ctrl, UVPDW):
        expected_in = Mg * math.tan(ctrl.phi) * g.com_advance
    else:
        expected_in = Mg * math.sin(params.gamma) * g.com_advance
    assert abs(g.energy_loss - expected_in) < 1e-8 * g.energy_loss
    assert abs(g.balance_residual) < 1e-8 * g.energy_loss
    # Geometry of a symmetric step (closed form): the contact point advances by the
    # chord between the foot centres plus the arc rolled, 2 (l - R) sin(alpha) + 2 R alpha.
    R, l, al = params.R, params.l, g.alpha
    assert abs(g.step_length - (2 * (l - R) * math.sin(al) + 2 * R * al)) < 1e-10
    # Over a period-1 gait the CoM advances by one step.
    assert abs(g.com_advance - g.step_length) < 1e-9
    assert g.speed == pytest.approx(g.step_length / g.period, rel=1e-14)
    assert g.multipliers.shape == (3,)


def test_exact_multipliers_agree_with_central_differences_at_two_steps():
    """The exact multipliers (monodromy of the variational equations, the default route) against an independent
    route: central differences of whole steps of the step map, at two relative steps.  Their truncation error is
    O(fd_step^2) (measured: 4e-8 at 1e-4, 4e-10 at 1e-5, 6e-10 at 1e-6, where the integrator's rtol 1e-10 / fd_step
    takes over), so both must agree with the exact route to 1e-8, and hence with each other."""
    for params, ctrl in ((CompassParams(gamma=GAMMA, R=0.2), Passive()), (CompassParams(R=0.4), UVPDW(phi=0.02))):
        g = find_gait(params, ctrl)
        assert g.converged
        exact = np.sort_complex(floquet_multipliers(params, ctrl, g.state))
        np.testing.assert_allclose(exact, np.sort_complex(g.multipliers), rtol=0, atol=1e-14)
        for h in (1e-5, 1e-6):
            fd = np.sort_complex(floquet_multipliers(params, ctrl, g.state, jacobian="central", fd_step=h))
            np.testing.assert_allclose(fd, exact, rtol=0, atol=1e-8, err_msg=f"fd_step={h}")


def test_not_converged_has_a_reason():
    # Passive walking on level ground has no gait: energy only leaves.
    g = find_gait(CompassParams(gamma=0.0, R=0.2), Passive())
    assert not g.converged
    assert g.status != "converged" and g.reason
    assert np.all(np.isnan(g.multipliers))
    assert math.isnan(g.speed)


def test_bad_guess_is_an_input_error():
    with pytest.raises(InputError, match="guess"):
        find_gait(CompassParams(gamma=GAMMA), Passive(), guess=[0.1, 0.2])
    with pytest.raises(InputError, match="not finite"):
        find_gait(CompassParams(gamma=GAMMA), Passive(), guess=[0.1, 0.2, np.inf, 0.0])


# ------------------------------------------------------------------ families and maps
def test_continuation_in_R_has_no_jump():
    """Neighbouring R give neighbouring gaits: the change is first order in dR."""
    fam = continuation(CompassParams(R=0.3), UVPDW(phi=0.02), "R", [0.30, 0.305, 0.31])
    assert fam.converged.all()
    S = fam.states
    d1, d2 = np.abs(S[1] - S[0]).max(), np.abs(S[2] - S[1]).max()
    assert d1 < 0.05 and d2 < 0.05
    # equal parameter steps give nearly equal state steps (a smooth branch)
    assert abs(d2 - d1) < 0.2 * d1
    assert np.all(np.isfinite(fam.array("speed")))


def test_continuation_in_phi_and_gamma():
    fam = continuation(CompassParams(R=0.3), UVPDW(phi=0.01), "phi", [0.01, 0.015, 0.02])
    assert fam.converged.all()
    assert np.abs(np.diff(fam.states, axis=0)).max() < 0.1
    fam = continuation(CompassParams(gamma=GAMMA), Passive(), "gamma", [GAMMA, GAMMA + 0.002])
    assert fam.converged.all()


def test_gait_map_survives_falls_and_saves(tmp_path):
    # R = 0.95 l and phi = 0.3 have no gait: the map records a status there and carries on.
    m = gait_map(CompassParams(), R=[0.3, 0.95], phi=[0.02, 0.3], progress=False)
    assert m.exists.shape == (2, 2) and m.status.shape == (2, 2)
    assert m.exists[0, 0]
    assert not m.exists[0, 1] and m.status[0, 1] != "converged"
    assert np.isnan(m.speed[0, 1]) and np.isfinite(m.speed[0, 0])
    path = tmp_path / "map.npz"
    m.save(path)
    back = GaitMap.load(path)
    np.testing.assert_array_equal(back.exists, m.exists)
    np.testing.assert_array_equal(back.status, m.status)
    np.testing.assert_allclose(back.speed, m.speed)
    np.testing.assert_array_equal(back.R, [0.3, 0.95])


def test_gait_map_bad_grid():
    with pytest.raises(InputError, match="R"):
        gait_map(CompassParams(), R=[0.3, 2.0], phi=[0.02], progress=False)
    with pytest.raises(InputError, match="phi"):
        gait_map(CompassParams(), R=[0.3], phi=[0.0], progress=False)


def test_speed_decomposition_split_models():
    """At R = R_ref the split walkers are the base walker (identity); above it each gains speed."""
    from semifoot_gen.analysis.speed import speed_decomposition

    d = speed_decomposition(CompassParams(gamma=GAMMA), Passive(), [0.0, 0.3])
    for v in (d.speed_full, d.speed_stance, d.speed_collision):
        assert abs(v[0] - d.speed_base) < 1e-9
        assert v[1] > d.speed_base
    assert d.speed_full[1] > max(d.speed_stance[1], d.speed_collision[1])
    assert 0 < d.share_collision[1] < 1 and 0 < d.share_stance[1] < 1
    # the collision with feet of radius R loses a smaller share of the kinetic energy
    assert d.frac_collision[1] < d.frac_base
    with pytest.raises(InputError, match="no base gait"):
        speed_decomposition(CompassParams(), UVPDW(phi=0.02), [0.3])


def test_contact_check_of_the_point_foot_compass_gait():
    """Goswami's passive gait (R = 0, 3 deg): the stance foot is pressed down all along and the
    landing impulse pushes; standing still the normal force would be the weight M g cos(gamma)."""
    import math

    from semifoot_gen import CompassParams, Passive, contact_check, find_gait, simulate

    p = CompassParams(gamma=math.radians(3))
    c = contact_check(p, Passive(), find_gait(p, Passive()))
    assert c.ok
    assert 0 < c.min_normal_force < p.M * p.g * math.cos(p.gamma)  # the stance leg vaults: less than the weight
    assert c.normal_impulse > 0 and c.max_friction_ratio < 1.0
    # trailing (old stance) point foot after impact, by hand: v = v_hip+ - l w2+ (cos th1-, -sin th1-),
    # v_hip+ = l w1+ (cos th2-, -sin th2-); its speed along the slope normal
    tr = simulate(p, Passive(), find_gait(p, Passive()).state, steps=1)
    (t1, t2), (w1, w2) = tr.impacts.theta_minus[0], tr.impacts.dtheta_plus[0]
    v = p.l * w1 * np.array([math.cos(t2), -math.sin(t2)]) - p.l * w2 * np.array([math.cos(t1), -math.sin(t1)])
    assert c.trailing_lift_speed == pytest.approx(v @ [math.sin(p.gamma), math.cos(p.gamma)], rel=1e-10)
    assert c.trailing_lift_speed > 0


def test_ground_impulse_is_the_momentum_change():
    """The normal ground impulse at heel-strike equals the jump of the robot's linear momentum
    normal to the slope (nothing else acts impulsively), computed from the points kernel."""
    import math

    from semifoot_gen import CompassParams, Passive, find_gait, simulate
    from semifoot_gen.analysis.dynamics import points

    p = CompassParams(R=0.2, gamma=math.radians(3))
    g = find_gait(p, Passive())
    tr = simulate(p, Passive(), g.state, steps=1)
    imp = tr.impacts

    def momentum(th, dth, h=1e-6):
        def com(t):
            P = points(p, th + dth * t)
            return (p.m_H * P[1] + p.m * P[2] + p.m * P[3])
        return (com(h) - com(-h)) / (2 * h)

    th_m, dth_m = imp.theta_minus[0], imp.dtheta_minus[0]
    P_before = momentum(th_m, dth_m)
    # after the swap the old swing leg rolls: `points` places it at its own rolling origin, a
    # translation of the same robot, which leaves velocities unchanged
    P_after = momentum(th_m[::-1], imp.dtheta_plus[0])
    n_dir = np.array([math.sin(p.gamma), math.cos(p.gamma)])
    assert imp.ground_impulse(p.gamma)[0, 1] == pytest.approx(float((P_after - P_before) @ n_dir), rel=1e-6)


def test_R0_passive_gait_matches_goswamis_published_fixed_point():
    """Literature: the symmetric gait at 3 degrees of Goswami, Thuilot & Espiau (1996, INRIA RR-2996),
    m_H = 10, m = 5, a = b = 0.5, g = 9.8, as quoted to four decimals: post-impact
    (theta_ns, theta_s, dtheta_ns, dtheta_s) = (0.3234, -0.2187, -0.3772, -1.0918) rad, rad/s.

    Their angles are positive the other way round and list the swing leg first; in this
    project's convention that is [theta1, theta2, dtheta1, dtheta2] = [-0.2187, 0.3234, 1.0918, 0.3772].
    (The report itself was not reachable from this project's tools; the quotation is the one
    course notes and reimplementations use.  The independent implementation above is the
    primary reference.)
    """
    g = find_gait(CompassParams(gamma=GAMMA, g=9.8), Passive())
    assert g.converged
    np.testing.assert_allclose(g.state, [-0.2187, 0.3234, 1.0918, 0.3772], atol=6e-5, rtol=0)


@pytest.mark.parametrize("R", [0.0, 0.2, 0.4, 0.6])
def test_default_search_finds_the_passive_3_degree_gaits(R):
    """From its defaults find_gait finds the passive gait on 3 degrees; the fixed point is checked
    by mapping it once (P(x) = x), and the stable gait is preferred where the walk converges to one."""
    p = CompassParams(R=R, gamma=GAMMA)
    g = find_gait(p, Passive())
    assert g.converged, g.reason
    st, nxt = step_map_full(p, Passive(), g.state)
    assert st == "walked" and np.max(np.abs(nxt - g.state)) < 1e-9
    if R <= 0.4:  # stable gaits exist there (R = 0: Goswami et al.; R = 0.2, 0.4: a walk from the guesses settles)
        assert g.stable, (R, g.max_multiplier)


@pytest.mark.parametrize("params,phi", [(CompassParams(R=r), 0.01) for r in (0.1, 0.2, 0.3, 0.4, 0.5)]
                         + [(CompassParams(R=0.0), 0.005)])
def test_default_search_finds_the_uvpdw_gaits(params, phi):
    g = find_gait(params, UVPDW(phi=phi))
    assert g.converged, g.reason
    st, nxt = step_map_full(params, UVPDW(phi=phi), g.state)
    assert st == "walked" and np.max(np.abs(nxt - g.state)) < 1e-9
    assert abs(g.balance_residual) < 1e-8 * g.energy_loss


def test_continuation_route_of_the_search_reaches_the_target_gait():
    """Search step 3 (analysis/search.py) followed from the compass anchor (R = 0.3 m, phi = 0.02 rad) to
    R = 0.5 m, phi = 0.012 rad lands on the gait Newton finds from the target's own guesses."""
    from semifoot_gen.analysis import search
    from semifoot_gen.analysis.gait import solver

    pa, ca = CompassParams(R=0.3), UVPDW(phi=0.02)
    target = (CompassParams(R=0.5), UVPDW(phi=0.012))
    kw = dict(tol=1e-11, settle_steps=0)
    anchor = find_gait(pa, ca)
    g = search._continue(solver(*target, **kw), anchor, pa, ca, kw, solver)
    ref = find_gait(*target)
    assert g.converged and g.found_by == "continuation"
    np.testing.assert_allclose(g.state, ref.state, atol=1e-8)


def test_prefer_is_validated_before_any_work():
    """find_gait's ``prefer`` (the stability that ends the search from the guesses) takes "stable" or "unstable"."""
    with pytest.raises(InputError, match="prefer='neutral' must be one of"):
        find_gait(CompassParams(R=0.3), UVPDW(phi=0.02), prefer="neutral")
