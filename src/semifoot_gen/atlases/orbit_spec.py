"""What an orbit diagram is: one parameter axis walked in order, the walk's settings, chunking and fingerprint.

A chunk is a contiguous run of the axis values: the warm start (the previous
value's last state) runs inside a chunk, and each chunk starts afresh
(``start`` if given, else the period-1 gait at its first value when stable,
else ramped in from the nearest preceding value where it is;
analysis/orbit_start.py).  The attractor found does not depend on the chunk
size, the numbers do (the transients differ), so the chunk size is part of
the fingerprint.
"""

from __future__ import annotations

import dataclasses
import math
import numbers

import numpy as np

from semifoot_gen.atlases.spec import FIND_DEFAULTS, AtlasSpec, _find_options, _owner, _probe, axis_values
from semifoot_gen.errors import InputError

ORBIT_FORMAT = 2  # 2: chunks ramp in (analysis/orbit_start.py); a store of format 1 is not resumed
DEFAULT_CHUNK = 50  # values per chunk: one fresh start per 50 values, and enough chunks to keep the workers busy
MAX_KEEP = 100_000
MAX_TRANSIENT = 1_000_000
# the atlas's options, but the start gaits by the full search: a chunk may start where the period-1 gait is
# unstable, which walking from the guesses (search="walk") does not find
ORBIT_FIND_DEFAULTS = {**FIND_DEFAULTS, "search": "full"}


@dataclasses.dataclass(frozen=True, eq=False)
class OrbitSpec(AtlasSpec):
    """An orbit-diagram request: one axis (``names[0]``), walked in the order of ``values[0]``."""

    transient: int = 200
    keep: int = 100
    start: tuple | None = None  # a state or section point for each chunk's first value (None: the period-1 gait)
    kick: float = 1e-4
    distinct_tol: float = 1e-6

    def fingerprint(self) -> dict:
        fp = super().fingerprint()
        fp["kind"] = "orbit_diagram"
        fp["format"] = ORBIT_FORMAT
        fp["orbit"] = {"transient": self.transient, "keep": self.keep, "kick": self.kick,
                       "distinct_tol": self.distinct_tol,
                       "start": None if self.start is None else [float(v) for v in self.start]}
        return fp

    @property
    def name(self) -> str:
        return self.names[0]

    def value_point(self, v):
        return self.point({self.name: v})


def _count(name, value, lo, hi) -> int:
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or not lo <= value <= hi:
        raise InputError(f"{name}={value!r} must be an integer in [{lo}, {hi}]")
    return int(value)


def _real(name, value, lo) -> float:
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or not math.isfinite(value) or value < lo:
        raise InputError(f"{name}={value!r} must be a finite number >= {lo}")
    return float(value)


def _start(start):
    if start is None:
        return None
    state = getattr(start, "state", start)
    try:
        arr = np.asarray(state, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"start must be a state, a section point or a Gait; got {start!r}") from None
    if arr.ndim != 1 or arr.size == 0 or not np.all(np.isfinite(arr)):
        raise InputError(f"start must be a finite 1-D state or section point; got {np.array2string(arr)}")
    return tuple(float(v) for v in arr)


def make_orbit_spec(params, controller, name, values, *, transient, keep, start=None, chunk=None, kick=1e-4,
                    distinct_tol=1e-6, find_kw=None) -> OrbitSpec:
    """Validate an orbit-diagram request; InputError / ParameterError name the argument and value at fault."""
    if not dataclasses.is_dataclass(params) or isinstance(params, type):
        raise InputError(f"params must be a parameter dataclass instance; got {params!r}")
    if not isinstance(name, str):
        raise InputError(f"name must be the name of one parameter or controller field; got {name!r}")
    owner = _owner(name, params, controller)
    vals = axis_values(name, values)
    transient = _count("transient", transient, 0, MAX_TRANSIENT)
    keep = _count("keep", keep, 1, MAX_KEEP)
    n = DEFAULT_CHUNK if chunk is None else _count("chunk", chunk, 1, 10**9)
    given = dict(find_kw or {})
    opts = {**_find_options(given), **{k: v for k, v in ORBIT_FIND_DEFAULTS.items() if k not in given}}
    spec = OrbitSpec(params, controller, (name,), (vals,), (owner,), (min(n, vals.size),), opts, transient, keep,
                     _start(start), _real("kick", kick, 0.0), _real("distinct_tol", distinct_tol, 0.0))
    _probe(spec)
    return spec
