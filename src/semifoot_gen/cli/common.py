"""Helpers the command modules share: problem gathering, recorded keyword defaults, the foot-size range."""

from __future__ import annotations

import inspect

from semifoot_gen.cli.args import CLIError
from semifoot_gen.errors import InputError, ParameterError

SWEEP_BYTES_PER_POINT = 64  # sigma1, sigma2, the CSV's R/alpha columns, the NPZ writer's copies [bytes]
MAP_BYTES_PER_POINT = 4096  # a Gait per point while the map runs, then ~20 arrays [bytes]


def gather(problems: list, fn, *args, **kw):
    """``fn(*args, **kw)``, or None with its CLIError/ParameterError/InputError message appended to ``problems``."""
    try:
        return fn(*args, **kw)
    except (CLIError, ParameterError, InputError) as exc:
        problems.append(str(exc))
        return None


def keyword_defaults(func) -> dict:
    """The keyword defaults of ``func`` (its tolerances and limits), as recorded in the files."""
    return {n: p.default for n, p in inspect.signature(func).parameters.items()
            if p.default is not inspect.Parameter.empty and isinstance(p.default, (int, float, str, bool, type(None)))}


def R_max(params) -> float:
    """The largest foot radius the parameters' model allows [m] (the default sweep grid ends there)."""
    from semifoot_gen.models.registry import model_of

    model = model_of(params)
    if model.R_max is None:
        raise CLIError(f"the {model.name} model has no foot radius R to sweep; sweep its parameters with --axis NAME=RANGE")
    return float(model.R_max(params))
