"""The orbit diagram's compiled kept walk and QR growth (hybrid/orbit_walk.py), against independent routes.

* qr_log_growth: numpy's LAPACK QR (np.linalg.qr) of the same products, and the closed form
  sum_i lambda_i = mean log |det J_k| (the volume growth);
* walk_kept: one Solver.step (hybrid/newton.py's step_map_var called from Python) per step, bit for bit,
  and simulate's heel-strike states;
* warm.compile_engine types both kernels as orbit_diagram calls them (no compilation left for a first use).
"""

from __future__ import annotations

import numpy as np
import pytest

from semifoot_gen import Passive, SimplestParams, find_gait, orbit_diagram, simulate
from semifoot_gen.analysis.gait import solver
from semifoot_gen.analysis.lyapunov import lyapunov_spectrum
from semifoot_gen.hybrid import layout as L
from semifoot_gen.hybrid import orbit_walk as OW


def _numpy_sums(J, align):
    Q, acc = np.eye(J.shape[1]), np.zeros(J.shape[1])
    for k, Jk in enumerate(J):
        Q, R = np.linalg.qr(Jk @ Q)
        if k >= align:
            acc += np.log(np.abs(np.diag(R)))
    return acc


@pytest.mark.parametrize("d", [1, 2, 3, 5])
def test_qr_log_growth_is_numpys_qr(d):
    rng = np.random.default_rng(d)
    J = rng.normal(size=(60, d, d)) * np.exp(rng.normal(size=(60, 1, 1)))
    for align in (0, 15):
        got = OW.qr_log_growth(J, align)
        np.testing.assert_allclose(got, _numpy_sums(J, align), rtol=1e-12, atol=1e-10)
        vol = np.sum(np.log(np.abs(np.linalg.det(J[align:]))))
        assert abs(np.sum(got) - vol) < 1e-9 * max(1.0, abs(vol))


def test_a_zero_direction_gives_minus_infinity():
    J = np.zeros((10, 3, 3))
    J[:, :2, :2] = [[0.5, 0.2], [-0.1, 0.4]]  # the third column and row zero: rank 2
    lam = lyapunov_spectrum(J)
    assert lam[2] == -np.inf and np.all(np.isfinite(lam[:2]))
    np.testing.assert_allclose(lam[:2], np.sort(np.log(np.abs(np.linalg.eigvals(J[0, :2, :2]))))[::-1], atol=0.1)


def test_walk_kept_is_the_step_map_step_by_step():
    p = SimplestParams(gamma=0.016)
    slv = solver(p, Passive(), rtol=1e-10, atol=1e-12)
    m, e = slv.model, slv.eng
    x0 = slv.section(find_gait(p, Passive()).state) + 1e-4  # off the unstable period-1 gait: onto the 2-cycle
    st, k, Y, T, DP, xn = OW.walk_kept(*m.funcs, *e.jac_funcs, x0, e.p, e.c, e.opts, m.n_state, m.n_aux, 12)
    assert st == L.WALKED and k == 12
    x = x0
    for i in range(12):
        s, x1, J, EV, _ = slv.step(x)
        assert s == L.WALKED
        np.testing.assert_array_equal(Y[i], slv.full(x))
        assert T[i] == EV[-1, L.EV_T]
        np.testing.assert_array_equal(DP[i], J)
        x = x1
    np.testing.assert_array_equal(xn, x)
    traj = simulate(p, Passive(), slv.full(x0), steps=12, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(Y[1:], traj.events.of("heel_strike").state_plus[:11], rtol=0, atol=1e-9)


def test_walk_kept_stops_at_a_fall_with_the_steps_walked():
    p = SimplestParams(gamma=0.0196)  # no walking above about 0.019 (Garcia et al. 1998)
    slv = solver(p, Passive(), rtol=1e-10, atol=1e-12)
    m, e = slv.model, slv.eng
    x0 = slv.section(find_gait(SimplestParams(gamma=0.018), Passive()).state)
    st, k, Y, T, DP, xn = OW.walk_kept(*m.funcs, *e.jac_funcs, x0, e.p, e.c, e.opts, m.n_state, m.n_aux, 400)
    assert m.status_name(st) == "fell" and 0 < k < 400
    assert np.all(np.isfinite(Y[:k])) and np.all(np.isnan(Y[k:])) and np.all(np.isnan(DP[k:]))


def test_compile_engine_types_the_kernels_as_orbit_diagram_calls_them():
    import semifoot_gen.warm as warm

    orbit_diagram(SimplestParams(), Passive(), "gamma", [0.012], transient=1, keep=2, progress=False)
    used = {d: set(d.signatures) for d in (OW.walk_kept, OW.qr_log_growth)}
    assert all(used.values())
    warm.compile_engine()
    for d, sigs in used.items():
        assert set(d.signatures) == sigs, f"{d.py_func.__name__}: compile_engine typed it differently"
