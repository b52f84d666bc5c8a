"""Robustness on rough ground: terrain walks, the rimless wheel's exact step map, MFPT, the gait sensitivity norm.

Reference values: the rimless wheel's MFPT against an exact Monte Carlo written here from the physics
(hub height and speed, not the module's formulas); the model's integrated step map against the closed
form; the GSN against finite differences of terrain simulations.
"""

import math

import numpy as np
import pytest

from semifoot_gen import CompassParams, InputError, Passive, find_gait, simulate
from semifoot_gen.analysis.gsn import gait_sensitivity_norm, step_length
from semifoot_gen.analysis.mfpt import mfpt, mfpt_monte_carlo
from semifoot_gen.analysis.terrain import Ground, height_terrain, slope_terrain
from semifoot_gen.analysis.engine import prepare
from semifoot_gen.models.rimless import terrain as RT
from semifoot_gen.models.rimless.params import RimlessParams


def independent_wheel_mc(gamma0, sigma, runs, seed, n=8, l=1.0, g=9.81, cap=100_000):
    """Steps completed before the fall of a point-mass-hub rimless wheel, slopes N(gamma0, sigma^2) per step.

    The hub moves on a circle of radius l about the contact; the speed v of the hub obeys
    v^2 / 2 + g l cos(theta) = const in stance; at a strike the new contact's angular momentum
    M l v cos(2 alpha) is kept.  Start: the steady rolling of the constant slope gamma0.
    """
    a = math.pi / n
    # steady rolling: v+^2 = cos^2(2a) (v+^2 + 2 g l (cos(g0 - a) - cos(g0 + a)))
    c2 = math.cos(2 * a) ** 2
    v2 = c2 * 2 * g * l * (math.cos(gamma0 - a) - math.cos(gamma0 + a)) / (1 - c2)
    rng = np.random.default_rng(seed)
    v2 = np.full(runs, v2)
    prev = np.full(runs, gamma0)
    count = np.zeros(runs, int)
    live = np.arange(runs)
    for _ in range(cap):
        if live.size == 0:
            break
        new = gamma0 + sigma * rng.standard_normal(live.size)
        start, end = prev[live] - a, new + a
        top = np.clip(0.0, start, np.maximum(start, end))  # the highest hub point on the way
        vault = v2[live] - 2 * g * l * (np.cos(top) - np.cos(start)) > 0
        ok = vault & (end > start)
        v_end2 = v2[live] + 2 * g * l * (np.cos(start) - np.cos(end))
        v2[live] = c2 * v_end2
        prev[live] = new
        count[live[ok]] += 1
        live = live[ok]
    return count


@pytest.mark.parametrize("gamma0,sigma", [(0.1, 0.05), (0.15, 0.05), (0.2, 0.1), (0.08, 0.08)])
def test_rimless_mfpt_matches_independent_exact_monte_carlo(gamma0, sigma):
    runs = 20000 if gamma0 != 0.15 else 4000
    steps = independent_wheel_mc(gamma0, sigma, runs, seed=11)
    mean, se = steps.mean(), steps.std(ddof=1) / math.sqrt(runs)
    r = mfpt(RimlessParams(gamma=gamma0), Passive(), slope_terrain(sigma))
    assert r.method == "exact" and r.converged
    for cells, value, _ in r.convergence:  # every mesh of the study is past convergence here
        assert abs(value - mean) < 3 * se, (cells, value, mean, se)
    mc = mfpt_monte_carlo(RimlessParams(gamma=gamma0), Passive(), slope_terrain(sigma), runs=runs, seed=5)
    assert abs(mc.mfpt - mean) < 3 * math.hypot(se, mc.se)


def test_rimless_mfpt_grows_as_noise_shrinks():
    values = [mfpt(RimlessParams(gamma=0.12), Passive(), slope_terrain(s)).mfpt for s in (0.08, 0.05, 0.035, 0.025)]
    assert all(b > 1.5 * a for a, b in zip(values, values[1:])), values
    meta = mfpt(RimlessParams(gamma=0.12), Passive(), slope_terrain(0.03))
    assert meta.qsd.sum() == pytest.approx(1.0) and 0 < meta.lambda2 < 1
    assert meta.mfpt_metastable == pytest.approx(1 / (1 - meta.lambda2))


def test_rimless_wheel_that_cannot_vault_walks_zero_steps():
    # on 0.05 rad the steady-rolling rate of a hub point mass is too slow to vault the vertical
    assert mfpt(RimlessParams(gamma=0.05), Passive(), slope_terrain(0.05)).mfpt == 0.0
    assert independent_wheel_mc(0.05, 0.05, 100, 0).max() == 0


def test_rimless_integrated_step_map_matches_closed_form():
    p = RimlessParams(gamma=0.1)
    gait = find_gait(p, Passive())
    assert gait.state[1] == pytest.approx(RT.fixed_point(p), rel=1e-10)
    slopes = 0.1 + 0.03 * np.random.default_rng(4).standard_normal(12)
    tr = simulate(p, Passive(), gait.state, steps=12, terrain=slope_terrain(0.03), disturbances=slopes,
                  rtol=1e-12, atol=1e-13, check=False)
    w, prev = gait.state[1], 0.1
    for k in range(tr.steps):
        w, ok = RT.step(p, w, prev, slopes[k])
        prev = slopes[k]
        assert ok and float(w) == pytest.approx(tr.impacts.dtheta_plus[k, 0], rel=1e-10, abs=1e-12)
    # where the integrated wheel rolls back, the closed form fails in the same step
    if tr.status != "walked":
        assert not RT.step(p, w, prev, slopes[tr.steps])[1]
    assert RT.walk(p, gait.state[1], 0.1, slopes) == tr.steps


def test_terrain_walks_are_seeded_and_reproducible():
    p = RimlessParams(gamma=0.1)
    gait = find_gait(p, Passive())
    a = simulate(p, Passive(), gait.state, steps=8, terrain=slope_terrain(0.02), seed=7, check=False)
    b = simulate(p, Passive(), gait.state, steps=8, terrain=slope_terrain(0.02), seed=7, check=False)
    c = simulate(p, Passive(), gait.state, steps=8, terrain=slope_terrain(0.02), seed=8, check=False)
    assert np.array_equal(a.disturbances, b.disturbances) and np.array_equal(a.t, b.t)
    assert not np.array_equal(a.disturbances, c.disturbances)
    flat = simulate(p, Passive(), gait.state, steps=8, rtol=1e-12, atol=1e-13)
    zero = simulate(p, Passive(), gait.state, steps=8, terrain=slope_terrain(0.0), seed=1, rtol=1e-12, atol=1e-13)
    assert np.allclose(flat.impacts.dtheta_plus, zero.impacts.dtheta_plus, rtol=0, atol=1e-12)


def test_height_terrain_lands_on_the_raised_foothold():
    p = CompassParams(gamma=math.radians(3.0), R=0.3)
    gait = find_gait(p, Passive())
    h = np.array([0.001, -0.001, 0.0005])
    tr = simulate(p, Passive(), gait.state, steps=3, terrain=height_terrain(0.003), disturbances=h,
                  rtol=1e-12, atol=1e-13)
    eng = prepare(p, Passive())
    hs = tr.events.of("heel_strike")
    for k in range(3):
        th = hs.state_minus[k]
        clear = (p.l - p.R) * (math.cos(th[0] - p.gamma) - math.cos(th[1] - p.gamma))
        assert clear == pytest.approx(h[k], abs=1e-9)
        # the post-impact state is the capability's section point over the height step
        y = Ground(eng, "height").full(eng.model.section_point(hs.state_plus[k], eng.p), h[k])
        assert np.allclose(y, hs.state_plus[k], atol=1e-9)


def test_terrain_bad_input_is_named():
    with pytest.raises(InputError, match="sigma"):
        slope_terrain(-1.0)
    with pytest.raises(InputError, match="kind"):
        from semifoot_gen.analysis.terrain import Terrain

        Terrain("ice", 0.1)
    p = RimlessParams(gamma=0.1)
    with pytest.raises(InputError, match="disturbances"):
        simulate(p, Passive(), [p.gamma - p.alpha, 1.2], steps=3, terrain=slope_terrain(0.01), disturbances=[0.1])


def _fd_indicators(p, gait, kind, eps, K=100):
    eng = prepare(p, Passive())
    ground = Ground(eng, kind)
    mu = p.gamma if kind == "slope" else 0.0
    terrain = slope_terrain(0.0) if kind == "slope" else height_terrain(0.0)
    out = []
    for s in (1, -1):
        d = np.full(K, mu)
        d[0] += s * eps
        tr = simulate(p, Passive(), gait.state, steps=K, terrain=terrain, disturbances=d, rtol=1e-13, atol=1e-14,
                      record=False)
        T = np.diff(np.concatenate([[0.0], tr.impacts.t]))
        hs = tr.events.of("heel_strike")
        L = np.array([step_length(eng.model, hs.state_minus[k], ground.vectors(d[k])[0]) for k in range(K)])
        out.append(np.stack([T, L, L / T], axis=1))
    return (out[0] - out[1]) / (2 * eps)


@pytest.mark.parametrize("R", [0.0, 0.3])
@pytest.mark.parametrize("kind", ["slope", "height"])
def test_gsn_matches_finite_difference_simulations(R, kind):
    p = CompassParams(gamma=math.radians(3.0), R=R)
    gait = find_gait(p, Passive())
    fd = _fd_indicators(p, gait, kind, 1e-5)
    for j, name in enumerate(("step_time", "step_length", "speed")):
        g = gait_sensitivity_norm(p, Passive(), gait, kind, name)
        assert g.gsn == pytest.approx(math.sqrt(np.sum(fd[:, j] ** 2)), rel=1e-6), name
    both = gait_sensitivity_norm(p, Passive(), gait, kind, ("step_time", "speed"))
    assert both.gsn == pytest.approx(math.hypot(gait_sensitivity_norm(p, Passive(), gait, kind, "step_time").gsn,
                                                gait_sensitivity_norm(p, Passive(), gait, kind, "speed").gsn))


def test_gsn_bad_input_is_named():
    p = CompassParams(gamma=math.radians(3.0))
    gait = find_gait(p, Passive())
    with pytest.raises(InputError, match="disturbance"):
        gait_sensitivity_norm(p, Passive(), gait, "wind")
    with pytest.raises(InputError, match="indicator"):
        gait_sensitivity_norm(p, Passive(), gait, "slope", "elegance")


def test_cli_mfpt_and_gsn_write_json_with_provenance(tmp_path):
    import json

    from semifoot_gen.cli.main import main as cli

    out = tmp_path / "m.json"
    assert cli(["mfpt", "--model", "rimless", "-p", "gamma=0.12", "--sigma", "0.05", "-o", str(out)]) == 0
    rec = json.loads(out.read_text())
    assert rec["data"]["method"] == "exact" and rec["data"]["mfpt"] > 10 and "provenance" in rec
    direct = mfpt(RimlessParams(gamma=0.12), Passive(), slope_terrain(0.05)).mfpt
    assert rec["data"]["mfpt"] == pytest.approx(direct, rel=1e-12)
    out = tmp_path / "g.json"
    assert cli(["gsn", "--model", "compass", "--controller", "passive", "-p", "gamma=0.05", "-o", str(out)]) == 0
    assert json.loads(out.read_text())["data"]["gsn"] > 0
    assert cli(["mfpt", "--model", "rimless", "--sigma", "-1"]) == 2
    out = tmp_path / "b.json"
    assert cli(["basin", "--model", "compass", "--controller", "passive", "-p", "gamma=0.05", "--grid", "5",
                "-o", str(out)]) == 0
    assert json.loads(out.read_text())["data"]["outcome"][2][2] == 1 and out.with_suffix(".png").exists()
    assert cli(["basin", "--model", "compass", "--controller", "passive", "-p", "gamma=0.05", "--plane", "x,y"]) == 2


def _every_model():
    from semifoot_gen.models import registry

    return [m.name for m in registry.models()]


@pytest.mark.parametrize("name", _every_model())
def test_every_model_walks_on_terrain_or_says_why(name):
    """Slope terrain runs for every model with a slope; height terrain runs or is one CapabilityError."""
    from semifoot_gen import CapabilityError, WalkingError
    from semifoot_gen.models.registry import model_named

    from semifoot_gen import UVPDW

    model = model_named(name)
    ctrl = UVPDW(phi=0.015) if "uvpdw" in model.controllers else Passive()
    params, ctrl = model.anchors(model.params_class(), ctrl)[0]  # the walker tests/test_models.py uses
    gait = find_gait(params, ctrl)
    assert gait.converged, gait.reason
    run = simulate(params, ctrl, gait.state, steps=3, terrain=slope_terrain(0.0), seed=0)
    flat = simulate(params, ctrl, gait.state, steps=3)
    assert np.allclose(run.impacts.t, flat.impacts.t, rtol=1e-9, atol=1e-12)
    if any(o.name == "scuff_tol" for o in model.options):
        # known limitation (analysis/terrain.py): behind the stance foothold the ground is taken as the new
        # plane, so a scuff-checking model's trailing foot starts below a steeper new plane
        with pytest.raises(WalkingError, match="scuffed"):
            simulate(params, ctrl, gait.state, steps=3, terrain=slope_terrain(1e-4), seed=0)
        return
    rough = simulate(params, ctrl, gait.state, steps=3, terrain=slope_terrain(1e-4), seed=0)
    assert rough.disturbances.shape == (3,) and not np.allclose(rough.impacts.t, flat.impacts.t, rtol=0, atol=1e-13)
    try:
        simulate(params, ctrl, gait.state, steps=2, terrain=height_terrain(1e-4), seed=0)
    except CapabilityError as exc:
        assert "foothold_height" in str(exc)
    except WalkingError:  # pragma: no cover
        pytest.fail(f"the {name} model fell on 0.1 mm height terrain")


def test_basin_contains_its_fixed_point_and_its_boundary_is_confirmed_by_simulate():
    from semifoot_gen.analysis.basin import FELL, REACHED, basin

    p = CompassParams(gamma=math.radians(3.0))
    gait = find_gait(p, Passive())
    b = basin(p, Passive(), gait, plane=("theta1", "dtheta1"), grid=(9, 9), max_steps=150)
    assert b.outcome[4, 4] == REACHED  # the centre cell is the fixed point itself
    assert 0 < b.area < np.prod([2 * h for h in b.half_widths]) and 0 < b.disc_radius <= 1
    eng = prepare(p, Passive())
    checked = 0
    for i in range(9):
        for j in range(9):
            nb = b.outcome[max(i - 1, 0) : i + 2, max(j - 1, 0) : j + 2]
            if not (np.any(nb == REACHED) and np.any(nb == FELL)) or b.outcome[i, j] not in (FELL, REACHED):
                continue
            y0 = eng.model.full_state(b.cell_state((i, j)), eng.p)
            run = simulate(p, Passive(), y0, steps=int(b.steps[i, j]) + 5, check=False)
            if b.outcome[i, j] == FELL:
                assert not run.ok and run.steps == b.steps[i, j]
            else:
                x_end = eng.model.section_point(run.events.state_plus[-1], eng.p)
                assert run.ok and np.allclose(x_end, b.fixed_point, rtol=0, atol=1e-5)
            checked += 1
    assert checked >= 4


def test_compass_height_terrain_chain_agrees_with_its_monte_carlo():
    """The generic chain against the walker's own Monte Carlo (independent: seeded walks of the step map, no mesh),
    within 3 standard errors at every mesh size, for the compass on 5 mm height terrain (3 deg, R = 0.3 m)."""
    p = CompassParams(gamma=math.radians(3.0), R=0.3)
    terrain = height_terrain(0.005)
    mc = mfpt_monte_carlo(p, Passive(), terrain, runs=3000, max_steps=2000, seed=11)
    assert mc.censored == 0
    res = mfpt(p, Passive(), terrain, mesh=(50, 100), nodes=8, box_walks=100)
    assert res.method == "step_map" and res.converged, res.convergence
    for cells, value, _ in res.convergence:
        assert abs(value - mc.mfpt) <= 3 * mc.se, (cells, value, mc.mfpt, mc.se)
