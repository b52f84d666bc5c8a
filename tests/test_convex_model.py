"""The convex-foot hybrid model (models/convex.py) against the compass model, energy balance and an independent impact.

References: the compass model (e = rho1 = rho2 = 0, rho0 = R is the paper's
foot, Sec. II-III), the energy balance of eq. (2) (|Delta E| = M g tan(phi)
x CoM advance for UVPDW; M g x CoM drop for passive walking) and
tests/convex_reference.py (angular momentum about the new contact point and of
the trailing leg about the hip, Goswami et al. 1996; no generated kernel).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import convex_reference as ref
from semifoot_gen import CompassParams, Passive, UVPDW, find_gait, heel_strike, impact_matrix, simulate
from semifoot_gen.models.convex.kernels import K as K
from semifoot_gen.models.convex.params import ConvexFootParams
from semifoot_gen.errors import ParameterError
from semifoot_gen.models.convex import impact as IC
from semifoot_gen.models.registry import model_of

GAM = math.radians(3.0)


def pair(R=0.4, gamma=GAM):
    return CompassParams(R=R, gamma=gamma), ConvexFootParams(rho0=R, gamma=gamma)


@pytest.mark.parametrize("ctrl", [Passive(), UVPDW(phi=0.01)], ids=["passive", "uvpdw"])
def test_compass_special_case_one_step(ctrl):
    """One step from the same state: the whole trajectory and the impact agree with the compass model to 1e-12."""
    pc, pv = pair(gamma=GAM if ctrl.name == "passive" else 0.0)
    y0 = [ -0.25, 2 * pc.gamma + 0.25, 1.0, 0.6]
    a = simulate(pc, ctrl, y0, steps=1)
    b = simulate(pv, ctrl, y0, steps=1)
    assert np.abs(a.state[-1] - b.state[-1]).max() < 1e-12
    assert abs(a.impacts.t[0] - b.impacts.t[0]) < 1e-12
    assert abs(a.impacts.energy_change[0] - b.impacts.energy_change[0]) < 1e-12
    assert np.abs(a.impacts.impulse - b.impacts.impulse).max() < 1e-10


def test_compass_special_case_N():
    pc, pv = pair(gamma=0.0)
    al = np.linspace(0.02, 0.6, 7)
    assert np.abs(impact_matrix(pc, al) - impact_matrix(pv, al)).max() < 1e-12


@pytest.mark.parametrize("ctrl", [Passive(), UVPDW(phi=0.01)], ids=["passive", "uvpdw"])
def test_compass_special_case_gait(ctrl):
    """find_gait on both models from their own guesses: state, period, Jacobian and multipliers to 1e-10.

    Both multiplier sets are exact now (each model's variational equations, integrated with its state), not finite
    differences: they differ only by the round-off of two separately derived kernels (measured: 1e-14 in the
    multipliers, 1e-13 in the Jacobian), so they are held to the states' 1e-10, not the 1e-6 that central
    differences needed; a 1e-7 slip in one of the convex model's derivatives moves them by ~1e-8."""
    pc, pv = pair(gamma=GAM if ctrl.name == "passive" else 0.0)
    a = find_gait(pc, ctrl, search="guesses")
    b = find_gait(pv, ctrl, search="guesses")
    assert a.converged and b.converged
    assert np.abs(a.state - b.state).max() < 1e-10
    assert abs(a.period - b.period) < 1e-10
    assert np.abs(a.jacobian - b.jacobian).max() < 1e-10
    assert np.abs(np.sort_complex(a.multipliers) - np.sort_complex(b.multipliers)).max() < 1e-10


def _continued(p, ctrl, e_end, steps):
    g = find_gait(p, ctrl)
    assert g.converged, g.reason
    for e in np.linspace(0.0, e_end, steps + 1)[1:]:
        g = find_gait(p.replace(e=float(e)), ctrl, guess=g)
        assert g.converged, g.reason
    return g


@pytest.mark.parametrize("ctrl, e", [(Passive(), 0.05), (UVPDW(phi=0.01), -0.01), (UVPDW(phi=0.01), 0.04)],
                         ids=["passive", "uvpdw-back", "uvpdw-ahead"])
def test_energy_balance_offset_arc(ctrl, e):
    """Delta E over a step equals the energy input of eq. (2) (M g tan(phi) x CoM advance for UVPDW)."""
    p = ConvexFootParams(rho0=0.4, gamma=GAM if ctrl.name == "passive" else 0.0)
    g = _continued(p, ctrl, e, 4)
    assert abs(g.balance_residual) < 1e-8 * abs(g.energy_loss)
    if ctrl.name == "uvpdw":
        M = p.M
        assert abs(g.energy_loss - M * p.g * math.tan(0.01) * g.com_advance) < 1e-8 * g.energy_loss


def test_heel_strike_on_guard_and_against_reference():
    """The located heel-strike lies on the guard; the impact equals the angular-momentum reference."""
    p = ConvexFootParams(rho0=0.4, e=0.05, gamma=GAM)
    g = find_gait(p, Passive())
    assert g.converged, g.reason
    tr = simulate(p, Passive(), g.state, steps=1)
    th, w = tr.impacts.theta_minus[0], tr.impacts.dtheta_minus[0]
    assert abs(K.swing_clearance(np.ascontiguousarray(th), p.vector())) < 1e-12
    delta = math.atan2(p.e, p.l - p.rho0)
    assert abs(th[0] + th[1] - 2 * (p.gamma + delta)) < 1e-12  # closed form of the offset arc
    hs = heel_strike(p, th, w)
    w_ref = ref.momentum_route(p, th, w)
    assert np.abs(hs.dtheta - w_ref[::-1]).max() < 1e-9 * np.abs(w_ref).max()
    assert np.abs(tr.impacts.dtheta_plus[0] - w_ref[::-1]).max() < 1e-9 * np.abs(w_ref).max()
    G = ref.geometry(p, th)
    E0 = ref.kinetic_energy(p, G, w)
    E1 = ref.post_impact_energy(p, th, w_ref)
    assert abs(hs.energy_change - (E1 - E0)) < 1e-9 * E0


def test_finite_sole_pivots_on_toe_and_records_it():
    """A short sole (psi_toe = 0.1 rad) ends in a toe pivot before heel-strike; the heel lands on its end."""
    p = ConvexFootParams(rho0=0.4, psi_heel=-0.1, psi_toe=0.1, gamma=GAM)
    g = find_gait(p, Passive())
    assert g.converged, g.reason
    tr = simulate(p, Passive(), g.state, steps=2)
    kinds = list(tr.events.kind)
    assert "toe_pivot" in kinds and kinds.count("heel_strike") == 2
    assert kinds.index("toe_pivot") < kinds.index("heel_strike")
    assert "toe_pivot" in [tr.modes[i] for i in tr.phase]
    contacts = model_of(p).capability("heel_strike_contacts")(tr)
    alpha = tr.impacts.alpha
    assert list(contacts) == ["heel" if a > 0.1 else "sole" for a in alpha]
    assert np.all(tr.events.of("toe_pivot").energy_change == 0.0)
    ev = tr.events.of("toe_pivot")
    assert np.abs(ev.state_minus - ev.state_plus).max() == 0.0
    # the metrics use the pivot landmarks past the toe: the energy balance of eq. (2) holds
    assert abs(g.balance_residual) < 1e-8 * g.energy_loss
    # contact forces are derived for the rolling mode only: a pivoting trajectory is refused, not computed wrong
    import semifoot_gen as sg

    with pytest.raises(sg.CapabilityError, match="rolling mode only.*toe_pivot"):
        sg.contact_forces(p, tr)


def test_strike_configuration_closed_form_and_general():
    p = ConvexFootParams(rho0=0.4, e=0.07)
    th = IC.strike_configuration(p, 0.2)
    d = math.atan2(0.07, 0.6)
    assert np.allclose(th, [d + 0.2, d - 0.2], atol=1e-15)
    q = ConvexFootParams(rho0=0.3, e=0.02, rho1=0.1, rho2=0.2)
    th = IC.strike_configuration(q, 0.25)
    assert abs(th[0] - th[1] - 0.5) < 1e-14
    assert abs(ref.clearance(q, th)) < 1e-12  # the reference's quadrature geometry


def test_bad_params_list_every_problem():
    with pytest.raises(ParameterError) as exc:
        ConvexFootParams(rho0=0.4, rho1=-2.0, psi_toe=2.0, m_H=-1.0)
    text = str(exc.value)
    assert "psi_toe" in text and "m_H" in text
    with pytest.raises(ParameterError) as exc:
        ConvexFootParams(rho0=0.4, rho1=-1.0)
    assert "convex" in str(exc.value)
