"""The `semifoot` command line, run in-process through cli.main([...])."""

from __future__ import annotations

import json
import sys

import numpy as np
import pytest

from semifoot_gen.cli import main as cli
from semifoot_gen.reporting import outputs
from semifoot_gen.models.compass.params import CompassParams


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
    """The same command line gives the same bytes (the command line is part of the provenance)."""
    f, copy = tmp_path / "a.csv", tmp_path / "first.csv"
    for i in range(2):
        assert run(capsys, "sweep", "-q", "--R", "0,0.5,1", "--alpha", "0:0.6:3", "-o", str(f))[0] == 0
        if i == 0:
            f.rename(copy)
    assert f.read_bytes() == copy.read_bytes()
    meta = outputs.load_csv_meta(f)
    assert meta["params"]["m"] == 5.0 and "toolchain" in meta
    rows = [l for l in f.read_text().splitlines() if not l.startswith("#")]
    assert rows[0] == "R,alpha,sigma1,sigma2" and len(rows) == 1 + 9
    n, ncopy = tmp_path / "a.npz", tmp_path / "first.npz"
    for i in range(2):
        run(capsys, "sweep", "-q", "--R", "0:1:3", "--alpha", "0:0.6:3", "-o", str(n))
        if i == 0:
            n.rename(ncopy)
    assert n.read_bytes() == ncopy.read_bytes()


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


def test_derive_check(monkeypatch, tmp_path):
    """`semifoot derive --check [--out DIR]` runs `python -m derive` in the source checkout with the same options.

    (The derivation itself is checked against generated/ by tests/test_generated.py.)
    """
    if cli.source_root() is None:
        pytest.skip("not a source checkout")
    calls = []
    monkeypatch.setattr(cli.subprocess, "call", lambda cmd, cwd: calls.append((cmd, cwd)) or 1)
    assert cli.main(["derive", "--check"]) == 1  # its exit code is the derivation's
    assert cli.main(["derive", "--out", str(tmp_path / "g")]) == 1
    assert calls == [([sys.executable, "-m", "derive", "--check"], cli.source_root()),
                     ([sys.executable, "-m", "derive", "--out", str((tmp_path / "g").resolve())], cli.source_root())]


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
    js, js_meta = outputs.load_json(o / "claims.json")
    assert js_meta["options"]["quick"] is True
    from semifoot_gen.reporting import claims

    # a verdict computed on a coarse quick grid says so; a claim whose inputs are the same in both runs does not
    assert all(bool(c.get("quick_grid")) == (c["id"] in claims.quick_inputs()) for c in js)
    assert "quick grid" in (o / "claims.md").read_text() and "--quick grids" in (o / "README.md").read_text()
    assert {c["id"] for c in js} >= {"sigma1_monotone_in_R", "sigma2_zero_on_lines", "sigma1_equals_2N",
                                     "zero_dissipation_condition", "mcgeer_wheel", "closed_forms_match_printed"}
    for c in js:
        assert set(c) >= {"id", "statement", "verdict", "check", "evidence"}
        assert c["verdict"] in ("holds", "qualified", "fails", "unavailable")
    meta = outputs.load_provenance(o / "data/fig6_singular_values.npz")
    assert meta["params"] == outputs.params_record(CompassParams(), swept=("R",))  # R is an axis, not R = 0
    assert len(meta["grid"]["R"]) == 21 and len(meta["grid"]["alpha"]) == 13
    assert meta["options"]["quick"] is True and "--quick" in meta["command"]  # recorded by every writer


def test_gait_map_tiny(tmp_path, capsys):
    f = tmp_path / "m.npz"
    rc, out, err = run(capsys, "gait-map", "-q", "--R", "0.2,0.3", "--phi", "0.015", "-o", str(f))
    assert rc == 0, err
    with np.load(f) as d:
        assert d["speed"].shape == (2, 1) and d["exists"].all()
    assert outputs.load_provenance(f)["grid"]["phi"] == [0.015]
    rc, _, err = run(capsys, "gait-map", "--R", "0:1.5:2", "-o", str(f))
    assert rc == 2 and "R=1.5" in err


# ------------------------------------------------------------------ fuzz: no traceback, exit 0/1/2
import contextlib  # noqa: E402
import dataclasses  # noqa: E402
import io  # noqa: E402
import subprocess  # noqa: E402

from hypothesis import HealthCheck, given, settings, strategies as st  # noqa: E402

from semifoot_gen.models.kneed.params import KneedParams  # noqa: E402

FIELDS = sorted({f.name for f in dataclasses.fields(CompassParams)} | {f.name for f in dataclasses.fields(KneedParams)})
OPTIONS = ["--R", "--alpha", "--phi", "-p", "--params", "--model", "-o", "--out", "-q", "--quick", "--controller",
           "--check", "--debug", "--help", "--", "-", "--set"]
NUMBER = st.one_of(st.floats(allow_nan=True, allow_infinity=True).map(repr), st.integers(-10**20, 10**20).map(str),
                   st.sampled_from(["", "x", "1e400", "-0", "nan", "0x10", "1_0", " 0.3 ", "True"]))
TINY_RANGE = st.one_of(
    st.builds(lambda a, b, n: f"{a}:{b}:{n}", st.floats(0, 0.6), st.floats(0, 0.6), st.integers(1, 3)),
    st.lists(st.floats(0, 0.6).map(repr), min_size=1, max_size=3).map(",".join),
)
BAD_RANGE = st.one_of(st.text(max_size=8), st.sampled_from(
    ["", ":", "0:1", "0:1:0", "0:1:-3", "0:1:2.5", "0:1:1e20", "0:1:10000000000000", "a,b", ",", "1,,2", "nan:1:2", "0:inf:2",
     "-1:0.5:2", "0:5:2", "0:1:2:3", "1e308:-1e308:3", "-1e308,1e308", "1e-320:2e-320:2"]))
TEXT = st.text(alphabet=st.characters(blacklist_categories=("Cs",), blacklist_characters="\x00"), max_size=10)
TOKEN = st.one_of(st.sampled_from(OPTIONS), TEXT, NUMBER)


@pytest.fixture(scope="module")
def fuzz_dir(tmp_path_factory):
    d = tmp_path_factory.mktemp("fuzz")
    (d / "good.toml").write_text("m_H = 9.0\n[params]\nm = 4.0\n")
    (d / "bad.toml").write_text("[params]\nm_H = 'x'\n[params.t]\na = 1\n")
    (d / "broken.toml").write_text("m_H = [\n")
    (d / "binary.toml").write_bytes(b"\xff\xfe\x00")
    (d / "a_file").write_text("not a folder")
    (d / "a_folder").mkdir()
    return d


def _path(d):
    return st.sampled_from(["s.npz", "s.csv", "s.txt", "s", "a_folder", "a_file/x.npz", "new/sub/s.npz", "good.toml",
                            "bad.toml", "broken.toml", "binary.toml", "missing.toml", ""]).map(lambda n: str(d / n) if n else "")


def _pairs(d, sub):
    """(option, value) pairs of the real options of ``sub``, valid and invalid values alike."""
    common = [st.tuples(st.just("-p"), st.builds(lambda n, v: f"{n}={v}", st.sampled_from(FIELDS + ["foo", ""]), NUMBER)),
              st.tuples(st.just("--params"), _path(d)), st.tuples(st.just("--model"), st.sampled_from(["compass", "kneed", "x"]))]
    if sub == "sweep":
        return common + [st.tuples(st.just("--R"), TINY_RANGE | BAD_RANGE), st.tuples(st.just("--alpha"), TINY_RANGE | BAD_RANGE),
                         st.tuples(st.just("-o"), _path(d)), st.just(("-q",))]
    if sub == "gait":
        return common + [st.tuples(st.just("--phi"), NUMBER), st.tuples(st.just("-o"), _path(d)),
                         st.tuples(st.just("--controller"), st.sampled_from(["uvpdw", "passive", "pd"]))]
    if sub == "gait-map":
        return common + [st.tuples(st.just("--R"), TINY_RANGE | BAD_RANGE), st.tuples(st.just("--phi"), TINY_RANGE | BAD_RANGE),
                         st.tuples(st.just("-o"), _path(d)), st.just(("-q",))]
    return [st.tuples(st.just("--out"), _path(d)), st.just(("--quick",)), st.just(("-q",))]


@st.composite
def argv_lists(draw, d):
    """A random command line; slow commands always carry a problem that validation catches at once."""
    sub = draw(st.sampled_from(["sweep", "sweep", "gait", "gait-map", "figures", "claims", "paper", "derive", "--help"]))
    if sub == "--help":
        return [draw(st.sampled_from(["sweep", "gait", "gait-map", "paper", "derive", "--debug"])), "--help"]
    if sub == "derive":  # a real derive takes 20 s: only inputs that fail validation
        return ["derive", *draw(st.sampled_from([["--out", str(d / "a_file")], ["--bogus"], ["--out"], ["--check", "x"]]))]
    items = draw(st.lists(st.one_of(*_pairs(d, sub)), max_size=5))
    if sub != "sweep":  # gait / maps / figures take seconds: add a problem no later option can undo
        if sub in ("figures", "claims", "paper"):
            items = [("--out", str(d / "a_file"))]
        else:
            items.append(("-p", draw(st.sampled_from(["foo=1", "m_H=abc", "=3", "R", "l3=[]"]))))
        items = draw(st.permutations(items))
    elif draw(st.integers(0, 3)):  # mostly a good output file, so that the other inputs are what is tested
        items.append(("-o", str(d / draw(st.sampled_from(["s.npz", "s.csv"])))))
    argv = [sub] + [t for item in items for t in item]
    if sub == "sweep":
        for _ in range(draw(st.integers(0, 2))):
            argv.insert(draw(st.integers(0, len(argv))), draw(TOKEN))
    return argv


def _check_outcome(code, err, argv):
    assert code in (0, 1, 2), (argv, code, err)
    assert "Traceback" not in err and "internal error" not in err and "Warning:" not in err, (argv, err)
    if code == 2:
        lines = err.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("semifoot"), (argv, err)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(data=st.data())
def test_fuzz_cli_in_process(fuzz_dir, data):
    argv = data.draw(argv_lists(fuzz_dir))
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = cli.main(argv)
        except SystemExit as e:  # argparse: --help (0) and its own errors (2)
            code = e.code
    _check_outcome(code, err.getvalue(), argv)


@settings(max_examples=3, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(data=st.data())
def test_fuzz_cli_subprocess(fuzz_dir, data):
    argv = data.draw(argv_lists(fuzz_dir))
    r = subprocess.run([sys.executable, "-m", "semifoot_gen.cli", *argv], capture_output=True, text=True, timeout=120)
    _check_outcome(r.returncode, r.stderr, argv)


def test_bifurcation_writes_branch_events_and_figure(tmp_path, capsys):
    """The simplest walker's first flip (Garcia et al. 1998: gamma ~ 0.0151) in the JSON, with provenance."""
    f = tmp_path / "b.json"
    rc, out, err = run(capsys, "bifurcation", "--model", "simplest", "--axis", "gamma=0.0145:0.0155:3", "--out", str(f))
    assert rc == 0, err
    data, meta = outputs.load_json(f)
    assert meta["kind"] == "bifurcation" and meta["swept"] == ["gamma"] and meta["params"]["gamma"] is None
    assert meta["grid"]["gamma"] == [0.0145, 0.015, 0.0155] and meta["options"]["period"] == 1
    (br,) = data["branches"]
    assert br["period"] == 1 and br["ended"] == "end" and abs(br["values"][-1] - 0.0155) < 1e-12
    assert "reached the end of the values" in br["end_reason"]
    (ev,) = br["events"]
    assert ev["kind"] == "flip" and abs(ev["value"] - 0.0151) < 5e-5 and abs(ev["critical"][0] + 1) < 1e-9
    assert (tmp_path / "b.png").exists() and (tmp_path / "b.pdf").exists() and "flip at gamma=0.0150" in out


@pytest.mark.parametrize("argv, needle", [
    (["--axis", "slope=0:1:3"], "unknown continuation parameter 'slope'"),
    (["--axis", "gamma=0.01:0.02:1"], "at least two values"),
    (["--axis", "gamma=0.01:0.02:3", "--period", "0"], "--period 0"),
    (["--axis", "gamma"], "expected NAME=RANGE"),
])
def test_bifurcation_bad_input_one_line_exit_2(tmp_path, capsys, argv, needle):
    rc, out, err = run(capsys, "bifurcation", "--model", "simplest", *argv, "--out", str(tmp_path / "b.json"))
    assert rc == 2, err
    assert needle in err and err.count("\n") == 1 and "Traceback" not in err
