"""shape_sweep, optimise_foot, the convex CLI (sweep --axis, optimise-foot) and the generic analyses on the convex model."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from semifoot_gen.cli import main as cli
from semifoot_gen import (ConvexFootParams, InputError, Passive, UVPDW, continuation, contact_check, find_gait,
                          impact_singular_values, optimise_foot, shape_sweep)
from semifoot_gen.models.registry import models

P = ConvexFootParams(rho0=0.4)


def run(capsys, *argv):
    rc = cli.main(list(argv))
    out, err = capsys.readouterr()
    return rc, out, err


def test_registered():
    assert "convex" in [m.name for m in models()]


def test_shape_sweep_matches_pointwise_and_axis_order():
    e, al = np.array([-0.05, 0.0, 0.08]), np.array([0.1, 0.3])
    s = shape_sweep(P, {"e": e, "alpha": al})
    for i, ev in enumerate(e):
        s1, s2 = impact_singular_values(P.replace(e=float(ev)), al)
        np.testing.assert_array_equal(s["sigma1"][i], s1)
        np.testing.assert_array_equal(s["sigma2"][i], s2)
    t = shape_sweep(P, {"alpha": al, "e": e})
    np.testing.assert_array_equal(t["sigma1"], s["sigma1"].T)
    two = shape_sweep(P, {"rho1": np.array([0.0, 0.1]), "e": e}, alpha=0.3)
    np.testing.assert_array_equal(two["sigma1"][0], s["sigma1"][:, 1])


def test_shape_sweep_bad_input_lists_every_problem():
    with pytest.raises(InputError) as exc:
        shape_sweep(P, {"foo": [1.0], "bar": [2.0]})
    assert "foo" in str(exc.value) and "bar" in str(exc.value) and "alpha=" in str(exc.value)
    with pytest.raises(InputError, match="not valid parameters"):
        shape_sweep(P, {"rho0": [0.4, 2.0], "alpha": [0.2]})


def test_optimise_sigma1_beats_paper_foot():
    o = optimise_foot("sigma1", P, {"e": (-0.1, 0.1)}, alpha=0.2, maxiter=3, popsize=4)
    assert o.value <= o.paper_value
    assert o.n_evaluations > 0 and o.failures == []
    # sigma1 decreases monotonically towards e = -0.1 on this box (shape_sweep): the optimum is the bound
    s = shape_sweep(P, {"e": np.linspace(-0.1, 0.1, 21), "alpha": [0.2]})["sigma1"][:, 0]
    assert abs(o.value - s.min()) < 1e-9 and abs(o.x["e"] + 0.1) < 1e-6


def test_optimise_records_failed_gaits():
    o = optimise_foot("speed", P, {"e": (-0.1, -0.08)}, maxiter=1, popsize=2, search="guesses")
    assert o.n_evaluations >= 1 and len(o.failures) >= 1
    assert math.isnan(o.value) and o.paper_value > 0


def test_optimise_bad_input():
    with pytest.raises(InputError) as exc:
        optimise_foot("fastest", P, {"l": (0, 1), "e": (0.1, -0.1)}, alpha=2.0, maxiter=0)
    text = str(exc.value)
    for word in ("fastest", "'l'", "lo < hi", "alpha", "maxiter"):
        assert word in text


def test_cli_sweep_axis_and_optimise(tmp_path, capsys):
    f = tmp_path / "s.npz"
    rc, out, err = run(capsys, "sweep", "-q", "--model", "convex", "-p", "rho0=0.4", "--axis", "e=-0.1:0.1:3",
                       "--alpha", "0.1:0.3:2", "-o", str(f))
    assert rc == 0 and err == ""
    with np.load(f) as d:
        assert d["sigma1"].shape == (3, 2)
        np.testing.assert_allclose(d["sigma1"], shape_sweep(P, {"e": [-0.1, 0, 0.1], "alpha": [0.1, 0.3]})["sigma1"])
    rc, out, err = run(capsys, "optimise-foot", "-p", "rho0=0.4", "--vary", "e=-0.1:0.1", "--maxiter", "1",
                       "--popsize", "3", "--out", str(tmp_path / "o"))
    assert rc == 0 and "evaluations" in out
    rep = json.loads((tmp_path / "o" / "optimum.json").read_text())["data"]
    assert rep["value"] <= rep["paper_value"] and (tmp_path / "o" / "optimal_sole.png").is_file()


@pytest.mark.parametrize("argv", [
    ["sweep", "--model", "convex", "--axis", "nope=1:2:2", "-o", "x.npz"],
    ["sweep", "--model", "convex", "--axis", "e=-0.1:0.1:3", "--R", "0:1:3", "-o", "x.npz"],
    ["optimise-foot", "--vary", "e=1", "--out", "o"],
    ["optimise-foot", "--vary", "l=0:1", "--out", "o"],
])
def test_cli_bad_input_one_line_exit_2(tmp_path, capsys, monkeypatch, argv):
    monkeypatch.chdir(tmp_path)
    rc, out, err = run(capsys, *argv)
    assert rc == 2 and err.count("\n") == 1 and "error" in err


def test_generic_analyses_on_convex():
    """contact_check and continuation (core analyses) run unchanged on the convex model."""
    p = ConvexFootParams(rho0=0.4, e=0.02)
    g = find_gait(p, UVPDW(phi=0.01))
    assert g.converged, g.reason
    cc = contact_check(p, UVPDW(phi=0.01), g)
    assert cc.min_normal_force > 0 and cc.normal_impulse > 0
    ps = p.replace(gamma=math.radians(3))
    fam = continuation(ps, Passive(), "e", [0.02, 0.03], search="guesses")
    assert len(fam.gaits) == 2 and fam.converged.all(), fam.status
    # each member is the gait find_gait finds on its own at that e (from the model's guesses, not the family's
    # prediction): the same fixed point to well within Newton's tolerance
    for e, g in zip((0.02, 0.03), fam.gaits):
        ref = find_gait(ps.replace(e=e), Passive(), search="guesses")
        assert ref.converged, ref.reason
        np.testing.assert_allclose(g.state, ref.state, rtol=0, atol=1e-9, err_msg=f"e = {e}")
        assert g.period == pytest.approx(ref.period, rel=1e-9)
