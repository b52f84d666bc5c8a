"""The registry is the only list of models: model packages, plug-ins by entry point, nothing else names a model."""

from __future__ import annotations

import ast
import re
import dataclasses
import io
import math
import os
import subprocess
import sys
import textwrap
from contextlib import redirect_stdout
from pathlib import Path

import pytest

import semifoot_gen as sg
from semifoot_gen.models import registry

SRC = Path(sg.__file__).resolve().parent
BUILTIN = registry.builtin_names()


def _sources():
    for path in sorted(SRC.rglob("*.py")):
        rel = path.relative_to(SRC)
        owner = rel.parts[1] if rel.parts[0] == "models" and len(rel.parts) > 2 else None
        yield path, rel, owner


def _named_imports(tree):
    """(module, lineno) of every import, with `from a import b` also giving a.b."""
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for a in node.names:
                yield a.name, node.lineno
        elif isinstance(node, ast.ImportFrom) and node.module:
            yield node.module, node.lineno
            for a in node.names:
                yield f"{node.module}.{a.name}", node.lineno


def test_no_model_is_named_outside_its_own_package():
    """Outside models/NAME/: no string "NAME", no import of that model's package, generated module or kernels.

    Inside another model's package, the kernels (layout constants) of NAME stay forbidden; building on NAME's
    public functions is allowed (the kneed walker's heel-strike is the compass model's two-link impact, Sec. III).
    """
    assert set(BUILTIN) >= {"compass", "kneed", "convex"}
    problems = []
    for path, rel, owner in _sources():
        tree = ast.parse(path.read_text(), str(rel))
        for name in BUILTIN:
            if name == owner:
                continue
            for node in ast.walk(tree):
                if isinstance(node, ast.Constant) and node.value == name:
                    problems.append(f"{rel}:{node.lineno}: the string {name!r}")
                if (isinstance(node, ast.Call) and getattr(node.func, "id", getattr(node.func, "attr", None)) == "load"
                        and node.args and isinstance(node.args[0], ast.Constant) and node.args[0].value == name):
                    problems.append(f"{rel}:{node.lineno}: load({name!r})")
            for mod, line in _named_imports(tree):
                parts = mod.split(".")
                if parts[:3] == ["semifoot_gen", "generated", name]:
                    problems.append(f"{rel}:{line}: imports generated/{name}.py")
                elif parts[:3] == ["semifoot_gen", "models", name]:
                    if owner is None or parts[3:4] == ["kernels"]:
                        problems.append(f"{rel}:{line}: imports {mod}")
    assert not problems, "model names outside their packages:\n" + "\n".join(problems)


def test_the_name_check_catches_a_model_name():
    """The check above is not vacuous: a string naming a model is found by the same walk."""
    tree = ast.parse(f'x = {BUILTIN[0]!r}\nfrom semifoot_gen.models.{BUILTIN[0]}.kernels import K\n')
    assert any(isinstance(n, ast.Constant) and n.value == BUILTIN[0] for n in ast.walk(tree))
    assert f"semifoot_gen.models.{BUILTIN[0]}.kernels" in {m for m, _ in _named_imports(tree)}


def test_every_model_package_is_registered_with_its_exports():
    assert set(BUILTIN) <= set(registry.names())
    for m in registry.models():
        assert getattr(sg, m.params_class.__name__) is m.params_class
        assert m.params_class.__name__ in sg.__all__
        for name, obj in m.exports.items():
            assert getattr(sg, name) is obj
        assert registry.model_named(m.name) is m and registry.model_of(m.params_class()) is m
    assert sum(m.default for m in registry.models()) == 1


@pytest.mark.parametrize("model", registry.models(), ids=lambda m: m.name)
def test_parameter_base_for_every_model(model):
    """One ParameterError listing every problem (unknown fields included), replace, vector, as_dict, units."""
    cls = model.params_class
    p = cls()
    fields = [f.name for f in dataclasses.fields(cls)]
    with pytest.raises(sg.ParameterError) as exc:
        cls(foo=1, bar=2)
    assert "foo" in str(exc.value) and "bar" in str(exc.value) and fields[0] in str(exc.value)
    with pytest.raises(sg.ParameterError) as exc:
        cls(**{fields[0]: math.nan, fields[1]: "x"})
    assert len(exc.value.problems) >= 2
    assert p.replace(**{fields[0]: getattr(p, fields[0])}) == p
    assert p.as_dict() == {f: getattr(p, f) for f in fields}
    v = p.vector()
    assert list(v) == [float(getattr(p, f)) for f in model.kernels.PARAM_FIELDS]
    assert set(cls.units()) == set(fields)
    if model.foot_field is not None:
        assert model.foot_field in fields and cls.units()[model.foot_field] == "m"


def _help(argv) -> str:
    from semifoot_gen.cli.main import main

    out = io.StringIO()
    with redirect_stdout(out), pytest.raises(SystemExit):
        main(argv)
    return out.getvalue()


@pytest.mark.parametrize("command", ["gait", "gait-map", "atlas"])
def test_cli_model_choices_are_the_registry(command):
    text = " ".join(_help([command, "--help"]).split())
    choices = "{" + ",".join(registry.names()) + "}"
    assert choices in text


def test_sweep_and_optimise_offer_the_models_with_the_capability():
    text = " ".join(_help(["sweep", "--help"]).split())
    assert "{" + ",".join(registry.with_capability("sv_sweep")) + "}" in text
    text = " ".join(_help(["optimise-foot", "--help"]).split())
    assert "{" + ",".join(registry.with_capability("foot_shape")) + "}" in text


PLUGIN = '''
import dataclasses
from semifoot_gen import CompassParams
from semifoot_gen.models import registry

@dataclasses.dataclass(frozen=True)
class LabParams(CompassParams):
    """A lab's own walker: the compass model under another name (a stand-in for a package of its own)."""

_base = registry.model_named("compass")
MODEL = dataclasses.replace(_base, name="lab_walker", params_class=LabParams, default=False, exports={},
                            description="a plug-in from another package")
'''


def _plugin_dir(tmp_path, entry_points: str) -> Path:
    (tmp_path / "lab_walker.py").write_text(textwrap.dedent(PLUGIN))
    info = tmp_path / "lab_walker-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: lab-walker\nVersion: 0.1\n")
    (info / "entry_points.txt").write_text(textwrap.dedent(entry_points))
    return tmp_path


def _run(code: str, path: Path) -> subprocess.CompletedProcess:
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(path), *sys.path]))
    return subprocess.run([sys.executable, "-c", textwrap.dedent(code)], env=env, capture_output=True, text=True,
                          timeout=600)


def test_a_model_from_another_package_by_entry_point(tmp_path):
    """An installed package's entry point (group semifoot_gen.models) adds a model the CLI and analyses take."""
    d = _plugin_dir(tmp_path, """
        [semifoot_gen.models]
        lab_walker = lab_walker:MODEL
        broken_walker = no_such_module:MODEL
        """)
    r = _run("""
        import warnings
        warnings.simplefilter("ignore")
        import semifoot_gen as sg
        from semifoot_gen.models import registry
        from lab_walker import LabParams
        print(registry.names())
        print(sorted(registry.broken()))
        print(registry.model_of(LabParams()).name, sg.LabParams is LabParams)
        g = sg.find_gait(LabParams(R=0.3), sg.UVPDW(phi=0.01))
        h = sg.find_gait(sg.CompassParams(R=0.3), sg.UVPDW(phi=0.01))
        print(g.converged, abs(g.state - h.state).max() < 1e-12)
        """, d)
    assert r.returncode == 0, r.stderr
    lines = r.stdout.splitlines()
    assert "lab_walker" in lines[0] and "compass" in lines[0]
    assert lines[1] == "['broken_walker']"
    assert lines[2] == "lab_walker True"
    assert lines[3] == "True True"


def test_a_broken_plugin_is_named_in_a_warning(tmp_path):
    d = _plugin_dir(tmp_path, """
        [semifoot_gen.models]
        broken_walker = no_such_module:MODEL
        """)
    r = _run("""
        from semifoot_gen.models import registry
        print(registry.names())
        """, d)
    assert r.returncode == 0, r.stderr
    assert "broken_walker" in r.stderr and "no_such_module" in r.stderr
    assert "compass" in r.stdout


ROOT = SRC.parent.parent
# a repository path cited in a comment or docstring (not a placeholder such as generated/NAME.py or a glob)
CITED = re.compile(r"(?<![\w/.])((?:derive|src/semifoot_gen|tests|generated|docs|bench|examples)/[\w/.\-]*\w)(?![\w*])")


def test_every_path_a_comment_cites_exists():
    """Comments and docstrings cite files of this repository only (none that moved, none outside it)."""
    if not (ROOT / "derive" / "__main__.py").is_file():
        pytest.skip("an installed package: derive/, tests/ and bench/ are not beside it")  # the wheel has no sources
    bad = []
    for folder in ("src", "derive", "tests", "bench"):
        for f in sorted((ROOT / folder).rglob("*.py")):
            for n, line in enumerate(f.read_text().splitlines(), 1):
                for m in CITED.finditer(line):
                    ref = m.group(1).rstrip(".")
                    if "NAME" in ref or (ROOT / ref).exists() or (SRC / ref).exists():
                        continue
                    bad.append(f"{f.relative_to(ROOT)}:{n}: {ref}")
    assert not bad, "cited paths that do not exist:\n" + "\n".join(bad)
