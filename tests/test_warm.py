"""Filling the numba cache ahead of use (semifoot_gen.warm, ``semifoot warm``).

The end-to-end check runs in fresh processes with an empty NUMBA_CACHE_DIR:
after warm() of the engine and one model, a new process finds that model's
first gait without compiling anything (no numba compile event, every model
cfunc loaded from the cache).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

from semifoot_gen import CompassParams, KneedParams, UVPDW, find_gait, simulate, warm
from semifoot_gen.errors import ParameterError
from semifoot_gen.hybrid import loop as LP
from semifoot_gen.hybrid import newton as NW
from semifoot_gen.models import registry


def test_tasks_are_the_engine_and_every_registered_model():
    names = sorted(m.name for m in registry.models())
    assert sorted(warm.tasks()) == sorted([warm.ENGINE, *names])
    assert sorted(warm.tasks(["kneed"])) == sorted([warm.ENGINE, "kneed"])


def test_an_unknown_model_is_refused_before_any_work():
    with pytest.raises(ParameterError, match="unknown model 'walker9'"):
        warm.warm(["walker9"])


def test_cli_refuses_a_bad_process_count(capsys):
    from semifoot_gen.cli.main import main

    assert main(["warm", "--processes", "0"]) == 2
    assert "--processes must be >= 1" in capsys.readouterr().err


@pytest.mark.parametrize("params, controller", [(CompassParams(R=0.3), UVPDW(phi=0.02)),
                                                (KneedParams(R=0.4), UVPDW(phi=0.015))])
def test_the_engine_is_compiled_with_the_argument_types_of_the_analyses(params, controller):
    """The stand-in calls of compile_engine type the engine's entry points as the analyses' calls do."""
    g = find_gait(params, controller)
    assert g.converged
    simulate(params, controller, g.state, steps=1)
    used = {d: set(d.signatures) for d in (NW.newton, LP.walk, LP.outputs)}
    warm.compile_engine()
    for d, sigs in used.items():
        assert set(d.signatures) == sigs, f"{d.py_func.__name__}: compile_engine typed it differently"  # no new signature


CHECK = """
import json
from numba.core import event as ev
compiled = []
class L(ev.Listener):
    def on_start(self, e): compiled.append(e.data["dispatcher"].py_func.__qualname__)
    def on_end(self, e): pass
ev.register("numba:compile", L())
from semifoot_gen import CompassParams, UVPDW, find_gait
from semifoot_gen.models.compass import model as compass
g = find_gait(CompassParams(R=0.3), UVPDW(phi=0.02))
f = tuple(compass.MODEL.funcs) + (compass.MODEL.output_func,) + tuple(compass.MODEL.jac_funcs)
print(json.dumps(dict(converged=bool(g.converged), compiled=compiled, loaded=[c.cache_hits for c in f])))
"""


def test_after_warm_the_first_gait_compiles_nothing(tmp_path):
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "cache"))
    warmed = subprocess.run([sys.executable, "-m", "semifoot_gen.cli", "warm", "--model", "compass", "-j", "2"],
                            env=env, capture_output=True, text=True, timeout=900)
    assert warmed.returncode == 0, warmed.stderr
    assert "engine" in warmed.stdout and "compass" in warmed.stdout
    out = subprocess.run([sys.executable, "-c", CHECK], env=env, capture_output=True, text=True, timeout=600, check=True)
    r = json.loads(out.stdout.strip().splitlines()[-1])
    assert r["converged"]
    assert r["compiled"] == []
    assert r["loaded"] == [1] * len(r["loaded"])
