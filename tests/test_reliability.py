"""Reliability outside the walking engine: atomic files, provenance, numba cache, parameters, TOML, exit codes."""

from __future__ import annotations

import json
import math
import os
import shutil
import signal
import subprocess
import sys
import textwrap
import time
import zipfile
from pathlib import Path

import numpy as np
import pytest

from semifoot_gen import _cache, _checks
from semifoot_gen.cli import compute
from semifoot_gen.cli import main as cli
from semifoot_gen.reporting import outputs
from semifoot_gen.errors import InputError, OutputError, ParameterError
from semifoot_gen.models.kneed.params import KneedParams
from semifoot_gen.models.compass.params import CompassParams

PY = sys.executable
SRC = Path(__import__("semifoot_gen").__file__).resolve().parent
GEN = Path(__import__("semifoot_gen._kernels", fromlist=["GENERATED_DIR"]).GENERATED_DIR)


def run(capsys, *argv):
    rc = cli.main(list(argv))
    out, err = capsys.readouterr()
    return rc, out, err


# ------------------------------------------------------------------ atomic files
WRITER = textwrap.dedent("""
    import sys, numpy as np
    from semifoot_gen.reporting import outputs
    path, kind, seed, loops = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
    a = np.random.default_rng(seed).random(int(sys.argv[5]))
    print("ready", flush=True)
    for i in range(loops):
        if kind == "npz":
            outputs.save_npz(path, {"a": a, "seed": np.array(seed)}, {"kind": "test"})
        else:
            outputs.save_csv(path, {"a": a, "seed": np.full(a.size, seed)}, {"kind": "test"})
""")


def _writer(path, kind, seed, loops, n):
    return subprocess.Popen([PY, "-c", WRITER, str(path), kind, str(seed), str(loops), str(n)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _read_seed(path, kind):
    """The seed of a complete file; raises on a partial or corrupt one."""
    if kind == "npz":
        with np.load(path) as f:
            a, seed = f["a"], int(f["seed"])
        assert a.size == 200_000
        return seed
    rows = [l for l in Path(path).read_text().splitlines() if not l.startswith("#")]
    assert rows[0] == "a,seed" and len(rows) == 1 + 200_000
    assert outputs.load_csv_meta(path)["kind"] == "test"
    return int(float(rows[-1].split(",")[1]))


def _stamp(path):
    st = path.stat()
    return st.st_ino, st.st_size, st.st_mtime_ns


def _wait_for_write(path, old_stamp, timeout=20.0):
    """Return as soon as a write to ``path`` is under way: a temporary file beside it, or ``path`` itself changed."""
    t_end = time.monotonic() + timeout
    while time.monotonic() < t_end:
        if any(p.name != path.name for p in path.parent.iterdir()):
            return
        try:
            if _stamp(path) != old_stamp:
                return
        except FileNotFoundError:
            return
    pytest.fail("the writer never started writing")


@pytest.mark.parametrize("kind", ["npz", "csv"])
def test_sigkill_during_a_write_leaves_the_old_complete_file(tmp_path, kind):
    path = tmp_path / f"t.{kind}"
    assert _writer(path, kind, 1, 1, 200_000).wait() == 0
    for delay in (None, 0.3):
        w = _writer(path, kind, 2, 1000, 200_000)
        old = _stamp(path)
        assert w.stdout.readline().strip() == "ready"
        if delay is None:
            _wait_for_write(path, old)  # kill in the middle of the first write
        else:
            time.sleep(delay)  # or anywhere in the loop of writes
        w.send_signal(signal.SIGKILL)
        w.wait()
        assert _read_seed(path, kind) in (1, 2)  # old or new, always complete
    assert not [p for p in tmp_path.iterdir() if p.name != path.name and not p.name.startswith(f".{path.name}.")]


def test_two_concurrent_writers_leave_one_complete_file_and_readers_never_see_a_part(tmp_path):
    path = tmp_path / "c.npz"
    assert _writer(path, "npz", 5, 1, 200_000).wait() == 0
    ws = [_writer(path, "npz", seed, 15, 200_000) for seed in (3, 4)]
    seen = set()
    while any(w.poll() is None for w in ws):
        seen.add(_read_seed(path, "npz"))  # raises on a partial file
    for w in ws:
        assert w.returncode == 0, w.stderr.read()
    with zipfile.ZipFile(path) as z:
        assert z.testzip() is None  # every CRC good
    assert _read_seed(path, "npz") in (3, 4) and seen <= {3, 4, 5}
    assert [p.name for p in tmp_path.iterdir()] == ["c.npz"]  # no temporary file left


class _Interrupt:
    def __array__(self, dtype=None, copy=None):
        raise KeyboardInterrupt


def test_interrupted_write_keeps_the_old_file_and_no_temporary(tmp_path):
    path = tmp_path / "k.npz"
    outputs.save_npz(path, {"a": np.arange(3.0)}, {"kind": "old"})
    old = path.read_bytes()
    with pytest.raises(KeyboardInterrupt):
        outputs.save_npz(path, {"a": np.arange(5.0), "z": _Interrupt()}, {"kind": "new"})
    assert path.read_bytes() == old and [p.name for p in tmp_path.iterdir()] == ["k.npz"]
    with pytest.raises(KeyboardInterrupt), outputs.atomic_write(tmp_path / "k.md") as f:
        f.write("partial")
        raise KeyboardInterrupt
    assert [p.name for p in tmp_path.iterdir()] == ["k.npz"]


def test_atomic_path_keeps_the_extension_and_replaces(tmp_path):
    target = tmp_path / "sub" / "fig.png"
    with outputs.atomic_path(target) as tmp:
        assert tmp.parent == target.parent and tmp.suffix == ".png" and tmp != target
        tmp.write_bytes(b"new")
    assert target.read_bytes() == b"new" and sorted(p.name for p in target.parent.iterdir()) == ["fig.png"]
    assert oct(target.stat().st_mode & 0o777) != oct(0o600)  # not mkstemp's private mode


def test_write_errors_say_cannot_write(tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    with pytest.raises(OutputError, match="cannot write"):
        outputs.save_npz(blocker / "x.npz", {"a": np.zeros(1)}, {})
    rc, _, err = run(capsys, "sweep", "-q", "--R", "0:1:2", "--alpha", "0:0.6:2", "-o", str(blocker / "s.npz"))
    assert rc == 2 and "cannot write" in err and "cannot read" not in err and err.count("\n") == 1
    rc, _, err = run(capsys, "sweep", "-q", "--params", str(tmp_path / "none.toml"), "-o", str(tmp_path / "s.npz"))
    assert rc == 2 and "cannot read" in err


# ------------------------------------------------------------------ provenance
TOOLCHAIN_KEYS = {"semifoot_gen", "python", "numpy", "numba", "scipy", "sympy", "kernels_sympy"}


@pytest.mark.parametrize("ext", ["npz", "csv", "json"])
def test_every_writer_records_full_provenance_and_loads(tmp_path, ext):
    path = tmp_path / f"f.{ext}"
    meta = outputs.provenance(CompassParams(m_H=7.0), kind="k", grid={"R": [0.0, 0.5], "alpha": [0.1]}, options={"tol": 1e-9})
    if ext == "npz":
        outputs.save_npz(path, {"a": np.zeros(2)}, meta)
    elif ext == "csv":
        outputs.save_csv(path, {"a": np.zeros(2)}, meta)
    else:
        outputs.save_json(path, {"a": [1, 2]}, meta)
        assert outputs.load_json(path)[0] == {"a": [1, 2]}
    rec = outputs.load_provenance(path)
    assert TOOLCHAIN_KEYS <= set(rec["toolchain"]) and rec["toolchain"]["python"] == ".".join(map(str, sys.version_info[:3]))
    assert rec["command"] == sys.argv and rec["model"] == "CompassParams" and rec["options"] == {"tol": 1e-9}
    assert rec["params"]["m_H"] == 7.0 and rec["params"]["R"] is None and rec["swept"] == ["R"]
    assert rec["grid"]["R"] == [0.0, 0.5]


def test_bare_meta_is_completed(tmp_path):
    outputs.save_npz(tmp_path / "b.npz", {"a": np.zeros(1)}, {"kind": "bare"})
    rec = outputs.load_provenance(tmp_path / "b.npz")
    assert TOOLCHAIN_KEYS <= set(rec["toolchain"]) and rec["command"] == sys.argv


def test_cli_records_swept_axes_command_and_options(tmp_path, capsys):
    f = tmp_path / "s.npz"
    argv = ["sweep", "-q", "-p", "m=4", "--R", "0:0.8:3", "--alpha", "0,0.2", "-o", str(f)]
    assert run(capsys, *argv)[0] == 0
    rec = outputs.load_provenance(f)
    assert rec["params"]["R"] is None and rec["swept"] == ["R"] and rec["params"]["m"] == 4.0
    assert rec["grid"]["R"] == [0.0, 0.4, 0.8] and rec["grid"]["alpha"] == [0.0, 0.2]
    assert rec["command"] == ["semifoot", *argv] and rec["options"]["model"] == "compass"
    g = tmp_path / "g.npz"
    assert run(capsys, "gait", "-p", "R=0.3", "-o", str(g))[0] == 0
    opts = outputs.load_provenance(g)["options"]
    assert opts["find_gait"]["tol"] > 0 and "rtol" in opts["find_gait"] and opts["controller"] == "uvpdw"


# ------------------------------------------------------------------ numba cache
def _fake_sources(tmp_path):
    a, b = tmp_path / "rt", tmp_path / "gen"
    for d in (a, b):
        d.mkdir()
        (d / "m.py").write_text("x = 1\n")
    return a, b


def test_refresh_drops_stale_files_under_numba_cache_dir(tmp_path, monkeypatch):
    from numba.core import config

    monkeypatch.setattr(config, "CACHE_DIR", str(tmp_path / "numba_cache"))
    a, b = _fake_sources(tmp_path)
    folder = _cache.cache_folder(a)
    assert folder.is_relative_to(tmp_path / "numba_cache")  # where numba itself puts them
    _cache.refresh(a, b)
    stale = folder / "m.f-1.py311.nbi"
    stale.write_bytes(b"old")
    assert _cache.refresh(a, b) is False and stale.exists()  # unchanged sources keep the cache
    (b / "m.py").write_text("x = 2\n")  # e.g. `make derive` changed a kernel
    assert _cache.refresh(a, b) is True and not stale.exists()


STALE = textwrap.dedent("""
    import sys
    from pathlib import Path
    pkg = Path(sys.argv[1])
    sys.path.insert(0, str(pkg))
    from semifoot_gen import _cache
    _cache.refresh(pkg, pkg)
    import user
    print(user.f())
""")


def test_stale_machine_code_is_not_run_with_numba_cache_dir(tmp_path):
    pkg = tmp_path / "pkg"
    pkg.mkdir()
    (pkg / "kern.py").write_text("import numba\n@numba.njit(cache=True)\ndef g():\n    return 1\n")
    (pkg / "user.py").write_text("import numba\nfrom kern import g\n@numba.njit(cache=True)\ndef f():\n    return g()\n")
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "cache")}
    out = lambda: subprocess.run([PY, "-c", STALE, str(pkg)], env=env, capture_output=True, text=True, check=True).stdout
    assert out().strip() == "1"
    assert any((tmp_path / "cache").rglob("user.f-*.nbi"))  # the cache is in NUMBA_CACHE_DIR, not in pkg
    (pkg / "kern.py").write_text("import numba\n@numba.njit(cache=True)\ndef g():\n    return 2\n")
    assert out().strip() == "2"


def test_read_only_install_with_cold_cache_works_with_one_warning(tmp_path):
    site = tmp_path / "site"
    shutil.copytree(SRC, site / "semifoot_gen", ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copytree(GEN, site / "semifoot_gen" / "generated", ignore=shutil.ignore_patterns("__pycache__"))
    blocker = tmp_path / "blocker"
    blocker.write_text("")
    for d in (site / "semifoot_gen", site / "semifoot_gen" / "generated"):
        (d / "__pycache__").write_text("")  # no in-tree cache folder can exist (works as root too)
    for p in sorted(site.rglob("*"), reverse=True):
        p.chmod(0o555 if p.is_dir() else 0o444)
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    env.update(HOME=str(blocker / "home"), XDG_CACHE_HOME=str(blocker / "cache"), PYTHONPATH=str(site))
    code = ("from semifoot_gen import CompassParams, impact_singular_values\n"
            "print(impact_singular_values(CompassParams(R=0.3), 0.2)[0])")
    try:
        r = subprocess.run([PY, "-c", code], env=env, capture_output=True, text=True, cwd=tmp_path)
    finally:
        for p in site.rglob("*"):
            p.chmod(0o755 if p.is_dir() else 0o644)
    assert r.returncode == 0, r.stderr
    assert r.stderr.count("CacheWarning") == 1 and "Traceback" not in r.stderr
    assert math.isfinite(float(r.stdout))


# ------------------------------------------------------------------ parameters
@pytest.mark.parametrize("cls", [CompassParams, KneedParams])
def test_unknown_parameter_names_raise_parameter_error(cls):
    with pytest.raises(ParameterError) as e:
        cls(foo=1.0, R=0.1)
    assert "foo" in str(e.value) and "m_H" in str(e.value) and isinstance(e.value, ValueError)
    with pytest.raises(ParameterError, match="bar"):
        cls().replace(bar=2.0)


def test_kneed_reports_non_finite_and_physical_problems_together():
    with pytest.raises(ParameterError) as e:
        KneedParams(l2=-1.0, m2=math.nan)
    assert "m2=nan" in str(e.value) and "l2=-1.0" in str(e.value)
    with pytest.raises(ParameterError) as e:
        CompassParams(R="x", m=-1.0, g=math.inf)
    assert all(s in str(e.value) for s in ("R='x'", "m=-1.0", "g=inf"))


@pytest.mark.parametrize("bad", [np.array([0.1, 0.2]), 1j, "0.3", np.bool_(True)])
def test_non_real_numbers_are_refused(bad):
    with pytest.raises(ParameterError, match="R="):
        CompassParams(R=bad)


# ------------------------------------------------------------------ TOML
def _toml(tmp_path, text):
    t = tmp_path / "p.toml"
    t.write_text(textwrap.dedent(text))
    return t


def test_toml_top_level_keys_and_params_table_are_merged(tmp_path, capsys):
    t = _toml(tmp_path, "m_H = 12.0\n[params]\nm = 3.0\n")
    f = tmp_path / "s.npz"
    assert run(capsys, "sweep", "-q", "--params", str(t), "--R", "0:1:2", "--alpha", "0:0.6:2", "-o", str(f))[0] == 0
    p = outputs.load_provenance(f)["params"]
    assert p["m_H"] == 12.0 and p["m"] == 3.0


def test_toml_problems_are_all_reported(tmp_path, capsys):
    t = _toml(tmp_path, """
        m_H = 12.0
        a = "0.4"
        g = true
        [params]
        m_H = 11.0
        bogus = 1.0
        l = [1.0]
        [params.inner]
        x = 1
        [other]
        y = 2
    """)
    rc, _, err = run(capsys, "sweep", "--params", str(t), "-o", str(tmp_path / "s.npz"))
    assert rc == 2 and err.count("\n") == 1
    for needle in ("m_H is given both", "a = '0.4'", "g = True", "bogus", "l = [1.0]", "[inner]", "[other]"):
        assert needle in err, needle


# ------------------------------------------------------------------ exit codes and limits
def test_help_documents_exit_codes_and_debug(capsys):
    with pytest.raises(SystemExit) as e:
        cli.main(["--help"])
    out = capsys.readouterr().out
    assert e.value.code == 0
    for needle in ("exit codes", " 1 ", " 2 ", " 3 ", "130", "--debug", "bug"):
        assert needle in out, needle


@pytest.mark.parametrize("argv, needles", [
    (["sweep", "--R", ""], ["--R ''"]),
    (["gait", "--controller", "passive", "--phi", "0.3"], ["--phi 0.3", "passive"]),
    (["sweep", "--R", "0:1:10000000000000"], ["GiB", "limit"]),
    (["sweep", "--R", "0:1:100000", "--alpha", "0:0.5:100000"], ["GiB", "limit", "--R x --alpha"]),
    (["gait-map", "-p", "gamma=0.05", "--R", "0.3", "--phi", "0.02"], ["gamma=0.05"]),
    (["gait-map", "--R", "0:2:3", "--phi", "0,1"], ["R=2.0", "phi=0.0", "phi=1.0"]),
    (["sweep", "-p", "foo=1", "-p", "m=-1", "--R", "0:2:2", "--alpha=-1,0"], ["foo", "m=-1.0", "R=2.0", "alpha"]),
    (["sweep", "--bogus"], ["--bogus"]),
])
def test_bad_input_is_one_line_exit_2_before_any_work(tmp_path, capsys, monkeypatch, argv, needles):
    monkeypatch.setattr(compute, "sweep_data", lambda *a, **k: pytest.fail("work started"))
    monkeypatch.setattr(compute, "gait_map_data", lambda *a, **k: pytest.fail("work started"))
    try:
        rc, _, err = run(capsys, *argv, "-o", str(tmp_path / "x.npz"))
    except SystemExit as e:  # argparse
        rc, err = e.code, capsys.readouterr().err
    assert rc == 2 and err.count("\n") == 1 and "Traceback" not in err, err
    for needle in needles:
        assert needle in err, needle


def test_check_grid_memory_states_estimate_and_limit():
    _checks.check_grid_memory(1000, 8, "tiny grid", available=2**30)
    with pytest.raises(InputError) as e:
        _checks.check_grid_memory(10**9, 8, "the R x phi grid", available=2**30)
    msg = str(e.value)
    assert "the R x phi grid" in msg and "7.45 GiB" in msg and "0.5 GiB" in msg
    with pytest.raises(InputError, match="bytes_per_point"):
        _checks.check_grid_memory(10, -1, "x")
    assert _checks.available_memory() is None or _checks.available_memory() > 0


def test_a_bug_is_one_line_exit_3_traceback_only_with_debug(tmp_path, capsys, monkeypatch):
    def broken(*a, **k):
        raise ZeroDivisionError("float division by zero")

    monkeypatch.setattr(compute, "sweep_data", broken)
    argv = ["sweep", "-q", "--R", "0:1:2", "--alpha", "0:0.6:2", "-o", str(tmp_path / "b.npz")]
    rc, _, err = run(capsys, *argv)
    assert rc == 3 and err.count("\n") == 1 and "bug" in err and "--debug" in err and "Traceback" not in err
    rc, _, err = run(capsys, "--debug", *argv)
    assert rc == 3 and "Traceback" in err and "ZeroDivisionError" in err


def test_ctrl_c_exits_130_and_leaves_no_partial_file(tmp_path, capsys, monkeypatch):
    f = tmp_path / "s.npz"
    outputs.save_npz(f, {"a": np.zeros(1)}, {"kind": "old"})
    old = f.read_bytes()

    save = outputs.save_npz

    def interrupted_save(path, arrays, meta):  # Ctrl-C in the middle of writing the members
        return save(path, {**arrays, "zz": _Interrupt()}, meta)

    monkeypatch.setattr(outputs, "save_npz", interrupted_save)
    rc, _, err = run(capsys, "sweep", "-q", "--R", "0:1:2", "--alpha", "0:0.6:2", "-o", str(f))
    assert rc == 130 and "interrupted" in err and err.count("\n") == 1
    assert f.read_bytes() == old and [p.name for p in tmp_path.iterdir()] == ["s.npz"]


def test_sweep_kneed_and_gait_map_file_loads_with_gaitmap_load(tmp_path, capsys):
    from semifoot_gen import GaitMap

    rc, _, err = run(capsys, "sweep", "-q", "--model", "kneed", "--alpha", "0:0.4:3", "-o", str(tmp_path / "k.npz"))
    assert rc == 0, err
    with np.load(tmp_path / "k.npz") as d:
        assert d["R"].max() == KneedParams().l3  # the default grid runs to the kneed bound l3
    f = tmp_path / "m.npz"
    assert run(capsys, "gait-map", "-q", "--R", "0.3", "--phi", "0.015", "-o", str(f))[0] == 0
    m = GaitMap.load(f)
    assert m.exists.shape == (1, 1) and json.loads(json.dumps(outputs.load_provenance(f)["grid"]))["phi"] == [0.015]


def test_sigint_during_a_sweep_exits_130_and_keeps_the_old_file(tmp_path):
    path = tmp_path / "big.npz"
    outputs.save_npz(path, {"a": np.zeros(1)}, {"kind": "old"})
    old = path.read_bytes()
    p = subprocess.Popen([PY, "-m", "semifoot_gen.cli", "sweep", "-q", "--R", "0:1:4000", "--alpha", "0:0.6:1000", "-o", str(path)],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    _wait_for_write(path, _stamp(path), timeout=120)  # the sweep is done, the 64 MB file is being written
    p.send_signal(signal.SIGINT)
    _, err = p.communicate(timeout=60)  # a hang guard only (no speed claim; the timing is in bench/)
    assert p.returncode == 130, err
    assert "interrupted" in err and "Traceback" not in err
    assert path.read_bytes() == old and [q.name for q in tmp_path.iterdir()] == ["big.npz"]


@pytest.mark.parametrize("bad, kind", [([True, False], "booleans"), ([0.1, True], "booleans"), ("0.3", "strings"),
                                       ([0.1, None], "objects"), ([[0.1], [0.1, 0.2]], "ragged")])
def test_angles_and_states_refuse_what_numpy_would_silently_convert(bad, kind):
    from semifoot_gen import impact_matrix

    with pytest.raises(InputError, match=kind):
        impact_matrix(CompassParams(), bad)
    with pytest.raises(InputError, match=kind):
        _checks.rows(bad, 2, "theta")
