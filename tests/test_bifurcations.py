"""Period-n gaits, bifurcations along a branch, branch switching and the period-doubling cascade.

References come from routes other than the code under test:
- a period-2 orbit's states are mapped onto each other by plain ``simulate`` (the walk loop, no Newton, no Jacobian);
- the multipliers of P^2 are the eigenvalues of the product of the two step Jacobians, each by central differences of
  whole steps (the compiled finite-difference route, no variational equations);
- at a refined flip one multiplier is -1, and central-difference multipliers of the period-n gait on both sides of it
  show (mu + 1) change sign;
- the simplest walker's published numbers (Garcia, Chatterjee, Ruina & Coleman 1998, J. Biomech. Eng. 120: 281-288)
  at their stated precision: stable period-1 gaits for 0 < gamma < 0.0151, 2-cycles becoming 4-cycles between
  gamma = 0.017 and 0.019, a chaotic attractor at gamma = 0.0189, no walking above gamma ~ 0.019, and the first
  ratios of the cascade's intervals, 5.9, 5.2 and 4.6 (of which this toolchain reproduces the third only: see
  test_cascade_interval_ratios).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import semifoot_gen as sg
from semifoot_gen.analysis.gait import section_point, solver
from semifoot_gen.errors import InputError

SW = sg.SimplestParams


def _fd_jacobian(params, x, h=1e-6):
    """Central differences of one whole step at the section point x (hybrid/newton.py's compiled CENTRAL route)."""
    slv = solver(params, sg.Passive(), jacobian="central", fd_step=h)
    st, J = slv.jacobian(x)
    assert st == 0
    return J


def _fd_multipliers(params, gait):
    """Eigenvalues of the product of central-difference step Jacobians along the gait's cycle."""
    slv = solver(params, sg.Passive())
    A = np.eye(slv.model.n_section)
    for y in gait.states:
        A = _fd_jacobian(params, section_point(slv, y)) @ A
    return np.linalg.eigvals(A)


@pytest.fixture(scope="module")
def two_cycle():
    p = SW(gamma=0.017)
    g = sg.find_gait(p, sg.Passive(), period=2)
    assert g.converged, g.reason
    return p, g


def test_period_two_states_map_onto_each_other(two_cycle):
    p, g = two_cycle
    assert g.n_steps == 2 and g.states.shape == (2, 4) and np.array_equal(g.states[0], g.state)
    assert np.max(np.abs(g.states[0] - g.states[1])) > 1e-3  # a true 2-cycle, not the period-1 gait twice
    for a, b in ((0, 1), (1, 0)):
        tr = sg.simulate(p, sg.Passive(), g.states[a], steps=1)
        assert np.max(np.abs(tr.state[-1] - g.states[b])) < 1e-8
        assert abs(tr.t[-1] - g.periods[a]) < 1e-9
    tr = sg.simulate(p, sg.Passive(), g.states[1], steps=6)  # from the second state, the orbit walks on
    assert np.max(np.abs(tr.state[-1] - g.states[1])) < 1e-7
    assert g.periods.shape == (2,) and abs(g.periods.mean() - g.period) < 1e-12
    assert g.step_lengths.shape == (2,) and g.losses.shape == (2,) and abs(g.periods[0] - g.periods[1]) > 1e-3


def test_period_two_multipliers_are_the_product_of_step_jacobians(two_cycle):
    p, g = two_cycle
    fd = np.sort_complex(_fd_multipliers(p, g))
    ex = np.sort_complex(g.multipliers)
    assert np.max(np.abs(fd - ex)) < 1e-5, (fd, ex)


def test_period_one_gait_is_refused_as_a_period_two_one():
    p = SW(gamma=0.012)
    g1 = sg.find_gait(p, sg.Passive())
    g2 = sg.find_gait(p, sg.Passive(), g1, period=2)
    assert g1.n_steps == 1 and g1.states.shape == (1, 4) and not g2.converged and g2.status == "period_1"


@pytest.fixture(scope="module")
def first_flip():
    b = sg.bifurcations(SW(), sg.Passive(), "gamma", np.linspace(0.0140, 0.0160, 5))
    flips = b.of_kind("flip")
    assert len(flips) == 1, b.events
    return b, flips[0]


def test_refined_flip_has_a_multiplier_minus_one(first_flip):
    b, e = first_flip
    assert e.accuracy <= 1e-9 and abs(e.critical + 1) < 1e-9
    assert np.min(np.abs(e.gait.multipliers + 1)) < 1e-9
    assert e.gait.converged and e.gait.n_steps == 1


def test_central_differences_change_sign_across_the_flip(first_flip):
    """mu + 1 of the most negative multiplier, by central differences, has opposite signs 1e-7 either side."""
    _, e = first_flip
    signs = []
    for dg in (-1e-7, 1e-7):
        p = SW(gamma=e.value + dg)
        g = sg.find_gait(p, sg.Passive(), e.gait)
        mu = sg.floquet_multipliers(p, sg.Passive(), g.state, jacobian="central", fd_step=1e-6)
        signs.append(np.sign(np.min(mu.real) + 1))
    assert signs == [1.0, -1.0]


def test_first_flip_of_the_simplest_walker_at_garcias_slope(first_flip):
    """Garcia et al. 1998: stable period-1 gaits for 0 < gamma < 0.0151 (stated to 3 significant digits)."""
    _, e = first_flip
    assert abs(e.value - 0.0151) < 0.00005
    for gamma in (0.002, 0.008, 0.014):
        g = sg.find_gait(SW(gamma=gamma), sg.Passive())
        mu = sg.floquet_multipliers(SW(gamma=gamma), sg.Passive(), g.state, jacobian="central")
        assert np.max(np.abs(mu)) < 1, gamma


@pytest.fixture(scope="module")
def cascade():
    return sg.cascade(SW(gamma=0.010), sg.Passive(), "gamma", np.linspace(0.010, 0.0195, 20), levels=5)


def test_two_cycles_become_four_cycles_between_0017_and_0019(cascade):
    assert cascade.periods[:2] == (1, 2)
    assert 0.017 < cascade.values[1] < 0.019


def test_higher_flips_change_the_sign_of_central_difference_multipliers(cascade):
    """The period-2 and period-4 flips: (mu + 1) of central-difference multipliers of P^n changes sign."""
    for e in cascade.flips[1:3]:
        signs = []
        for dg in (-1e-7, 1e-7):
            p = SW(gamma=e.value + dg)
            g = sg.find_gait(p, sg.Passive(), e.gait, period=e.period)
            assert g.converged and g.n_steps == e.period
            signs.append(np.sign(np.min(_fd_multipliers(p, g).real) + 1))
        assert signs == [1.0, -1.0], e.period


def test_cascade_interval_ratios(cascade):
    """Garcia et al. 1998 give 5.9, 5.2, 4.6 for the first three ratios; the third is reproduced at its precision.

    The first two are not: this cascade has 5.26 and 4.69 (flips at gamma = 0.0150884, 0.0176694, 0.0181601,
    0.0182648, 0.0182873, each checked by central differences above).  The ratios fall towards Feigenbaum's
    4.669, as a generic cascade's do.
    """
    r = cascade.ratios
    assert r.size == 3 and cascade.periods == (1, 2, 4, 8, 16)
    assert abs(r[2] - 4.6) < 0.1
    assert r[0] > r[1] > 4.5 and abs(r[2] - sg.FEIGENBAUM) < 0.05


def test_chaos_at_00189_and_no_walking_above_0019(cascade):
    """gamma = 0.0189: the period-1, 2, 4 orbits (from the cascade's branches, re-solved there) are unstable, so the
    attractor Garcia et al. see there is none of them (the brute-force orbit diagram is tests/test_orbit*.py's);
    gamma = 0.0195: walks from next to the period-1 gait fall."""
    p = SW(gamma=0.0189)
    slv = solver(p, sg.Passive())
    for br in cascade.branches[:3]:
        k = int(np.argmin(np.abs(br.values - 0.0189)))
        assert abs(br.values[k] - 0.0189) < 6e-4
        g = sg.find_gait(p, sg.Passive(), slv.full(br.points[k]), period=br.period)
        assert g.converged and g.n_steps == br.period and not g.stable, br.period
        mu = _fd_multipliers(p, g)
        assert np.max(np.abs(mu)) > 1.1, br.period
    p = SW(gamma=0.0195)
    g = sg.find_gait(p, sg.Passive())
    for s in (1e-6, -1e-6):
        tr = sg.simulate(p, sg.Passive(), g.state * (1 + s), steps=3000, check=False)
        assert tr.status == "fell", tr.message


def test_bad_input_is_one_clear_error():
    with pytest.raises(InputError, match="unknown continuation parameter 'slope'"):
        sg.bifurcations(SW(), sg.Passive(), "slope", [0.01, 0.02])
    with pytest.raises(InputError, match="finite"):
        sg.bifurcations(SW(), sg.Passive(), "gamma", [0.01, math.nan])
    with pytest.raises(InputError, match="at least two"):
        sg.bifurcations(SW(), sg.Passive(), "gamma", [0.01])
    for bad in (0, -2, 1.5, True):
        with pytest.raises(InputError, match="period"):
            sg.find_gait(SW(), sg.Passive(), period=bad)
    with pytest.raises(InputError, match="period"):
        sg.bifurcations(SW(), sg.Passive(), "gamma", [0.01, 0.02], period=0)


def test_test_functions_on_matrices_with_known_multipliers():
    """Closed forms: r R(omega) (a rotation scaled by r) has the pair r e^{+-i omega}: the torus function is
    r^2 - 1 (zero on the unit circle), the flip and fold functions (r^2 + 1 +- 2 r cos omega) stay positive;
    diag(mu, 1/mu) has psi_torus = 0 for every real mu (a neutral saddle, which bifurcations does not report)."""
    from semifoot_gen.analysis.bifurcation import tests_of

    w = 0.7
    for r in (0.9, 1.1):
        mu = np.linalg.eigvals(r * np.array([[np.cos(w), -np.sin(w)], [np.sin(w), np.cos(w)]]))
        fold, flip, torus = tests_of(mu)
        assert abs(torus - (r * r - 1)) < 1e-12 and fold > 0 and flip > 0
        assert abs(flip - (r * r + 1 + 2 * r * np.cos(w))) < 1e-12
    assert abs(tests_of([3.0, 1 / 3.0])[2]) < 1e-12
    assert np.sign(tests_of([-0.9, 0.2])[1]) != np.sign(tests_of([-1.1, 0.2])[1])
    assert np.sign(tests_of([0.9, 0.2])[0]) != np.sign(tests_of([1.1, 0.2])[0])


def test_fold_of_the_convex_foot_family_is_a_turning_point():
    """The convex foot's UVPDW family in the offset e turns at a fold near e = -0.019 m (test_exact_derivatives.py):
    the refined fold has a multiplier +1, the branch never goes past it in e, and central-difference multipliers
    of the gait there have one within 1e-4 of 1."""
    P, C = sg.ConvexFootParams(rho0=0.4, gamma=0.0, e=-0.01), sg.UVPDW(phi=0.01)
    b = sg.bifurcations(P, C, "e", np.linspace(-0.01, -0.03, 5))
    folds = b.of_kind("fold")
    assert len(folds) == 1, b.events
    f = folds[0]
    assert f.turns and abs(f.critical - 1) < 1e-9 and f.accuracy <= 1e-9 and -0.021 < f.value < -0.017
    assert np.min(b.values) >= f.value - 1e-9 and b.values[-1] > f.value + 1e-3  # past the fold, back up in e
    mu = sg.floquet_multipliers(f.params, C, f.gait.state, jacobian="central")
    assert np.min(np.abs(mu - 1)) < 1e-4


@pytest.fixture(scope="module")
def compass_flip():
    """The benchmark's call (bench/bench_bifurcation.py): the Table I compass, passive, point feet, in slope."""
    b = sg.bifurcations(sg.CompassParams(gamma=0.05), sg.Passive(), "gamma", np.linspace(0.05, 0.1, 6), until="flip")
    (e,) = b.of_kind("flip")
    return b, e


def _cd_flip_sign(gamma, gait):
    """sign(mu + 1) of the most negative multiplier at gamma, all by central differences of whole steps: Newton
    with central differences from ``gait`` and the multipliers of the central-difference Jacobian."""
    p = sg.CompassParams(gamma=gamma)
    g = sg.find_gait(p, sg.Passive(), gait, jacobian="central")
    assert g.converged, g.reason
    mu = sg.floquet_multipliers(p, sg.Passive(), g.state, jacobian="central", fd_step=1e-6)
    return np.sign(np.min(mu.real) + 1)


def test_compass_flip_in_slope_is_the_central_difference_sign_change(compass_flip):
    """The flip refined in the parameter (analysis/bifurcation_refine.py: Newton at fixed slope, inverse
    interpolation of psi) lies within 1e-9 rad of where the central-difference multiplier crosses -1: mu + 1 has
    opposite signs at value -+ 1e-9 by a route without the variational equations, Hermite predictor or psi."""
    b, e = compass_flip
    assert b.ended == "until" and e.accuracy <= 1e-9 and abs(e.critical + 1) < 1e-9
    assert e.gait.converged and np.min(np.abs(e.gait.multipliers + 1)) < 1e-9
    assert [_cd_flip_sign(e.value + dg, e.gait) for dg in (-1e-9, 1e-9)] == [1.0, -1.0]
