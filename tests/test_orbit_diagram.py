"""Orbit diagrams and Lyapunov exponents, checked by routes that do not use the code under test.

* brute force: a plain ``simulate`` of the walker from the recorded start state gives the kept points;
* the Lyapunov spectrum of a period-1 gait is log |mu_i| of its Floquet multipliers (Newton's gait and its
  monodromy matrix), of a period-2 orbit 1/2 log |eig(J2 J1)| with J1, J2 central differences of whole
  steps (step_map_full, no derivative kernel);
* Garcia, Chatterjee, Ruina & Coleman (1998), "The simplest walking model", J. Biomech. Eng. 120: the
  period-1 gait is stable up to gamma ~ 0.0151, 2-cycles become 4-cycles between 0.017 and 0.019, the
  attractor is chaotic at 0.0189 and no walking persists above about 0.019;
* resume: a store whose chunk was never marked (what a killed run leaves) is completed to the
  uninterrupted result.
"""

from __future__ import annotations

import numpy as np
import pytest

import semifoot_gen as sg
from semifoot_gen import InputError, Passive, SimplestParams, orbit_diagram
from semifoot_gen.analysis.gait import step_map_full
from semifoot_gen.cli.main import main as cli

SECTION = [0, 2, 3]  # the simplest walker's section point: theta1, dtheta1, dtheta2 of its state


def _section(states):
    return np.asarray(states)[..., SECTION]


@pytest.fixture(scope="module")
def garcia():
    """One continuation along the simplest walker's slope, through every regime of Garcia et al. (1998)."""
    values = [0.0140, 0.0148, 0.0155, 0.0160, 0.0170, 0.0180, 0.0185, 0.0189, 0.0192, 0.0196]
    return orbit_diagram(SimplestParams(), Passive(), "gamma", values, transient=400, keep=64, progress=False)


def test_garcia_period_doubling_chaos_and_fall(garcia):
    ds = garcia
    distinct = dict(zip(np.round(ds.gamma.values, 5), ds.distinct.values))
    lam = dict(zip(np.round(ds.gamma.values, 5), ds.max_lyapunov.values))
    status = dict(zip(np.round(ds.gamma.values, 5), ds.status.values))
    # below the first period doubling (0.0151): the period-1 gait, one point, negative exponent
    assert distinct[0.014] == 1 and distinct[0.0148] == 1
    assert lam[0.014] < 0 and lam[0.0148] < 0
    # between 0.0152 and 0.017: the 2-cycle
    for g in (0.0155, 0.016, 0.017):
        assert distinct[g] == 2, (g, distinct[g])
        assert lam[g] < 0
    # 2-cycles become 4-cycles between 0.017 and 0.019 (the model: a 4-cycle at 0.0180)
    assert distinct[0.018] == 4 and lam[0.018] < 0
    assert distinct[0.0185] >= 4
    # the chaotic attractor at 0.0189: every kept point distinct, positive largest exponent
    assert distinct[0.0189] == ds.sizes["step"] and lam[0.0189] > 0.05
    # no walking above ~0.019, from the continued state nor from the (kicked) period-1 gait
    assert status[0.0192] != "walked" and status[0.0196] != "walked"
    assert np.isnan(lam[0.0192]) and distinct[0.0192] == 0


def test_each_value_continues_from_the_previous_one(garcia):
    """Value i starts where value i-1 ended: one more step (step_map_full at value i-1) from its last kept state."""
    ds = garcia
    starts = list(ds.start.values)
    assert starts[0] == "gait" and starts[1:8] == ["previous"] * 7
    for i in range(1, 8):
        g_prev = float(ds.gamma.values[i - 1])
        _, y = step_map_full(SimplestParams(gamma=g_prev), Passive(), ds.state.values[i - 1, -1])
        np.testing.assert_allclose(_section(ds.start_state.values[i]), _section(y), rtol=0, atol=1e-9)


def test_simulate_reproduces_the_kept_points(garcia):
    """At periodic values the kept states are those of a plain simulate from the recorded start state."""
    ds = garcia
    for g in (0.0140, 0.0160, 0.0180):
        row = ds.sel(gamma=g)
        T, K = ds.attrs["transient"], ds.sizes["step"]
        traj = sg.simulate(SimplestParams(gamma=g), Passive(), row.start_state.values, steps=T + K,
                           rtol=1e-10, atol=1e-12)
        hs = traj.impacts
        after = traj.events.of("heel_strike").state_plus  # post-impact state after step k, legs swapped
        np.testing.assert_allclose(row.state.values, after[T - 1 : T + K - 1], rtol=0, atol=1e-8, err_msg=str(g))
        np.testing.assert_allclose(row.period.values, np.diff(hs.t[T - 1 : T + K]), rtol=0, atol=1e-8)


def test_period1_exponents_are_log_floquet_multipliers():
    """A stable period-1 gait: lambda_i -> log |mu_i| (Newton's gait, its monodromy matrix's eigenvalues).

    The gait's multipliers at gamma = 0.010 are a complex pair and 0 (the impact fixes dtheta2 =
    cos(2 theta) dtheta1).  Each exponent of the pair oscillates about log |mu| with an O(1/K) amplitude;
    their sum is the growth of the area in the map's 2-D range, which every step multiplies by
    |mu1 mu2| exactly, so it must agree to rounding.
    """
    p = SimplestParams(gamma=0.010)
    mu = np.log(np.abs(sg.find_gait(p, Passive()).multipliers))
    for K in (200, 800):
        ds = orbit_diagram(p, Passive(), "gamma", [0.010], transient=100, keep=K, progress=False)
        lam = ds.lyapunov.values[0]
        assert lam[2] < -30
        assert np.max(np.abs(lam[:2] - mu[:2])) < 4.0 / K, (K, lam, mu)
        assert abs(lam[0] + lam[1] - mu[0] - mu[1]) < 1e-9


def _fd_jacobian(p, x, h=1e-6):
    """Central differences of whole steps (step_map_full) in the section coordinates."""
    J = np.empty((3, 3))
    for j in range(3):
        cols = []
        for s in (1, -1):
            y = x.copy()
            y[SECTION[j]] += s * h
            if j == 0:
                y[1] = 2 * p.gamma - y[0]  # the section: theta2 = 2 gamma - theta1
            st, yn = step_map_full(p, Passive(), y, rtol=1e-12, atol=1e-13)
            assert st == "walked"
            cols.append(yn[SECTION])
        J[:, j] = (cols[0] - cols[1]) / (2 * h)
    return J


def test_period2_exponents_are_half_log_of_the_two_step_map():
    p = SimplestParams(gamma=0.016)
    ds = orbit_diagram(p, Passive(), "gamma", [0.016], transient=400, keep=800, progress=False)
    s = ds.state.values[0]
    x1, x2 = s[-2], s[-1]
    assert np.max(np.abs(_section(x1) - _section(x2))) > 1e-3  # two distinct points
    np.testing.assert_allclose(s[-3], x2, atol=1e-9)  # period 2
    _, y = step_map_full(p, Passive(), x1)
    np.testing.assert_allclose(y, x2, atol=1e-8)  # P(x1) = x2
    mu2 = np.sort(np.abs(np.linalg.eigvals(_fd_jacobian(p, x2) @ _fd_jacobian(p, x1))))[::-1]
    lam = ds.lyapunov.values[0]
    np.testing.assert_allclose(lam[:2], 0.5 * np.log(mu2[:2]), rtol=0, atol=4.0 / 800)


def _run(store=None, **kw):
    return orbit_diagram(SimplestParams(), Passive(), "gamma", [0.012, 0.016, 0.018, 0.0195], transient=50, keep=8,
                         chunk=2, store=store, progress=False, **kw)


def assert_same(a, b):
    for name in a.data_vars:
        np.testing.assert_array_equal(a[name].values, b[name].values, err_msg=name)


@pytest.fixture(scope="module")
def scheduler():
    """One Dask cluster (1 worker process) for every store test here: none starts its own."""
    from distributed import LocalCluster

    with LocalCluster(n_workers=1, threads_per_worker=1, processes=True, dashboard_address=":0") as cluster:
        yield cluster.scheduler_address


def test_store_on_dask_equals_in_process_and_resumes(tmp_path, scheduler):
    import zarr

    ref = _run()
    path = tmp_path / "orbit.zarr"
    ds = _run(path, scheduler=scheduler).load()
    assert_same(ref, ds)
    assert ds.gamma.attrs["units"] == "rad" and ds.period.attrs["units"] == "s"
    assert "transient" in ds.attrs and '"kind": "orbit_diagram"' in ds.attrs["provenance"]
    # what a run killed before chunk 1 was marked leaves: its marker 0 and its values not (all) written
    g = zarr.open_group(str(path), mode="r+", zarr_format=2)
    g["chunk_writes"][1] = 0
    g["status"][2:4] = ""
    g["state"][2:4] = np.nan
    resumed = _run(path, scheduler=scheduler).load()
    assert_same(ref.drop_vars("chunk_writes"), resumed.drop_vars("chunk_writes"))
    np.testing.assert_array_equal(resumed.chunk_writes.values, [1, 1])
    with pytest.raises(InputError, match="different"):
        orbit_diagram(SimplestParams(), Passive(), "gamma", [0.012, 0.016, 0.018, 0.0195], transient=50, keep=9,
                      chunk=2, store=path, progress=False, scheduler=scheduler)


@pytest.mark.parametrize("kw, words", [
    (dict(name="beta"), "unknown axis 'beta'"),
    (dict(values=[0.01, float("nan")]), "not finite"),
    (dict(values=[]), "no values"),
    (dict(keep=0), "keep=0"),
    (dict(transient=-1), "transient=-1"),
    (dict(keep=2.5), "keep=2.5"),
    (dict(start=[0.1, float("nan"), 0.2]), "start"),
    (dict(values=[0.01, 0.9]), "gamma=0.9"),
    (dict(chunk=0), "chunk=0"),
])
def test_bad_input_is_refused_with_the_reason(kw, words):
    args = dict(name="gamma", values=[0.010, 0.011], transient=1, keep=1)
    args.update(kw)
    with pytest.raises((InputError, sg.ParameterError), match=words.replace("(", r"\(")):
        orbit_diagram(SimplestParams(), Passive(), args.pop("name"), args.pop("values"), progress=False, **args)


def test_cli_writes_store_and_figure_and_refuses_bad_input(tmp_path, capsys, scheduler):
    out, fig = tmp_path / "o.zarr", tmp_path / "o.png"
    base = ["orbit-diagram", "--model", "simplest", "--transient", "20"]
    argv = base + ["--axis", "gamma=0.012,0.016", "--keep", "4", "--out", str(out), "--plot", str(fig),
                   "--scheduler", scheduler]
    assert cli(argv) == 0
    assert fig.stat().st_size > 1000 and "2 values of gamma, 2 walked" in capsys.readouterr().out
    assert sg.open_orbit(out).sizes["step"] == 4
    assert cli(argv + ["-q"]) == 0  # resumed: nothing to do
    ok_axis = ["--axis", "gamma=0.012,0.016"]
    for bad, words in ((ok_axis + ["--keep", "0"], "keep=0"), (["--axis", "gamma=0.01:0.02"], "START:STOP:NUM"),
                       (["--axis", "zeta=0.01,0.02"], "unknown axis"), (ok_axis + ["-p", "R=-1"], "R=-1"),
                       (ok_axis + ["--axis", "R=0,0.1"], "one --axis"), (ok_axis + ["--plot", "x.gif"], ".png")):
        assert cli(base + ["--out", str(tmp_path / "b.zarr"), "-q"] + bad) == 2, bad
        assert words in capsys.readouterr().err
    assert not (tmp_path / "b.zarr").exists()


FOUR_CYCLE = [0.01780, 0.01785, 0.01790, 0.01795, 0.01800]  # between the flips 0.0176694 and 0.0181601 (cascade)


@pytest.fixture(scope="module")
def four_cycle_sweeps():
    """The 4-cycle range after a stable period-1 value, as one sequential chunk and in chunks of 2."""
    values = [0.0150] + FOUR_CYCLE
    kw = dict(transient=100, keep=24, progress=False)
    one = orbit_diagram(SimplestParams(), Passive(), "gamma", values, chunk=len(values), **kw)
    two = orbit_diagram(SimplestParams(), Passive(), "gamma", values, chunk=2, **kw)
    return one, two


def test_small_chunks_show_the_sweeps_attractor(four_cycle_sweeps):
    """Garcia et al. (1998): 2-cycles become 4-cycles between gamma = 0.017 and 0.019; here inside the 4-cycle
    range of this model's cascade.  A chunk that starts there (its period-1 gait unstable) must find what the
    single sweep (no chunk starts but the first) finds: every value walks, 4 distinct points, the same ones."""
    one, two = four_cycle_sweeps
    assert list(one.status.values) == ["walked"] * 6 and list(two.status.values) == ["walked"] * 6
    assert list(one.distinct.values[1:]) == [4] * 5
    assert list(two.distinct.values[1:]) == [4] * 5
    assert [two.start.values[i] for i in (2, 4)] == ["ramp from 0.015"] * 2
    for i in range(1, 6):
        a, b = (np.unique(_section(ds.state.values[i, -4:]).round(6), axis=0) for ds in (one, two))
        np.testing.assert_allclose(a, b, rtol=0, atol=2e-6, err_msg=str(one.gamma.values[i]))


def test_a_ramp_that_falls_falls_back_to_the_kicked_gait_and_says_so():
    """Past the fall (gamma ~ 0.019, Garcia et al.) the ramp through 0.0196 falls: the start says so."""
    ds = orbit_diagram(SimplestParams(), Passive(), "gamma", [0.0150, 0.0196, 0.0197], transient=50, keep=4,
                       chunk=2, progress=False)
    assert ds.start.values[2] == "gait, kicked, ramp fell" and ds.status.values[2] != "walked"
