"""The heel-strike matrix N and its singular values over any two shape or gait parameters.

    from semifoot_gen import ConvexFootParams, shape_sweep
    s = shape_sweep(ConvexFootParams(rho0=0.4), {"e": np.linspace(-0.1, 0.1, 21), "alpha": np.linspace(0.05, 0.5, 10)})
    s["sigma1"]  # (21, 10) [kg m^2]

Works for any registered model with the ``impact_singular_values``
capability: each axis is a field of its parameter class or ``alpha`` (the
half inter-leg angle at heel-strike [rad]); without an alpha axis give
``alpha=`` (a float).  Every grid point's parameters are validated; one
InputError lists every problem.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from semifoot_gen import _checks
from semifoot_gen.errors import InputError, ParameterError
from semifoot_gen.models.registry import model_of

PARAMS_BYTES = 2048  # one parameter dataclass instance, held per grid point when neither axis is alpha [bytes]


def _axis_problems(params, axes, alpha):
    fields = {f.name for f in dataclasses.fields(params)}
    problems = []
    if not isinstance(axes, dict) or len(axes) != 2:
        return [f"shape_sweep takes two axes {{name: values}}; got {axes!r}"]
    for name in axes:
        if name != "alpha" and name not in fields:
            problems.append(f"unknown axis {name!r} (the {type(params).__name__} fields: {', '.join(sorted(fields))}; or alpha)")
    if "alpha" not in axes and alpha is None:
        problems.append("without an alpha axis give alpha= (the half inter-leg angle [rad])")
    if "alpha" in axes and alpha is not None:
        problems.append("alpha is an axis: do not give alpha= as well")
    return problems


def _values(name, values, problems):
    try:
        arr = _checks.real_array(values, name)
        _checks.finite(arr, name)
    except InputError as exc:
        problems.append(str(exc))
        return None
    if arr.ndim != 1 or arr.size == 0:
        problems.append(f"axis {name} must be a non-empty 1-D array; got shape {arr.shape}")
        return None
    return arr.astype(float)


def shape_sweep(params, axes: dict, alpha=None) -> dict:
    """sigma1 >= sigma2 of N [kg m^2] on the grid axes[0] x axes[1] (dict order), every other value from ``params``.

    Returns {name1: values, name2: values, "sigma1": (n1, n2), "sigma2": (n1, n2), "alpha": ...}.
    An axis "alpha" is the half inter-leg angle [rad] in (0, pi/2); other axes are parameter fields (SI units).
    """
    model = model_of(params)
    sv = model.capability("impact_singular_values")
    problems = _axis_problems(params, axes, alpha)
    if problems:
        raise InputError("; ".join(problems))
    names = list(axes)
    per_point = 16 + (PARAMS_BYTES if "alpha" not in names else 0)  # sigma1, sigma2 (+ one Params per point)
    _checks.check_grid_memory(_checks.grid_points(*axes.values()), per_point, f"shape_sweep: the {' x '.join(names)} grid")
    vals = [_values(n, axes[n], problems) for n in names]
    if alpha is not None:
        try:
            _checks.angles(alpha, "alpha", 0.0, math.pi / 2)
        except InputError as exc:
            problems.append(str(exc))
    if "alpha" in names and vals[names.index("alpha")] is not None:
        try:
            _checks.angles(vals[names.index("alpha")], "alpha", 0.0, math.pi / 2)
        except InputError as exc:
            problems.append(str(exc))
    if problems:
        raise InputError("; ".join(problems))
    outer = [i for i, n in enumerate(names) if n != "alpha"][0]
    inner = 1 - outer
    grid_params = []
    for v in vals[outer]:
        changes = {names[outer]: float(v)}
        if names[inner] != "alpha":
            row = []
            for w in vals[inner]:
                row.append(_replace(params, {**changes, names[inner]: float(w)}, problems))
            grid_params.append(row)
        else:
            grid_params.append(_replace(params, changes, problems))
    if problems:
        raise InputError(f"{len(problems)} grid point(s) are not valid parameters: " + "; ".join(problems[:5])
                         + (" ..." if len(problems) > 5 else ""))
    s1 = np.empty((vals[outer].size, vals[inner].size))
    s2 = np.empty_like(s1)
    for i, gp in enumerate(grid_params):
        if names[inner] == "alpha":
            s1[i], s2[i] = sv(gp, vals[inner])
        else:
            for j, q in enumerate(gp):
                s1[i, j], s2[i, j] = sv(q, float(alpha))
    if outer == 1:
        s1, s2 = s1.T.copy(), s2.T.copy()
    out = {names[0]: vals[0], names[1]: vals[1], "sigma1": s1, "sigma2": s2}
    if alpha is not None:
        out["alpha"] = np.array(float(alpha))
    return out


def _replace(params, changes, problems):
    try:
        return params.replace(**changes)
    except (ParameterError, TypeError) as exc:
        problems.append(f"{changes}: {exc}")
        return None
