"""Which generated kernels serve which parameter class."""

from __future__ import annotations

from dataclasses import dataclass
from types import ModuleType
from typing import Callable, Optional

from semifoot_gen import _kernels
from semifoot_gen.kneed_params import KneedParams
from semifoot_gen.params import CompassParams


@dataclass(frozen=True)
class Model:
    name: str
    kernels: ModuleType
    ndof: int
    npoints: int
    heel_strike: Optional[Callable] = None  # for models other than compass: (params, theta, dtheta) -> HeelStrike


def _kneed_heel_strike(params, theta, dtheta):
    from semifoot_gen.kneed import heel_strike  # late: semifoot_gen.kneed imports impact, which imports this module

    return heel_strike(params, theta, dtheta)


COMPASS = Model("compass", _kernels.compass, ndof=2, npoints=5)
KNEED = Model("kneed", _kernels.kneed, ndof=3, npoints=8, heel_strike=_kneed_heel_strike)
_MODELS = {CompassParams: COMPASS, KneedParams: KNEED}


def model_of(params) -> Model:
    try:
        return _MODELS[type(params)]
    except KeyError:
        names = ", ".join(c.__name__ for c in _MODELS)
        raise TypeError(f"expected parameters of a known model ({names}); got {type(params).__name__}") from None
