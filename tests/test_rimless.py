"""The rimless wheel (McGeer 1990) against its closed forms and conservation laws.

Independent references, one per test:
* McGeer's steady rolling of the point-spoke, point-mass wheel (R = 0, I = 0):
  omega*+ = cot(2 alpha) sqrt(4 (g / l) sin(alpha) sin(gamma)), alpha = pi / n.
* Its impact in closed form: angular momentum about the new contact,
  M l^2 omega+ = M l^2 cos(2 alpha) omega-.
* The step map of that wheel in closed form.  Stance conserves energy, the
  hub (from the spoke angle gamma - alpha to gamma + alpha) drops by
  2 l sin(alpha) sin(gamma) per step, so omega-^2 = omega+^2 + K with
  K = 4 (g / l) sin(alpha) sin(gamma), and omega_{k+1} = cos(2 alpha) omega-:
  omega_{k+1}^2 = cos^2(2 alpha) (omega_k^2 + K).  Hence
  d omega_{k+1} / d omega_k = cos^2(2 alpha) omega_k / omega_{k+1}, which is
  cos^2(2 alpha) at the fixed point (the multiplier).
* Central differences of the step map (any R, I): the exact multiplier.
* The round wheel (R = l) rolls: no energy is lost at the spoke changes.
* Energy is conserved in stance (no torque, rolling without slip does no work).
"""

from __future__ import annotations

import math
import time

import numpy as np
import pytest

import semifoot_gen as sg
from semifoot_gen.analysis.gait import solver, step_map_full
from semifoot_gen.models.registry import model_of

P = sg.Passive()


def mcgeer_rate(p):
    a = math.pi / p.n
    return math.sqrt(4.0 * p.g / p.l * math.sin(a) * math.sin(p.gamma)) / math.tan(2.0 * a)


@pytest.mark.parametrize("n, gamma", [(8, 0.1), (6, 0.3), (12, 0.05)])
def test_fixed_point_is_mcgeers(n, gamma):
    """find_gait from its defaults finds omega* = cot(2 alpha) sqrt(4 (g/l) sin(alpha) sin(gamma)) (McGeer)."""
    p = sg.RimlessParams(n=n, gamma=gamma)
    g = sg.find_gait(p, P)
    assert g.converged, g.reason
    assert g.state.shape == (2,) and g.multipliers.shape == (1,) and g.jacobian.shape == (1, 1)
    assert g.state[0] == pytest.approx(gamma - math.pi / n, abs=1e-14)  # the section: just after the strike
    assert abs(g.state[1] - mcgeer_rate(p)) < 1e-10
    assert g.alpha == pytest.approx(math.pi / n, abs=1e-15)
    a = math.pi / n
    assert g.step_length == pytest.approx(2.0 * p.l * math.sin(a), rel=1e-12)  # spoke tips 2 l sin(alpha) apart
    assert abs(g.balance_residual) < 1e-9 * g.energy_loss  # M g (drop) = the strike's loss


def test_point_spoke_impact_is_cos_2alpha():
    """omega+ = cos(2 alpha) omega- at every strike of the R = 0, I = 0 wheel, and Delta E = -1/2 M l^2 (1 - cos^2) w-^2."""
    p = sg.RimlessParams(n=7, gamma=0.15, l=1.3, M=2.5)
    tr = sg.simulate(p, P, [p.gamma - math.pi / 7, 2.0], steps=4)
    a = math.pi / 7
    wm, wp = tr.impacts.dtheta_minus[:, 0], tr.impacts.dtheta_plus[:, 0]
    np.testing.assert_allclose(wp, math.cos(2 * a) * wm, rtol=1e-13)
    np.testing.assert_allclose(tr.impacts.theta_minus[:, 0], p.gamma + a, atol=1e-10)
    dE = -0.5 * p.M * p.l**2 * (1 - math.cos(2 * a) ** 2) * wm**2
    np.testing.assert_allclose(tr.impacts.energy_change, dE, rtol=1e-12)


def test_round_wheel_rolls_without_loss():
    """R = l: the arcs make one circle about the hub; a spoke change loses nothing (to machine precision)."""
    p = sg.RimlessParams(R=1.0, I=0.2, gamma=0.05)
    tr = sg.simulate(p, P, [p.gamma - math.pi / 8, 1.0], steps=3)
    E0 = abs(tr.E).max()
    assert np.all(np.abs(tr.impacts.energy_change) < 1e-14 * E0)
    np.testing.assert_allclose(tr.impacts.dtheta_plus, tr.impacts.dtheta_minus, rtol=1e-14)
    np.testing.assert_allclose(tr.E, tr.E[0], atol=1e-10 * E0)  # the world-frame energy stays: it only rolls
    assert np.all(np.diff(tr.impacts.dtheta_minus[:, 0]) > 0)  # and speeds up on the slope: no gait


def test_energy_is_conserved_in_stance():
    p = sg.RimlessParams(R=0.3, I=0.05, M=1.7, gamma=0.12)
    tr = sg.simulate(p, P, [p.gamma - math.pi / 8, 2.0], steps=3)
    for s in range(3):
        E = tr.E[tr.step == s]
        np.testing.assert_allclose(E, E[0], atol=1e-9 * abs(E[0]))
    # the world-frame energy drops at each strike by exactly the recorded loss
    ends = [tr.E[tr.step == s][-1] for s in range(3)]
    starts = [tr.E[tr.step == s + 1][0] for s in range(3)]
    np.testing.assert_allclose(np.subtract(starts, ends), tr.impacts.energy_change, atol=1e-9)
    assert np.all(tr.impacts.energy_change < 0)


def test_multiplier_against_the_closed_form_step_map():
    """Multiplier cos^2(2 alpha) at the fixed point; d omega_{k+1}/d omega_k = cos^2(2 alpha) omega_k / omega_{k+1} off it."""
    p = sg.RimlessParams(n=9, gamma=0.09)
    a = math.pi / 9
    g = sg.find_gait(p, P)
    assert g.multipliers[0].real == pytest.approx(math.cos(2 * a) ** 2, abs=1e-10) and g.multipliers[0].imag == 0
    slv = solver(p, P)
    K = 4 * p.g / p.l * math.sin(a) * math.sin(p.gamma)
    for w in (1.0, 2.5, 4.0):
        st, J = slv.jacobian(np.array([w]))
        w_next = math.cos(2 * a) * math.sqrt(w**2 + K)
        _, x_next, _, _, _ = slv.step(np.array([w]), 0)
        assert x_next[0] == pytest.approx(w_next, rel=1e-11)
        assert J[0, 0] == pytest.approx(math.cos(2 * a) ** 2 * w / w_next, rel=1e-9)


@pytest.mark.parametrize("R, I", [(0.0, 0.0), (0.4, 0.1), (0.8, 0.0)])
def test_exact_multiplier_against_central_differences(R, I):
    p = sg.RimlessParams(R=R, I=I)
    g = sg.find_gait(p, P)
    assert g.converged, g.reason
    h = 1e-5
    x = g.state[1]
    _, up = step_map_full(p, P, np.array([x + h]))
    _, dn = step_map_full(p, P, np.array([x - h]))
    fd = (up[1] - dn[1]) / (2 * h)
    assert g.multipliers[0].real == pytest.approx(fd, abs=1e-7)
    m = sg.floquet_multipliers(p, P, g.state, jacobian="central")
    assert abs(m[0] - g.multipliers[0]) < 1e-7


def test_sensitivity_to_the_slope_against_the_closed_form():
    """d omega*/d gamma of McGeer's fixed point from the wide derivatives (implicit function theorem)."""
    p = sg.RimlessParams(gamma=0.1)
    g = sg.find_gait(p, P, sensitivities=True)
    S = g.sensitivities
    assert "n" not in S.parameters  # a whole number: no derivative
    d = mcgeer_rate(p) * 0.5 * math.cos(p.gamma) / math.sin(p.gamma)
    assert S.of("gamma")["state"][1] == pytest.approx(d, rel=1e-7)
    assert S.of("gamma")["state"][0] == pytest.approx(1.0, abs=1e-9)  # theta+ = gamma - alpha
    assert S.of("g")["state"][1] == pytest.approx(mcgeer_rate(p) / (2 * p.g), rel=1e-7)
    assert abs(S.of("M")["state"][1]) < 1e-9  # masses do not enter a point-mass wheel's motion


def test_a_wheel_that_cannot_vault_rolls_back_with_a_clear_status():
    p = sg.RimlessParams(gamma=0.02)
    t0 = time.perf_counter()
    tr = sg.simulate(p, P, [p.gamma - math.pi / 8, 0.5], steps=5, check=False)
    assert tr.status == "rolled_back" and tr.steps == 0
    assert "rolled back" in tr.message and "0 of 5 steps" in tr.message
    assert tr.t[-1] < 2.0 and tr.dtheta[-1, 0] <= 0.0  # stopped when the rate reached 0, not at t_max
    with pytest.raises(sg.WalkingError, match="rolled back"):
        sg.simulate(p, P, [p.gamma - math.pi / 8, 0.5], steps=5)
    assert time.perf_counter() - t0 < 60
    # too shallow for McGeer's fixed point to clear the top: the search says so instead of hanging
    g = sg.find_gait(sg.RimlessParams(gamma=0.001), P)
    assert not g.converged and "rolled_back" in g.status


def test_uvpdw_is_refused_the_wheel_has_no_hip():
    p = sg.RimlessParams(gamma=0.0)
    with pytest.raises(sg.CapabilityError, match="rimless model does not walk with UVPDW"):
        sg.find_gait(p, sg.UVPDW(phi=0.02))
    with pytest.raises(sg.CapabilityError, match="its controllers: passive"):
        sg.simulate(p, sg.UVPDW(phi=0.02), [-0.3, 1.0], steps=1)


def test_parameters():
    p = sg.RimlessParams()
    assert (p.n, p.l, p.M, p.I, p.R, p.g, p.gamma) == (8, 1.0, 1.0, 0.0, 0.0, 9.81, 0.1)
    assert p.alpha == math.pi / 8
    with pytest.raises(sg.ParameterError) as exc:
        sg.RimlessParams(n=2.5, R=2.0)
    assert len(exc.value.problems) == 2 and "whole number" in str(exc.value) and "R=2.0" in str(exc.value)
    with pytest.raises(sg.ParameterError, match=">= 3"):
        sg.RimlessParams(n=2)
    assert sg.RimlessParams(n=5.0).n == 5


def test_stance_equation_is_the_inverted_pendulum_for_point_spokes():
    """R = 0, I = 0: l ddtheta = g sin(theta) (a point mass on a massless spoke); the rolling terms vanish."""
    p = sg.RimlessParams(l=1.4, g=9.0)
    th = np.linspace(-0.3, 0.3, 7)
    acc = sg.acceleration(p, th[:, None], np.full((7, 1), 1.3))[:, 0]
    np.testing.assert_allclose(acc, p.g / p.l * np.sin(th), rtol=1e-13)
    # arc-ended spokes (rolling, hub at height R cos(gamma) + (l - R) cos(theta) - R theta sin(gamma)): energy form
    q = sg.RimlessParams(R=0.35, I=0.2, gamma=0.1)
    t, w = 0.17, 1.1
    a = float(sg.acceleration(q, [t], [w])[0])
    h = 1e-6
    dE = (sg.energy(q, [t + h * w], [w + h * a]) - sg.energy(q, [t - h * w], [w - h * a])) / (2 * h)
    assert abs(dE) < 1e-7


def test_section_round_trip_and_contact():
    p = sg.RimlessParams(R=0.2)
    model = model_of(p)
    assert model.n_section == 1 and model.n_dof == 1
    slv = solver(p, P)
    np.testing.assert_allclose(slv.section(slv.full(np.array([1.7]))), [1.7], atol=1e-15)
    g = sg.find_gait(p, P)
    cc = sg.contact_check(p, P, g)
    assert cc.ok and cc.normal_impulse > 0 and cc.min_normal_force > 0
