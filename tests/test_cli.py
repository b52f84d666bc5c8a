"""The `semifoot` command line, run in-process through cli.main([...])."""

from __future__ import annotations

import json

import numpy as np
import pytest

from semifoot_gen import cli, outputs
from semifoot_gen.params import CompassParams


def run(capsys, *argv):
    rc = cli.main(list(argv))
    out, err = capsys.readouterr()
    return rc, out, err


def test_sweep_npz_3x3_records_parameters(tmp_path, capsys):
    f = tmp_path / "s.npz"
    rc, out, err = run(capsys, "sweep", "-q", "-p", "m_H=12", "--R", "0:1:3", "--alpha", "0:0.6:3", "-o", str(f))
    assert rc == 0 and err == ""
    with np.load(f) as d:
        assert d["sigma1"].shape == (3, 3) and d["sigma2"].shape == (3, 3)
        np.testing.assert_array_equal(d["R"], [0.0, 0.5, 1.0])
        np.testing.assert_array_equal(d["alpha"], [0.0, 0.3, 0.6])
        s1 = d["sigma1"]
    meta = outputs.load_provenance(f)
    assert meta["params"]["m_H"] == 12.0 and meta["params"]["model"] == "CompassParams"
    assert meta["toolchain"]["semifoot_gen"] and meta["toolchain"]["kernels_sympy"]
    assert meta["grid"]["R"] == [0.0, 0.5, 1.0]
    # independent reference: at alpha = 0, N = N_{alpha=0} [[1,-1],[-1,1]] with eq. (40),
    # N_{alpha=0} = m_H m b^2 l^2 / (m_H l^2 + m a^2), so sigma1 = 2 N_{alpha=0} for every R.
    mH, m, l, a, b = 12.0, 5.0, 1.0, 0.5, 0.5
    np.testing.assert_allclose(s1[:, 0], 2 * mH * m * b**2 * l**2 / (mH * l**2 + m * a**2), rtol=1e-12)


def test_sweep_csv_and_determinism(tmp_path, capsys):
    f1, f2 = tmp_path / "a.csv", tmp_path / "b.csv"
    for f in (f1, f2):
        assert run(capsys, "sweep", "-q", "--R", "0,0.5,1", "--alpha", "0:0.6:3", "-o", str(f))[0] == 0
    assert f1.read_bytes() == f2.read_bytes()
    meta = outputs.load_csv_meta(f1)
    assert meta["params"]["m"] == 5.0 and "toolchain" in meta
    rows = [l for l in f1.read_text().splitlines() if not l.startswith("#")]
    assert rows[0] == "R,alpha,sigma1,sigma2" and len(rows) == 1 + 9
    n1, n2 = tmp_path / "a.npz", tmp_path / "b.npz"
    for f in (n1, n2):
        run(capsys, "sweep", "-q", "--R", "0:1:3", "--alpha", "0:0.6:3", "-o", str(f))
    assert n1.read_bytes() == n2.read_bytes()


def test_sweep_toml_params(tmp_path, capsys):
    t = tmp_path / "p.toml"
    t.write_text("[params]\nm_H = 8.0\nm = 2.0\n")
    f = tmp_path / "s.npz"
    assert run(capsys, "sweep", "-q", "--params", str(t), "-p", "m=3", "--R", "0:1:3", "--alpha", "0:0.6:3", "-o", str(f))[0] == 0
    p = outputs.load_provenance(f)["params"]
    assert p["m_H"] == 8.0 and p["m"] == 3.0  # the flag overrides the file


@pytest.mark.parametrize(
    "argv, needle",
    [
        (["sweep", "-p", "foo=1"], "unknown parameter foo"),
        (["sweep", "--R", "0:2:3"], "R=2.0"),  # R > l
        (["sweep", "-p", "m=-1", "-p", "a=3"], "m=-1.0 must be >= 0"),
        (["sweep", "-p", "m_H=abc"], "not a number"),
        (["sweep", "--R", "0:1"], "START:STOP:NUM"),
        (["sweep", "--params", "/nonexistent/p.toml"], "cannot read /nonexistent/p.toml"),
        (["gait", "-p", "R=2"], "R=2.0 must lie in [0, l=1.0]"),
    ],
)
def test_bad_input_one_line_exit_2(tmp_path, capsys, argv, needle):
    rc, out, err = run(capsys, *argv, "-o", str(tmp_path / "x.npz"))
    assert rc == 2, err
    assert needle in err
    assert err.count("\n") == 1 and "Traceback" not in err


def test_bad_toml(tmp_path, capsys):
    t = tmp_path / "bad.toml"
    t.write_text("m_H = [\n")
    rc, _, err = run(capsys, "sweep", "--params", str(t), "-o", str(tmp_path / "x.npz"))
    assert rc == 2 and "invalid TOML" in err and err.count("\n") == 1
    t.write_text("[params]\nbogus = 1.0\n")
    rc, _, err = run(capsys, "sweep", "--params", str(t), "-o", str(tmp_path / "x.npz"))
    assert rc == 2 and "unknown parameter bogus" in err
    t.write_bytes(b"\xff\xfe")
    rc, _, err = run(capsys, "sweep", "--params", str(t), "-o", str(tmp_path / "x.npz"))
    assert rc == 2 and err.count("\n") == 1


def test_help_explains_units(capsys):
    with pytest.raises(SystemExit) as e:
        cli.main(["sweep", "--help"])
    assert e.value.code == 0
    out = capsys.readouterr().out
    for word in ("kg", "m/s^2", "rad", "kg m^2", "TOML"):
        assert word in out


def test_gait_one(tmp_path, capsys):
    f = tmp_path / "g.npz"
    rc, out, err = run(capsys, "gait", "-p", "R=0.3", "--phi", "0.015", "-o", str(f))
    assert rc == 0, err
    assert "converged=True" in out
    with np.load(f) as d:
        st, T, L, v = d["state"], float(d["period"]), float(d["step_length"]), float(d["speed"])
        assert bool(d["converged"])
    assert st.shape == (4,) and abs(v - L / T) < 1e-12
    meta = outputs.load_provenance(f)
    assert meta["params"]["R"] == 0.3 and "UVPDW(phi=0.015" in meta["controller"]


def test_derive_check(capsys):
    if cli.source_root() is None:
        pytest.skip("not a source checkout")
    rc = cli.main(["derive", "--check"])
    assert rc in (0, 1)  # 1 only if generated/ is stale, which test_generated reports


def test_derive_without_source(monkeypatch, capsys):
    monkeypatch.setattr(cli, "source_root", lambda: None)
    rc, _, err = run(capsys, "derive")
    assert rc == 2 and "source checkout" in err


def test_paper_quick(tmp_path, capsys):
    rc, out, err = run(capsys, "paper", "--quick", "-q", "--out", str(tmp_path / "o"))
    assert rc == 0, err
    o = tmp_path / "o"
    for name in ("README.md", "claims.md", "claims.json", "figures/fig6a.png", "figures/fig6a.pdf",
                 "figures/fig6b.png", "figures/fig6b.pdf", "data/fig6_singular_values.npz"):
        assert (o / name).is_file(), name
    js = json.loads((o / "claims.json").read_text())
    assert {c["id"] for c in js} >= {"sigma1_monotone_in_R", "sigma2_zero_on_lines", "sigma1_equals_2N",
                                     "zero_dissipation_condition", "mcgeer_wheel", "closed_forms_match_printed"}
    for c in js:
        assert set(c) >= {"id", "statement", "verdict", "check", "evidence"}
        assert c["verdict"] in ("holds", "qualified", "fails", "unavailable")
    meta = outputs.load_provenance(o / "data/fig6_singular_values.npz")
    assert meta["params"] == outputs.params_record(CompassParams())


def test_gait_map_tiny(tmp_path, capsys):
    f = tmp_path / "m.npz"
    rc, out, err = run(capsys, "gait-map", "-q", "--R", "0.2,0.3", "--phi", "0.015", "-o", str(f))
    assert rc == 0, err
    with np.load(f) as d:
        assert d["speed"].shape == (2, 1) and d["exists"].all()
    assert outputs.load_provenance(f)["grid"]["phi"] == [0.015]
    rc, _, err = run(capsys, "gait-map", "--R", "0:1.5:2", "-o", str(f))
    assert rc == 2 and "R=1.5" in err
