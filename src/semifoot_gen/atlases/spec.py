"""What an atlas is: its axes, grid, chunking, per-point parameters and fingerprint.

An axis is a field of the parameter dataclass (R, m_H, a, gamma, ...) or of
the controller dataclass (phi), given as a list of values or a
``(start, stop, num)`` range (inclusive, like ``numpy.linspace``).  The
first axis varies slowest; the last (fastest) one is the continuation axis
inside a chunk.  The fingerprint is everything that decides the numbers:
model, parameters, controller, axes, chunk shape and find_gait options.
"""

from __future__ import annotations

import dataclasses
import inspect
import json
import numbers

import numpy as np

from semifoot_gen import InputError, ParameterError, _checks, find_gait
from semifoot_gen.analysis.gaitmap import MAP_FIND_DEFAULTS

FORMAT = 1  # version of the store layout
MAX_AXES = 4
DEFAULT_CHUNK = 256  # points per chunk, whole lines along the fastest axis first
# gait_map's options (integration rtol 1e-10, Newton tol 1e-9, search="walk"): atlases trade the last
# digits for speed too, and their points are seeded along lines like the map's rows
FIND_DEFAULTS = dict(MAP_FIND_DEFAULTS)
RESERVED = ("component", "multiplier")
CHUNK_TASK_BYTES = 16_384  # one chunk's task, future and bookkeeping on the client [bytes]


@dataclasses.dataclass(frozen=True, eq=False)
class AtlasSpec:
    """A validated atlas request; ``values[k]`` are the coordinates of axis ``names[k]``."""

    params: object
    controller: object
    names: tuple
    values: tuple
    owners: tuple  # "params" or "controller", per axis
    chunk: tuple  # chunk shape (points per axis)
    find_kw: dict

    @property
    def shape(self) -> tuple:
        return tuple(v.size for v in self.values)

    @property
    def grid(self) -> tuple:
        """Number of chunks along each axis."""
        return tuple(-(-n // c) for n, c in zip(self.shape, self.chunk))

    @property
    def size(self) -> int:
        return int(np.prod(self.shape))

    def slices(self, index) -> tuple:
        """The region of chunk ``index`` (a tuple of chunk numbers) in the grid."""
        return tuple(slice(i * c, min((i + 1) * c, n)) for i, c, n in zip(index, self.chunk, self.shape))

    def chunks(self) -> list:
        return [tuple(int(i) for i in idx) for idx in np.ndindex(*self.grid)]

    def point(self, coords: dict):
        """(params, controller) at the axis values ``coords`` ({name: value}); ParameterError if invalid."""
        pk = {n: float(v) for n, v in coords.items() if self.owners[self.names.index(n)] == "params"}
        ck = {n: float(v) for n, v in coords.items() if self.owners[self.names.index(n)] == "controller"}
        p = dataclasses.replace(self.params, **pk) if pk else self.params
        c = dataclasses.replace(self.controller, **ck) if ck else self.controller
        return p, c

    def first_point(self):
        return self.point({n: v[0] for n, v in zip(self.names, self.values)})

    def fingerprint(self) -> dict:
        """Everything that decides the stored numbers, as plain JSON data (axis fields: null in params)."""
        prm = {f.name: (None if f.name in self.names else getattr(self.params, f.name))
               for f in dataclasses.fields(self.params)}
        ctl = {"type": type(self.controller).__name__}
        ctl.update({f.name: (None if f.name in self.names else _plain(getattr(self.controller, f.name)))
                    for f in dataclasses.fields(self.controller)})
        return {
            "format": FORMAT,
            "model": type(self.params).__name__,
            "params": prm,
            "controller": ctl,
            "axes": {n: [float(x) for x in v] for n, v in zip(self.names, self.values)},
            "chunk": list(self.chunk),
            "find": {k: _plain(v) for k, v in sorted(self.find_kw.items())},
        }


def _plain(v):
    """A JSON-able, exact stand-in for an option value."""
    if isinstance(v, (bool, str)) or v is None:
        return v
    if isinstance(v, numbers.Integral):
        return int(v)
    if isinstance(v, numbers.Real):
        return float(v)
    if dataclasses.is_dataclass(v) and not isinstance(v, type):
        return {"type": type(v).__name__, **{k: _plain(x) for k, x in dataclasses.asdict(v).items()}}
    return repr(v)


def canonical(fp: dict) -> str:
    return json.dumps(fp, sort_keys=True, separators=(",", ":"))


def differences(stored: dict, new: dict) -> list:
    """Human-readable differences between two fingerprints ('params.m_H: 10.0 in the store, 12.0 now')."""
    out = []
    for key in sorted(set(stored) | set(new)):
        a, b = stored.get(key), new.get(key)
        if isinstance(a, dict) and isinstance(b, dict):
            for sub in sorted(set(a) | set(b)):
                if a.get(sub) != b.get(sub):
                    out.append(f"{key}.{sub}: {_short(a.get(sub))} in the store, {_short(b.get(sub))} now")
        elif a != b:
            out.append(f"{key}: {_short(a)} in the store, {_short(b)} now")
    return out


def _short(v) -> str:
    if isinstance(v, list) and len(v) > 4:
        return f"{len(v)} values {v[0]!r}..{v[-1]!r}"
    if v is None:
        return "absent (or an axis)"
    text = repr(v)
    return text if len(text) <= 60 else text[:57] + "..."


# ------------------------------------------------------------------ validation
def axis_values(name: str, spec) -> np.ndarray:
    """The values of one axis from a list/array or a (start, stop, num) tuple; InputError if unusable."""
    if isinstance(spec, tuple) and len(spec) == 3 and isinstance(spec[2], numbers.Integral) \
            and not isinstance(spec[2], bool):
        start, stop, num = spec
        if num < 1:
            raise InputError(f"axis {name}: range {spec!r} needs num >= 1 points")
        _checks.check_grid_memory(num, 8, f"axis {name} {spec!r}")
        try:
            vals = np.linspace(float(start), float(stop), int(num))
        except (TypeError, ValueError):
            raise InputError(f"axis {name}: range {spec!r} must be (start, stop, num) numbers") from None
    else:
        if isinstance(spec, (str, bytes, dict, set)):
            raise InputError(f"axis {name}: give a list of numbers or a (start, stop, num) range, not {spec!r}")
        try:
            vals = np.asarray(spec, dtype=float)
        except (TypeError, ValueError):
            raise InputError(f"axis {name}: values must be numbers; got {spec!r}") from None
    if vals.ndim != 1:
        raise InputError(f"axis {name}: give a 1-D list of values or a (start, stop, num) range; got shape {vals.shape}")
    if vals.size == 0:
        raise InputError(f"axis {name}: no values (empty axis)")
    bad = np.flatnonzero(~np.isfinite(vals))
    if bad.size:
        raise InputError(f"axis {name}: value {vals[bad[0]]} at index {bad[0]} is not finite")
    if np.unique(vals).size != vals.size:
        raise InputError(f"axis {name}: repeated values")
    return vals


def _owner(name, params, controller) -> str:
    pf = [f.name for f in dataclasses.fields(params)]
    cf = [f.name for f in dataclasses.fields(controller)] if dataclasses.is_dataclass(controller) else []
    if name in pf and name in cf:
        raise InputError(f"axis {name!r} is a field of both {type(params).__name__} and {type(controller).__name__}")
    if name in pf:
        return "params"
    if name in cf:
        return "controller"
    ctl = f"{type(controller).__name__} fields: {', '.join(cf)}" if cf else f"{type(controller).__name__} has no fields"
    raise InputError(f"unknown axis {name!r}: use a {type(params).__name__} field ({', '.join(pf)}) or a "
                     f"controller field ({ctl})")


def chunk_shape(shape: tuple, chunk) -> tuple:
    """Chunk shape from a point budget (int: whole lines along the fastest axis first) or per-axis sizes."""
    if chunk is None:
        chunk = DEFAULT_CHUNK
    if isinstance(chunk, numbers.Integral) and not isinstance(chunk, bool):
        if chunk < 1:
            raise InputError(f"chunk={chunk} must be >= 1 points")
        out, budget = [], int(chunk)
        for n in reversed(shape):
            c = max(1, min(n, budget))
            out.append(c)
            budget = budget // n if c == n else 1
        return tuple(reversed(out))
    try:
        out = tuple(int(c) for c in chunk)
    except (TypeError, ValueError):
        raise InputError(f"chunk={chunk!r}: give a number of points or one size per axis") from None
    if len(out) != len(shape) or any(c < 1 or c > n for c, n in zip(out, shape)):
        raise InputError(f"chunk={chunk!r}: need {len(shape)} sizes, each between 1 and the axis length {shape}")
    return out


def _find_options(find_kw: dict) -> dict:
    known = [n for n, prm in inspect.signature(find_gait).parameters.items()
             if prm.kind in (prm.KEYWORD_ONLY, prm.POSITIONAL_OR_KEYWORD) and n not in ("params", "controller")]
    if "guess" in find_kw:
        raise InputError("atlas seeds each point itself (continuation along the fastest axis): do not pass guess=")
    unknown = sorted(set(find_kw) - set(known))
    if unknown:
        raise InputError(f"unknown find_gait option {', '.join(unknown)} (known: {', '.join(k for k in known if k != 'guess')})")
    return {**FIND_DEFAULTS, **find_kw}


def make_spec(params, controller, axes, chunk=None, find_kw=None) -> AtlasSpec:
    """Validate an atlas request; InputError / ParameterError name the axis and value at fault."""
    if not dataclasses.is_dataclass(params) or isinstance(params, type):
        raise InputError(f"params must be a parameter dataclass instance (CompassParams, KneedParams); got {params!r}")
    if not isinstance(axes, dict):
        raise InputError(f"axes must be a dict {{name: values or (start, stop, num)}}; got {type(axes).__name__}")
    if not 1 <= len(axes) <= MAX_AXES:
        raise InputError(f"an atlas has 1 to {MAX_AXES} axes; got {len(axes)} ({', '.join(map(str, axes)) or 'none'})")
    names = tuple(str(n) for n in axes)
    for n in names:
        if n in RESERVED:
            raise InputError(f"axis name {n!r} is reserved")
    owners = tuple(_owner(n, params, controller) for n in names)
    values = tuple(axis_values(n, axes[n]) for n in names)
    shape = tuple(v.size for v in values)
    # the run keeps one task per chunk and, at the end, reads the flags of every point (2 bytes)
    n_points = int(np.prod(shape, dtype=float))
    cpts = int(np.prod(chunk_shape(shape, chunk), dtype=float))
    _checks.check_grid_memory(n_points, 2 + CHUNK_TASK_BYTES / cpts, f"the atlas grid {' x '.join(map(str, shape))}")
    spec = AtlasSpec(params, controller, names, values, owners, chunk_shape(shape, chunk), _find_options(dict(find_kw or {})))
    _probe(spec)
    return spec


def _probe(spec: AtlasSpec) -> None:
    """Every single axis value must be valid on its own with the other axes at their first value."""
    base = {n: v[0] for n, v in zip(spec.names, spec.values)}
    for n, vals in zip(spec.names, spec.values):
        for v in vals:
            try:
                p, c = spec.point({**base, n: v})
                check = getattr(c, "check", None)
                if callable(check):
                    check(p)
            except ParameterError as exc:
                raise ParameterError(f"axis {n}={float(v)!r}: {' '.join(str(exc).split())}") from None
