"""Store attributes: units of the axes, the parameters, model, controller, options and versions."""

from __future__ import annotations

import dataclasses
import importlib.metadata
import json
import platform
import re

from semifoot_gen.atlases.spec import FORMAT, AtlasSpec

# used when a parameter class's docstring has no "Field default unit" table row for a field
FALLBACK_UNITS = {"phi": "rad", "gamma": "rad", "singular_threshold": "rad/s", "g": "m/s^2", "R": "m"}
PACKAGES = ("numpy", "numba", "scipy", "dask", "distributed", "zarr", "xarray")


def field_units(cls) -> dict:
    """{field: unit} read from the class docstring's table ('m_H   10.0   kg   > 0   hip point mass')."""
    out = {}
    names = {f.name for f in dataclasses.fields(cls)} if dataclasses.is_dataclass(cls) else set()
    for line in (cls.__doc__ or "").splitlines():
        m = re.match(r"\s*(\w+)\s+(-?[\d.]+(?:e-?\d+)?)\s+(\S+(?: m\^2)?)\s", line)
        if m and m.group(1) in names and m.group(1) not in out:
            out[m.group(1)] = m.group(3)
    return out


def versions() -> dict:
    """Versions of everything that shapes the numbers or the store."""
    import semifoot_gen

    out = {"semifoot_gen": semifoot_gen.__version__, "python": platform.python_version()}
    for name in PACKAGES:
        try:
            out[name] = importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            out[name] = None
    try:  # the kernel manifest (SymPy version, derive-source hash), if this layout still provides it
        from semifoot_gen.reporting.outputs import toolchain

        out.update({k: v for k, v in toolchain().items() if k.startswith("kern")})
    except Exception:  # noqa: BLE001  (versions are a record, never a reason to fail)
        pass
    return out


def attributes(spec: AtlasSpec) -> dict:
    """The Dataset's attrs (plain strings and numbers; structured ones as JSON)."""
    units = {**FALLBACK_UNITS, **field_units(type(spec.params)), **field_units(type(spec.controller))}
    fp = spec.fingerprint()
    return {
        "title": f"semifoot_gen gait atlas: {fp['model']}, {fp['controller']['type']}, axes {' x '.join(spec.names)}",
        "model": fp["model"],
        "params": json.dumps(fp["params"], sort_keys=True),
        "controller": json.dumps(fp["controller"], sort_keys=True),
        "find_options": json.dumps(fp["find"], sort_keys=True),
        "axes": list(spec.names),
        "chunk_shape": list(spec.chunk),
        "atlas_format": FORMAT,
        "versions": json.dumps(versions(), sort_keys=True),
        "seeding": "continuation along the last axis inside a chunk (previous converged point), "
                   "else find_gait's default search",
        "axis_units": {n: units.get(n, "") for n in spec.names},
    }
