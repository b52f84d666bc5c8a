"""Which generated kernels serve which parameter class."""

from __future__ import annotations

from dataclasses import dataclass
from types import ModuleType

from semifoot_gen import _kernels
from semifoot_gen.params import CompassParams


@dataclass(frozen=True)
class Model:
    name: str
    kernels: ModuleType
    ndof: int
    npoints: int


COMPASS = Model("compass", _kernels.compass, ndof=2, npoints=5)
_MODELS = {CompassParams: COMPASS}


def model_of(params) -> Model:
    try:
        return _MODELS[type(params)]
    except KeyError:
        names = ", ".join(c.__name__ for c in _MODELS)
        raise TypeError(f"expected parameters of a known model ({names}); got {type(params).__name__}") from None
