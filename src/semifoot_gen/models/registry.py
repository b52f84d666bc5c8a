"""The one place that maps a parameter object to its model.

Every module of this package except base and registry describes one model and
ends with ``register(MODEL)``; the registry imports them on first use, so a
new model is one new file here (plus its derive script and parameter class).
"""

from __future__ import annotations

import importlib
import pkgutil
from pathlib import Path

from semifoot_gen.errors import ParameterError

_BY_CLASS: dict = {}
_BY_NAME: dict = {}
_LOADED = False
_NOT_MODELS = {"base", "registry"}


def register(model) -> None:
    _BY_CLASS[model.params_class] = model
    _BY_NAME[model.name] = model


def _load() -> None:
    global _LOADED
    if _LOADED:
        return
    for info in sorted(pkgutil.iter_modules([str(Path(__file__).parent)]), key=lambda i: i.name):
        if info.name not in _NOT_MODELS and not info.name.startswith("_"):
            importlib.import_module(f"{__package__}.{info.name}")
    _LOADED = True


def model_of(params):
    """The registered model of a parameter object (TypeError for anything else)."""
    _load()
    try:
        return _BY_CLASS[type(params)]
    except KeyError:
        names = ", ".join(sorted(c.__name__ for c in _BY_CLASS))
        raise TypeError(f"expected the parameters of a registered model ({names}); got {type(params).__name__}") from None


def model_named(name: str):
    _load()
    try:
        return _BY_NAME[name]
    except KeyError:
        raise ParameterError(f"unknown model {name!r} (registered: {', '.join(sorted(_BY_NAME))})") from None


def models() -> tuple:
    """Every registered model, sorted by name."""
    _load()
    return tuple(_BY_NAME[n] for n in sorted(_BY_NAME))
