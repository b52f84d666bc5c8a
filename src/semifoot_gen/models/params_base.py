"""The base of every model's parameter class: validation, replace, vector, as_dict and units, written once.

A model's parameters are a frozen dataclass deriving from :class:`Params`::

    @dataclasses.dataclass(frozen=True)
    class WheelParams(Params):
        UNITS: ClassVar[dict] = {"l": "m", "gamma": "rad"}
        RULES: ClassVar[tuple] = ((("l",), lambda p: p.l > 0, "l={l} must be > 0 m"),)
        l: float = 1.0
        gamma: float = 0.05

Construction collects every problem (unknown or doubled field names, values
that are not finite real numbers, the physical rules) into one
:class:`ParameterError` (a ``ValueError``), as
``sympy.physics.mechanics``' coordinate validation does.  ``RULES`` are
``(fields, ok(p) -> bool, message template)``, each checked when all its
fields are valid numbers (so ``l=-1, m=nan`` reports both); a class whose
rules depend on each other overrides :meth:`Params.problems` instead, which
runs once every field is valid.  ``INTEGER_FIELDS`` names fields that must
be whole numbers (stored as float, like every field: the kernels read a
float vector).
"""

from __future__ import annotations

import dataclasses
import functools
import math
from typing import ClassVar

import numpy as np

from semifoot_gen.errors import ParameterError


def checked_new(cls, *args, **kwargs):
    """``__new__`` of the parameter dataclasses: unknown or doubled names raise ParameterError.

    The dataclass ``__init__`` would raise a bare TypeError; this runs first
    and names the unknown fields and the known ones.  Works for
    ``dataclasses.replace`` and pickling (which call ``cls(**kw)`` / ``cls.__new__(cls)``).
    """
    known = _init_names(cls)
    problems = []
    if len(args) > len(known):
        problems.append(f"{len(args)} positional values given, at most {len(known)} ({', '.join(known)})")
    unknown = [k for k in kwargs if k not in known]
    if unknown:
        problems.append(f"unknown field{'s' if len(unknown) > 1 else ''} {', '.join(unknown)} (known: {', '.join(known)})")
    twice = [k for k in known[: len(args)] if k in kwargs]
    if twice:
        problems.append(f"{', '.join(twice)} given both by position and by name")
    if problems:
        raise ParameterError(f"invalid {cls.__name__}: " + "; ".join(problems), problems)
    return object.__new__(cls)


@functools.cache
def _init_names(cls) -> tuple:
    return tuple(f.name for f in dataclasses.fields(cls) if f.init)


def validate(params, physical_problems, integer_fields=()) -> None:
    """Coerce every field of a frozen dataclass to float, then check it (one ParameterError listing every problem).

    ``physical_problems`` is either a tuple of rules ``(fields, ok(p) -> bool,
    message template)``, each checked when all its fields are finite numbers,
    or a callable ``f(params) -> list[str]`` called only when every field is valid.
    """
    problems, bad = [], set()
    for f in dataclasses.fields(params):
        v = getattr(params, f.name)
        fv = _as_float(v)
        if fv is None:
            problems.append(f"{f.name}={v!r} is not a number")
        elif not math.isfinite(fv):
            problems.append(f"{f.name}={v!r} is not finite")
        elif f.name in integer_fields and fv != round(fv):
            problems.append(f"{f.name}={v!r} must be a whole number")
        else:
            object.__setattr__(params, f.name, fv)
            continue
        bad.add(f.name)
    if callable(physical_problems):
        if not problems:
            problems = physical_problems(params)
    else:
        problems += rule_problems(params, physical_problems, bad)
    if problems:
        raise ParameterError(f"invalid {type(params).__name__}: " + "; ".join(problems), problems)


def _as_float(v):
    """``float(v)`` for a real number (int, float, numpy real scalar); None otherwise."""
    if type(v) is float:  # the common case, first: sweeps rebuild parameter sets at every point
        return v
    if isinstance(v, (bool, np.bool_, str, bytes)) or np.ndim(v) != 0:
        return None
    try:
        return float(v) if not isinstance(v, (complex, np.complexfloating)) else None
    except (TypeError, ValueError):
        return None


def rule_problems(params, rules, bad=frozenset()) -> list[str]:
    """Messages of the rules whose fields are all valid and whose check fails."""
    failed = [msg for fields, ok, msg in rules if bad.isdisjoint(fields) and not ok(params)]
    if not failed:
        return []
    values = {f.name: getattr(params, f.name) for f in dataclasses.fields(params)}
    return [msg.format(**values) for msg in failed]


class Params:
    """Base of the parameter dataclasses (see the module docstring)."""

    UNITS: ClassVar[dict] = {}
    RULES: ClassVar[tuple] = ()
    INTEGER_FIELDS: ClassVar[tuple] = ()

    __new__ = checked_new  # unknown names -> ParameterError (not a bare TypeError)

    def __post_init__(self):
        rules = self.RULES if type(self).problems is Params.problems else type(self).problems
        validate(self, rules, self.INTEGER_FIELDS)

    def problems(self) -> list[str]:
        """Physical problems of a set whose fields are all finite numbers (default: the RULES)."""
        return rule_problems(self, self.RULES)

    def replace(self, **changes):
        """A copy with some fields changed (validated again)."""
        return dataclasses.replace(self, **changes)

    def vector(self) -> np.ndarray:
        """The kernel parameter vector, in the generated layout of the model (its kernels' PARAM_FIELDS)."""
        from semifoot_gen.models.registry import model_of

        return model_of(self).vector(self)

    def as_dict(self) -> dict:
        """{field: value}."""
        return dataclasses.asdict(self)

    @classmethod
    def units(cls) -> dict:
        """{field: unit} of every field ("" for a dimensionless one)."""
        return {f.name: cls.UNITS.get(f.name, "") for f in dataclasses.fields(cls)}
