"""Physical parameters of the walkers, validated once at construction."""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from semifoot_gen.errors import ParameterError


def checked_new(cls, *args, **kwargs):
    """``__new__`` of the parameter dataclasses: unknown or doubled names raise ParameterError.

    The dataclass ``__init__`` would raise a bare TypeError; this runs first
    and names the unknown fields and the known ones.  Works for
    ``dataclasses.replace`` and pickling (which call ``cls(**kw)`` / ``cls.__new__(cls)``).
    """
    known = [f.name for f in dataclasses.fields(cls) if f.init]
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


def validate(params, physical_problems) -> None:
    """Coerce every field of a frozen parameter dataclass to float, then check it.

    Collects every problem into one ParameterError: fields that are not real
    numbers (bools, strings, arrays, complex) or not finite, and the physical
    ranges.  ``physical_problems`` is either a tuple of rules
    ``(fields, ok(p) -> bool, message template)``, each checked when all its
    fields are finite numbers (so ``l2=-1, m2=nan`` reports both), or a
    callable ``f(params) -> list[str]`` called only when every field is valid.
    """
    problems, bad = [], set()
    for f in dataclasses.fields(params):
        v = getattr(params, f.name)
        fv = _as_float(v)
        if fv is None:
            problems.append(f"{f.name}={v!r} is not a number")
        elif not math.isfinite(fv):
            problems.append(f"{f.name}={v!r} is not finite")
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
    if isinstance(v, (bool, np.bool_, str, bytes)) or np.ndim(v) != 0:
        return None
    try:
        return float(v) if not isinstance(v, (complex, np.complexfloating)) else None
    except (TypeError, ValueError):
        return None


def rule_problems(params, rules, bad=frozenset()) -> list[str]:
    """Messages of the rules whose fields are all valid and whose check fails."""
    values = {f.name: getattr(params, f.name) for f in dataclasses.fields(params)}
    return [msg.format(**values) for fields, ok, msg in rules if bad.isdisjoint(fields) and not ok(params)]



@dataclasses.dataclass(frozen=True)
class CompassParams:
    """Compass-like biped with semicircular feet (Fig. 1), defaults from Table I.

    Field   default  unit     valid range           meaning
    m_H     10.0     kg       > 0                   hip point mass
    m       5.0      kg       >= 0                  point mass of each leg (0 with R = l:
                                                    McGeer's synthetic wheel)
    l       1.0      m        > 0                   leg length (lower end to hip)
    a       0.5      m        0 < a < l             leg mass position from the leg's lower end
    R       0.0      m        0 <= R <= l           foot radius (0: point feet)
    g       9.81     m/s^2    > 0                   gravity
    gamma   0.0      rad      -pi/4 < gamma < pi/4  ground slope, downhill towards +X
    I       0.0      kg m^2   >= 0                  each leg's moment of inertia about its mass

    b = l - a is the leg mass position from the hip (Table I: a = b = 0.5 m).
    Construction raises one :class:`ParameterError` (a ``ValueError``) that
    lists every problem, unknown field names included.
    """

    __new__ = checked_new  # unknown names -> ParameterError (not a bare TypeError)

    m_H: float = 10.0
    m: float = 5.0
    l: float = 1.0
    a: float = 0.5
    R: float = 0.0
    g: float = 9.81
    gamma: float = 0.0
    I: float = 0.0

    def __post_init__(self):
        validate(self, COMPASS_RULES)

    @property
    def b(self) -> float:
        """Leg mass position from the hip, l - a [m]."""
        return self.l - self.a

    @property
    def M(self) -> float:
        """Total mass m_H + 2 m [kg]."""
        return self.m_H + 2.0 * self.m

    def replace(self, **changes) -> "CompassParams":
        """A copy with some fields changed (validated again)."""
        return dataclasses.replace(self, **changes)

    def vector(self) -> np.ndarray:
        """Kernel parameter vector [m_H, m, l, a, R, g, gamma, I]."""
        return np.array([self.m_H, self.m, self.l, self.a, self.R, self.g, self.gamma, self.I])

    def as_dict(self) -> dict:
        return dataclasses.asdict(self)


COMPASS_RULES = (
    (("m_H",), lambda p: p.m_H > 0, "m_H={m_H} must be > 0 kg"),
    (("m",), lambda p: p.m >= 0, "m={m} must be >= 0 kg"),
    (("l",), lambda p: p.l > 0, "l={l} must be > 0 m"),
    (("a", "l"), lambda p: 0 < p.a < p.l, "a={a} must lie in (0, l={l}) m"),
    (("R", "l"), lambda p: 0 <= p.R <= p.l, "R={R} must lie in [0, l={l}] m"),
    (("g",), lambda p: p.g > 0, "g={g} must be > 0 m/s^2"),
    (("gamma",), lambda p: -math.pi / 4 < p.gamma < math.pi / 4, "gamma={gamma} must lie in (-pi/4, pi/4) rad"),
    (("I",), lambda p: p.I >= 0, "I={I} must be >= 0 kg m^2"),
)
