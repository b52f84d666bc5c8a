"""Every public analysis on every registered model (the registry is the parameter list).

A model registered tomorrow is run through all of this the day it is
registered.  References are model-independent facts: a fixed point maps to
itself, the energy balance of a steady gait closes, the Floquet multipliers
do not depend on which route computed them, a section point survives the
round trip through the full state, the trajectory's world-frame energy jumps
only at impacts.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import semifoot_gen as sg
from semifoot_gen.models.registry import models

MODELS = models()
IDS = [m.name for m in MODELS]


def anchor(model):
    """A walker of the model and its controller (UVPDW where the model has a hip to drive, else passive on its
    slope) where the model's guesses find a gait."""
    params = model.params_class()
    ctrl = sg.UVPDW(phi=0.015) if "uvpdw" in model.controllers else sg.Passive()
    return model.anchors(params, ctrl)[0]


def slope_axis(params, ctrl):
    """The map's second axis and its value: the virtual slope phi under UVPDW, the slope gamma when passive."""
    return ("phi", ctrl.phi) if ctrl.name == "uvpdw" else ("gamma", params.gamma)


@pytest.fixture(scope="module", params=MODELS, ids=IDS)
def case(request):
    model = request.param
    params, ctrl = anchor(model)
    gait = sg.find_gait(params, ctrl)
    assert gait.converged, f"{model.name}: {gait.reason}"
    return model, params, ctrl, gait


def test_every_gait_field_is_filled(case):
    model, params, ctrl, g = case
    assert g.model == model.name and g.state.shape == (model.n_state,) and g.pre_impact.shape == (model.n_state,)
    for name in ("period", "step_length", "speed", "alpha", "energy_loss", "residual", "com_advance", "energy_input",
                 "loss_fraction", "heel_strike_loss", "max_multiplier"):
        assert math.isfinite(getattr(g, name)), name
    assert g.multipliers.shape == (model.n_section,) and g.jacobian.shape == (model.n_section,) * 2
    # knee-strike loss: a number exactly for models with a knee-strike event (NaN by design otherwise)
    assert math.isfinite(g.knee_strike_loss) == ("knee_strike" in model.events)
    assert g.residual < 1e-9 and g.found_by


def test_energy_balance_of_the_steady_gait(case):
    """Per step, energy fed in (eq. 2: M g tan(phi) dX_g) equals the impact losses."""
    model, params, ctrl, g = case
    assert abs(g.balance_residual) < 1e-8 * g.energy_loss
    assert g.energy_loss == pytest.approx(g.heel_strike_loss + np.nan_to_num(g.knee_strike_loss), rel=1e-12)


def test_multipliers_agree_between_routes(case):
    """The exact multipliers (the variational equations' monodromy: g.multipliers and floquet_multipliers' default)
    against an independent route, central differences of the model's own step map (whole steps, no derivative
    kernel).  Their error is c h^2 + O(h^4) down to the integrator's noise, with c a property of each model's step
    map (measured: <= 3e-9 at h = 1e-5 for compass, kneed, convex; 1.3e-6 for the simplest walker, whose error
    falls exactly 100x per decade of h).  Richardson's extrapolation (4 D(h/2) - D(h)) / 3 removes the h^2 term,
    so it must meet the exact multipliers to 1e-8 for every model; a wrong saltation term is off by 1e-2."""
    model, params, ctrl, g = case
    exact = np.sort_complex(g.multipliers)
    np.testing.assert_allclose(np.sort_complex(sg.floquet_multipliers(params, ctrl, g.state)), exact, rtol=0, atol=1e-14)
    h = 1e-5
    fd, fd2 = (np.sort_complex(sg.floquet_multipliers(params, ctrl, g.state, jacobian="central", fd_step=s))
               for s in (h, h / 2))
    np.testing.assert_allclose((4.0 * fd2 - fd) / 3.0, exact, rtol=0, atol=1e-8, err_msg=f"{model.name}: Richardson")
    np.testing.assert_allclose(fd2, exact, rtol=0, atol=1e-5, err_msg=f"{model.name}, fd_step={h / 2}")
    # a central Newton Jacobian finds the same gait
    g2 = sg.find_gait(params, ctrl, g.state, jacobian="central", halvings=30)
    np.testing.assert_allclose(g2.state, g.state, atol=1e-9)


def test_simulation_of_the_gait_repeats_it(case):
    model, params, ctrl, g = case
    tr = sg.simulate(params, ctrl, g.state, steps=2)
    assert tr.ok and tr.steps == 2 and tr.theta.shape[1] == model.n_dof
    assert tr.modes == model.modes and set(np.unique(tr.phase)) <= set(range(len(model.modes)))
    np.testing.assert_allclose(tr.state[-1], g.state, atol=1e-8)  # the last sample opens step 2: the gait again
    assert tr.impacts.t.size == 2 and np.all(tr.impacts.energy_change < 0)
    assert tr.impacts.t[0] == pytest.approx(g.period, rel=1e-9)
    # world-frame energy: constant up to the controller's input inside phases, jumps only by the impact losses
    k = params.M * params.g * math.tan(ctrl.phi) if ctrl.name == "uvpdw" else 0.0
    for s in range(2):
        for ph in range(len(model.modes)):
            sel = (tr.step == s) & (tr.phase == ph)
            if sel.sum() > 2:
                np.testing.assert_allclose(tr.E[sel] - tr.E[sel][0], k * (tr.X_g[sel] - tr.X_g[sel][0]), atol=1e-8)
    if model.event_kind is None:  # one event per mode, every mode visited each step
        assert tr.events.t.size == 2 * len(model.events)
    else:  # modes visited as the contact needs (convex: sole-end switches); one heel-strike per step
        assert np.count_nonzero(tr.events.kind == "heel_strike") == 2
    assert np.isfinite(tr.u_H).all() and np.isfinite(tr.clearance).all()


def test_continuation_and_map(case):
    model, params, ctrl, g = case
    R = model.foot_size(params)
    fam = sg.continuation(params, ctrl, model.foot_field, [R, R * 0.97, R * 0.94], guess=g)
    assert fam.converged.all() and fam.states.shape == (3, model.n_state)
    axis, v = slope_axis(params, ctrl)
    fam2 = sg.continuation(params, ctrl, axis, [v, v * 1.05], guess=g)
    assert fam2.converged.all()
    m = sg.gait_map(params, R=[R, R * 0.95], phi=[v], controller=ctrl, progress=False)
    assert m.exists.all() and m.state.shape == (2, 1, model.n_state)
    # the same fixed point: Newton stops at a residual below 1e-11 (find_gait's tol), the map's point from its own
    # start; with multipliers <= 0.6 in modulus two such points differ by < 1e-11 / (1 - 0.6), far below 1e-9
    np.testing.assert_allclose(m.state[0, 0], g.state, rtol=0, atol=1e-9)


def _com_velocity(model, params, y, h=1e-6):
    """World-frame CoM velocity (X, Z) [m/s] from the position kernels com_x, com_z alone (a central difference
    along dtheta, error ~ h^2; no velocity or force kernel)."""
    K, nd, p = model.kernels, model.n_dof, model.vector(params)
    th, dth = np.asarray(y[:nd], float), np.asarray(y[nd:], float)
    up, dn = th + h * dth, th - h * dth
    return np.array([K.com_x(up, p) - K.com_x(dn, p), K.com_z(up, p) - K.com_z(dn, p)]) / (2 * h)


def _momentum_balance(model, params, ctrl, state):
    """One step of a periodic gait: the ground's impulse along and normal to the slope, and the closed form.

    Linear momentum of the whole walker (the hip torque is internal) changes by gravity and the ground only.  The
    post-impact state repeats, so over one period T the momentum returns: along the slope direction
    t = (cos g, -sin g) and its normal n = (sin g, cos g) (g = gamma),

        int F_t dt + J_t = -M g sin(gamma) T,        int F_n dt + J_n = M g cos(gamma) T,

    J the impulses of the ground: at heel-strike on the landing foot (Impacts.ground_impulse; the trailing foot
    leaves with none), at a knee-strike on the stance foot (not reported by the model, whose knee-strike impulse is
    the knee torque's: it is the CoM momentum jump M dv_G there, from the position kernels).  The integral is
    Simpson's rule per phase over samples <= 1 ms apart: its error is measured below 4e-8 M g T (the kneed
    free-knee phase's fast start); a wrong force kernel (one mass or term) misses by percent."""
    from scipy.integrate import simpson

    tr = sg.simulate(params, ctrl, state, steps=1, h_max=1e-3)
    F = sg.contact_forces(params, tr)
    t = tr.t
    phases = [s for s in np.split(np.arange(t.size), np.flatnonzero(np.diff(t) == 0.0) + 1) if s.size > 1]
    assert sum(s.size for s in phases) == t.size - 1  # every sample but the post-heel-strike one of step 1
    I = np.array([sum(simpson(F[s, k], x=t[s]) for s in phases) for k in (0, 1)])
    g_ = params.gamma
    t_dir, n_dir = np.array([math.cos(g_), -math.sin(g_)]), np.array([math.sin(g_), math.cos(g_)])
    J = tr.impacts.ground_impulse(g_)[0].copy()
    other = tr.events.kind != "heel_strike"
    for ym, yp in zip(tr.events.state_minus[other], tr.events.state_plus[other]):
        dv = params.M * (_com_velocity(model, params, yp) - _com_velocity(model, params, ym))
        J += [t_dir @ dv, n_dir @ dv]
    T = tr.impacts.t[0]
    MgT = params.M * params.g * T
    return I + J, np.array([-MgT * math.sin(g_), MgT * math.cos(g_)]), MgT


def test_contact_check_and_forces(case):
    model, params, ctrl, g = case
    cc = sg.contact_check(params, ctrl, g)
    assert cc.min_normal_force > 0 and cc.normal_impulse > 0 and math.isfinite(cc.max_friction_ratio)
    tr = sg.simulate(params, ctrl, g.state, steps=1)
    F = sg.contact_forces(params, tr)
    assert F.shape == (tr.t.size, 2)
    assert cc.normal_impulse == tr.impacts.ground_impulse(params.gamma)[0, 1] and cc.min_normal_force == F[:, 1].min()
    # the ground's impulse over one period balances gravity's exactly (closed form: linear momentum)
    got, want, MgT = _momentum_balance(model, params, ctrl, g.state)
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-7 * MgT)


def test_momentum_balance_on_a_slope():
    """The same balance for a passive compass gait on a 3 deg slope, where both gravity components count."""
    model = next(m for m in MODELS if m.name == "compass")
    params, ctrl = sg.CompassParams(R=0.2, gamma=math.radians(3.0)), sg.Passive()
    g = sg.find_gait(params, ctrl)
    assert g.converged, g.reason
    got, want, MgT = _momentum_balance(model, params, ctrl, g.state)
    assert abs(want[0]) > 0.05 * MgT  # sin(3 deg): the along-slope part is not trivially zero
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-7 * MgT)


def test_speed_decomposition_runs(case):
    model, params, ctrl, g = case
    R = model.foot_size(params)
    sd = sg.speed_decomposition(params, ctrl, [R * 0.95, R], R_ref=R * 0.9)
    assert np.isfinite(sd.speed_full).all() and np.isfinite(sd.speed_stance).all()
    np.testing.assert_allclose(sd.speed_full[-1], g.speed, rtol=1e-8)


def test_impact_capabilities(case):
    model, params, ctrl, g = case
    if "impact_matrix" not in model.capabilities:
        with pytest.raises(sg.CapabilityError, match=f"the {model.name} model has no 'impact_matrix'"):
            sg.impact_matrix(params, g.alpha)
        return
    N = sg.impact_matrix(params, g.alpha)
    w = g.pre_impact[[model.kernels.X_DTHETA1, model.kernels.X_DTHETA2]]
    assert 0.5 * w @ N @ w == pytest.approx(g.heel_strike_loss, rel=1e-8)  # eq. (21)
    # sv_sweep (the model's parallel grid kernel) point by point against the singular values of impact_matrix
    r0, foot = model.foot_size(params), model.foot_field
    R, al = [0.0, 0.5 * r0, r0], [0.05, 0.2, 0.4]
    s1, s2 = sg.sv_sweep(params, R, al)
    ref = np.array([[np.linalg.svd(sg.impact_matrix(params.replace(**{foot: r}), a), compute_uv=False) for a in al]
                    for r in R])
    np.testing.assert_allclose(s1, ref[..., 0], rtol=1e-12, atol=0)
    np.testing.assert_allclose(s2, ref[..., 1], rtol=0, atol=1e-12 * ref[..., 0].max())


@pytest.mark.parametrize("model", MODELS, ids=IDS)
def test_missing_capability_is_one_clear_error(model):
    params = model.params_class()
    missing = sorted({"knee_strike", "heel_strike", "impact_matrix"} - set(model.capabilities))
    for name in missing:
        args = (0.1,) if name == "impact_matrix" else ([0.1] * model.n_dof, [0.0] * model.n_dof)
        with pytest.raises(sg.CapabilityError, match=f"the {model.name} model has no '{name}'"):
            getattr(sg, name)(params, *args)


@pytest.mark.parametrize("model", MODELS, ids=IDS)
def test_cli_subcommands_take_the_model(model, tmp_path, capsys):
    from semifoot_gen.cli import main as cli

    params, ctrl = anchor(model)
    R = f"{model.foot_size(params):g}"
    if "sv_sweep" in model.capabilities:
        assert cli.main(["sweep", "--model", model.name, "--R", f"0,{R}", "--alpha", "0.1,0.2", "-q", "-o",
                         str(tmp_path / "s.npz")]) == 0
    _, v = slope_axis(params, ctrl)
    slope = ["--phi", f"{v}"] if ctrl.name == "uvpdw" else ["-p", f"gamma={v}"]
    rc = cli.main(["gait", "--model", model.name, "-p", f"R={R}", *slope, "-o", str(tmp_path / "g.npz")])
    assert rc == 0, capsys.readouterr().err
    assert cli.main(["gait-map", "--model", model.name, "--R", R, "--phi", f"{v}", "-q", "-o",
                     str(tmp_path / "m.npz")]) == 0
    assert sg.GaitMap.load(tmp_path / "m.npz").exists.all()


@pytest.mark.parametrize("model", MODELS, ids=IDS)
def test_section_round_trip(model):
    """to_section(to_full(x)) = x, and the post-impact full state of a gait lies on its section."""
    from semifoot_gen.analysis.gait import solver

    params, ctrl = anchor(model)
    slv = solver(params, ctrl)
    x = np.asarray(model.guesses(params, ctrl)[0], float) + 0.01
    np.testing.assert_allclose(slv.section(slv.full(x)), x, atol=1e-14)


@pytest.mark.parametrize("g_new", [1.0, 100.0])
def test_gaits_scale_with_gravity_and_the_defaults_find_them(case, g_new):
    """Similarity: with g -> g', t -> t sqrt(g / g') the equations of motion (and the UVPDW law, u ~ g) are
    unchanged, so the gait has the same angles and multipliers, rates times s = sqrt(g' / g) and the
    period over s.  The default search must find it in any units (Garcia's g = l = 1 included)."""
    model, params, ctrl, g = case
    s = math.sqrt(g_new / params.g)
    h = sg.find_gait(params.replace(g=g_new), ctrl)
    assert h.converged, f"{model.name} at g = {g_new}: {h.reason}"
    nd = model.n_dof
    assert np.allclose(h.state[:nd], g.state[:nd], rtol=0, atol=1e-8)
    assert np.allclose(h.state[nd:], s * g.state[nd:], rtol=0, atol=1e-8 * s)
    assert h.period == pytest.approx(g.period / s, rel=1e-8)
    assert np.allclose(np.sort(np.abs(h.multipliers)), np.sort(np.abs(g.multipliers)), atol=1e-7)


def _set_flags(params) -> list:
    """-p NAME=VALUE for every field, so the CLI walks exactly these parameters."""
    return [a for k, v in params.as_dict().items() for a in ("-p", f"{k}={v!r}")]


@pytest.fixture(scope="module")
def scheduler():
    """One Dask cluster for every model's atlas (each `semifoot atlas --scheduler` uses it, none starts its own)."""
    from distributed import LocalCluster

    with LocalCluster(n_workers=1, threads_per_worker=1, processes=True, dashboard_address=":0") as cluster:
        yield cluster.scheduler_address


@pytest.mark.parametrize("model", MODELS, ids=IDS)
def test_cli_atlas_takes_the_model(model, scheduler, tmp_path, capsys):
    """`semifoot atlas --model NAME` over the foot size and the slope axis finds the anchor's gait."""
    from semifoot_gen.cli.main import main

    params, ctrl = anchor(model)
    R = model.foot_size(params)
    axis, v = slope_axis(params, ctrl)
    store = tmp_path / "a.zarr"
    R2 = R * 0.97 if R > 0 else 0.01  # a second foot size next to the anchor's (point feet: a small radius)
    argv = ["atlas", "--model", model.name, *_set_flags(params), "--controller", ctrl.name, "--axis",
            f"{model.foot_field}={R!r},{R2!r}", "--axis", f"{axis}={v!r}", "--store", str(store),
            "--scheduler", scheduler, "-q"]
    assert main(argv) == 0, capsys.readouterr().err
    ds = sg.open_atlas(store)
    assert bool(ds.exists.values.all())
    g = sg.find_gait(params, ctrl)
    np.testing.assert_allclose(ds.state.values.reshape(-1, model.n_state)[0], g.state, atol=1e-9)


@pytest.mark.parametrize("model", [m for m in MODELS if "foot_shape" in m.capabilities],
                         ids=[m.name for m in MODELS if "foot_shape" in m.capabilities])
def test_cli_optimise_foot_takes_the_model(model, tmp_path, capsys):
    from semifoot_gen.cli.main import main

    start = model.capability("foot_shape").default_params()
    assert main(["optimise-foot", "--model", model.name, *_set_flags(start), "--objective", "sigma1", "--maxiter", "1",
                 "--popsize", "2", "-q", "--out", str(tmp_path / "o")]) == 0, capsys.readouterr().err
    from semifoot_gen.reporting import outputs

    rec, _ = outputs.load_json(tmp_path / "o" / "optimum.json")
    assert set(rec["optimum"]) == {"e"} and math.isfinite(rec["value"]) and math.isfinite(rec["paper_value"])


def test_period_two_map_of_the_gait_and_its_branch(case, tmp_path, capsys):
    """At a period-1 gait the 2-step map's multipliers are the squares of the step map's (the chain of exact step
    Jacobians against the period-1 solver's own); Newton on P^2 from it is refused as a period-1 orbit; a short
    branch in the slope axis runs through `semifoot bifurcation` and starts at that gait."""
    from semifoot_gen.analysis import periodic as PO
    from semifoot_gen.analysis.gait import section_point, solver
    from semifoot_gen.cli import main as cli

    model, params, ctrl, g = case
    slv = solver(params, ctrl)
    st, xs, A, _ = PO.chain(slv, section_point(slv, g), 2)
    assert st == 0 and np.max(np.abs(xs[2] - xs[0])) < 1e-9
    assert np.allclose(np.sort_complex(np.linalg.eigvals(A)), np.sort_complex(g.multipliers ** 2), atol=1e-8)
    g2 = sg.find_gait(params, ctrl, g, period=2)
    assert not g2.converged and g2.status == "period_1", g2.reason
    name, v = slope_axis(params, ctrl)
    f = tmp_path / "b.json"
    phi = ["--phi", f"{v}"] if ctrl.name == "uvpdw" else []
    rc = cli.main(["bifurcation", "--model", model.name, *_set_flags(params), *phi, "--axis", f"{name}={v}:{v * 1.02}:2", "-q",
                   "--out", str(f)])
    assert rc == 0, capsys.readouterr().err
    from semifoot_gen.reporting import outputs

    data, _ = outputs.load_json(f)
    br = data["branches"][0]
    assert abs(br["values"][0] - v) < 1e-12 and np.allclose(br["points"][0], section_point(slv, g), atol=1e-9)


def test_orbit_diagram_walks_the_stable_gait(case):
    """orbit_diagram at the anchor: the walk started from the period-1 gait stays on Newton's gait (states and
    periods), and the Lyapunov exponents add up to log |det DP| = sum log |mu_i| of its Floquet multipliers (the QR
    method conserves the volume growth exactly, whatever the alignment)."""
    model, params, ctrl, g = case
    axis, v = slope_axis(params, ctrl)
    ds = sg.orbit_diagram(params, ctrl, axis, [v], transient=3, keep=4, progress=False)
    assert str(ds.status.values[0]) == "walked" and str(ds.start.values[0]) == "gait"
    assert ds.state.shape == (1, 4, model.n_state) and ds.lyapunov.shape == (1, model.n_section)
    np.testing.assert_allclose(ds.state.values[0], np.broadcast_to(g.state, (4, model.n_state)), rtol=0, atol=1e-7)
    np.testing.assert_allclose(ds.period.values[0], g.period, rtol=1e-8)
    mu = np.abs(g.multipliers)
    if np.all(mu > 1e-6):
        assert float(ds.lyapunov.values[0].sum()) == pytest.approx(float(np.log(mu).sum()), abs=1e-6)
    assert ds.max_lyapunov.values[0] == ds.lyapunov.values[0][0] and int(ds.distinct.values[0]) == 1


def _robust_argv(model, params, ctrl):
    phi = ["--phi", f"{ctrl.phi!r}"] if ctrl.name == "uvpdw" else []
    return ["--model", model.name, *_set_flags(params), "--controller", ctrl.name, *phi]


@pytest.mark.parametrize("model", MODELS, ids=IDS)
def test_cli_gsn_mfpt_basin_take_the_model(model, tmp_path, capsys):
    """`semifoot gsn`, `mfpt` and `basin` on the model's anchor gait (tiny meshes), each writing its JSON; the
    height disturbance and height terrain need the model's ``foothold_height``: without it the command exits with
    the input code (2) and names the missing capability, no traceback."""
    from semifoot_gen.cli.args import EXIT_INPUT
    from semifoot_gen.cli.main import main
    from semifoot_gen.reporting import outputs

    params, ctrl = anchor(model)
    base = _robust_argv(model, params, ctrl)
    g = sg.find_gait(params, ctrl)
    assert main(["gsn", *base, "--disturbance", "slope", "-o", str(tmp_path / "g.json")]) == 0, capsys.readouterr()
    rec, _ = outputs.load_json(tmp_path / "g.json")
    assert rec["gsn"] == pytest.approx(sg.gait_sensitivity_norm(params, ctrl, g, "slope").gsn, rel=1e-9)
    assert main(["basin", *base, "--grid", "3", "--max-steps", "5", "-o", str(tmp_path / "b.json")]) == 0
    rec, _ = outputs.load_json(tmp_path / "b.json")
    o = np.array(rec["outcome"])
    assert o[tuple(n // 2 for n in o.shape)] == 1  # the centre cell is the fixed point: it reaches the gait
    capsys.readouterr()
    rc = main(["gsn", *base, "--disturbance", "height"])
    out, err = capsys.readouterr()
    if "foothold_height" in model.capabilities:
        assert rc == 0 and "gsn (height" in out
        rc = main(["mfpt", *base, "--terrain", "height", "--sigma", "0.05", "--mesh", "4", "--nodes", "3",
                   "-o", str(tmp_path / "m.json")])
        assert rc == 0, capsys.readouterr()
        # the CLI passes its options through: the same (seeded) chain as the API's; MFPT values: tests/test_robust.py
        api = sg.mfpt(params, ctrl, sg.height_terrain(0.05), mesh=4, nodes=3)
        assert outputs.load_json(tmp_path / "m.json")[0]["mfpt"] == pytest.approx(api.mfpt, rel=1e-12)
    else:
        assert rc == EXIT_INPUT and f"the {model.name} model has no 'foothold_height'" in err
        assert "Traceback" not in err
        rc = main(["mfpt", *base, "--terrain", "height", "--sigma", "0.002", "--mesh", "4", "--nodes", "2"])
        err = capsys.readouterr().err
        assert rc == EXIT_INPUT and f"the {model.name} model has no 'foothold_height'" in err
