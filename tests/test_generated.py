"""The generated layer: current, deterministic, self-checking, equal to its SymPy source."""

import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

from semifoot_gen import _kernels
from semifoot_gen.errors import KernelManifestError

ROOT = Path(__file__).resolve().parent.parent


def _run(*args, **kw):
    return subprocess.run([sys.executable, *args], cwd=ROOT, capture_output=True, text=True, **kw)


@pytest.fixture(scope="module")
def fresh(tmp_path_factory):
    """One derivation into a temporary folder (``python -m derive --out``), shared by the checks below."""
    out = tmp_path_factory.mktemp("derived")
    r = _run("-m", "derive", "--out", str(out))
    assert r.returncode == 0, r.stderr
    return out


def test_committed_kernels_are_current(fresh, capsys):
    """`make check-generated`: a fresh derivation equals generated/ byte for byte."""
    from derive.__main__ import compare, report

    assert report(compare(fresh, ROOT / "generated")) == 0, capsys.readouterr().err


def test_check_reports_diff_and_fix(fresh, tmp_path, capsys):
    from derive.__main__ import compare, report

    stale = tmp_path / "generated"
    shutil.copytree(ROOT / "generated", stale, ignore=shutil.ignore_patterns("__pycache__"))
    text = (stale / "compass.py").read_text().replace("def energy(", "def energy_renamed(", 1)
    (stale / "compass.py").write_text(text)
    (stale / "extra.py").write_text("x = 1\n")
    assert report(compare(fresh, stale)) == 1
    err = capsys.readouterr().err
    assert "-def energy_renamed(" in err and "+def energy(" in err
    assert "not written by derive" in err and "extra.py" in err
    assert "make derive" in err


def test_runtime_refuses_tampered_kernels(tmp_path):
    gen = tmp_path / "generated"
    shutil.copytree(ROOT / "generated", gen, ignore=shutil.ignore_patterns("__pycache__"))
    _kernels.check_manifest(gen)  # an untouched copy passes (no derive/ beside it)
    with open(gen / "compass.py", "a") as f:
        f.write("# hand edit\n")
    with pytest.raises(KernelManifestError, match=r"compass.py differs .*make derive"):
        _kernels.check_manifest(gen)


def test_runtime_refuses_kernels_older_than_derive(tmp_path):
    shutil.copytree(ROOT / "generated", tmp_path / "generated", ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copytree(ROOT / "derive", tmp_path / "derive", ignore=shutil.ignore_patterns("__pycache__"))
    _kernels.check_manifest(tmp_path / "generated")
    with open(tmp_path / "derive" / "models" / "compass" / "mechanics.py", "a") as f:
        f.write("\n# a change to the derivation\n")
    with pytest.raises(KernelManifestError, match="derive/ changed"):
        _kernels.check_manifest(tmp_path / "generated")


def test_runtime_imports_without_sympy():
    code = (
        "import sys; sys.modules['sympy'] = None\n"
        "import importlib, pkgutil, semifoot_gen as s\n"
        "for m in pkgutil.walk_packages(s.__path__, 'semifoot_gen.'): importlib.import_module(m.name)\n"
        "print(s.impact_singular_values(s.CompassParams(R=0.5), 0.2)[0])\n"
        "assert 'sympy' not in [m.split('.')[0] for m in sys.modules if sys.modules[m] is not None]\n"
    )
    r = _run("-c", code)
    assert r.returncode == 0, r.stderr
    assert float(r.stdout) > 0


def test_derive_pin_matches_pyproject():
    import tomllib

    from derive.__main__ import KERNEL_API, SYMPY_PIN

    extras = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["optional-dependencies"]
    assert f"sympy=={SYMPY_PIN}" in extras["derive"]
    assert KERNEL_API == _kernels.KERNEL_API
    assert _kernels.MANIFEST["sympy"] == SYMPY_PIN


@pytest.fixture(scope="module")
def compass_kernels():
    from derive.models.compass import script

    return script.kernels()


def _random_args(kernel, rng):
    vals = {}
    args = []
    for a in kernel.args:
        if a.is_scalar:
            v = rng.uniform(0.05, 0.7)
            vals[a.symbols] = v
            args.append(v)
        else:
            if a.name == "p":  # physical: [mH, m, l, a, R, g, gamma, I]
                l = rng.uniform(0.5, 1.5)
                v = np.array([rng.uniform(1, 10), rng.uniform(0.5, 5), l, l * rng.uniform(0.2, 0.8),
                              l * rng.uniform(0, 1), 9.81, rng.uniform(-0.2, 0.2), rng.uniform(0, 0.3)])
            else:
                v = rng.uniform(-0.8, 0.8, len(a.symbols))
            vals.update(zip(a.symbols, v))
            args.append(v)
    return args, vals


def test_kernels_equal_lambdify_of_their_expressions(compass_kernels):
    """Each generated kernel against sympy.lambdify of the same expression (PyDy-style)."""
    from semifoot_gen.generated import compass as gen

    rng = np.random.default_rng(7)
    for k in compass_kernels:
        for _ in range(5):
            args, vals = _random_args(k, rng)
            syms = list(vals)
            f = sp.lambdify(syms, k.expr, "numpy")
            want = np.array(f(*[vals[s] for s in syms]), dtype=float)
            fn = getattr(gen, k.name)
            if isinstance(k.expr, (list, tuple, sp.MatrixBase)):
                got = np.empty(want.shape if not isinstance(k.expr, sp.MatrixBase) or k.expr.shape[1] > 1
                               else (k.expr.shape[0],))
                fn(*args, got)
                want = want.reshape(got.shape)
            else:
                got = fn(*args)
            np.testing.assert_allclose(got, want, rtol=1e-11, atol=1e-11, err_msg=k.name)


def test_every_kernel_has_preamble_ops_and_docstring():
    text = (ROOT / "generated" / "compass.py").read_text()
    assert text.startswith("# Generated by derive/models/compass/")
    assert "Do NOT edit by hand" in text.splitlines()[0]
    assert text.count("# Total ops:") == text.count("@nb.njit")
    assert text.count("Arguments, in order:") == text.count("@nb.njit")


@pytest.mark.slow
def test_wheel_ships_the_kernels(tmp_path):
    """`pip install .` gives a package whose kernels come inside the wheel."""
    r = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(tmp_path), str(ROOT)],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    (wheel,) = tmp_path.glob("semifoot_gen-*.whl")
    names = zipfile.ZipFile(wheel).namelist()
    for f in ("semifoot_gen/generated/compass.py", "semifoot_gen/generated/convex.py", "semifoot_gen/generated/manifest.json",
              "semifoot_gen/impact/__init__.py"):
        assert f in names
    src = ROOT / "src"
    missing = [str(p.relative_to(src)) for p in sorted(src.glob("semifoot_gen/**/*.py")) if str(p.relative_to(src)) not in names]
    assert not missing, f"modules missing from the wheel (setup.py lists every package under src/): {missing}"
    assert not any(n.startswith("derive/") for n in names)


def test_numba_cache_dropped_when_any_source_changes(tmp_path):
    """A cached runtime function must not outlive a change to a kernel it calls (numba keys on its own file)."""
    from semifoot_gen import _cache

    rt, gen = tmp_path / "rt", tmp_path / "gen"
    for d in (rt, gen):
        d.mkdir()
        (d / "mod.py").write_text("x = 1\n")
    (rt / "__pycache__").mkdir()
    cached = rt / "__pycache__" / "mod.f-1.py311.nbi"
    cached.write_text("machine code")
    assert _cache.refresh(rt, gen) is True and not cached.exists()
    cached.write_text("machine code")
    assert _cache.refresh(rt, gen) is False and cached.exists()  # nothing changed: cache kept
    (gen / "mod.py").write_text("x = 2\n")  # `make derive` changed a kernel
    assert _cache.refresh(rt, gen) is True and not cached.exists()
