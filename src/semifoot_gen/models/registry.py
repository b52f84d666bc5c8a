"""The one list of models: built-in model packages and models other packages declare.

A model is a package ``semifoot_gen.models.NAME`` whose ``model`` module
holds ``MODEL`` (a :class:`~semifoot_gen.models.base.HybridModel`); the
registry imports every such package's model module on first use, so a new
built-in model is one new package here (plus its derive script).  Other installed packages add models
under the entry-point group ``semifoot_gen.models`` (as xarray finds its I/O
backends): each entry point loads to a HybridModel, or to a module holding
``MODEL``::

    [project.entry-points."semifoot_gen.models"]
    wheel = "my_lab.wheel:MODEL"

A plug-in that fails to load is reported by name (a warning, and in
:func:`broken`) without hiding the others.  Everything that lists or names
models (CLI choices and help, the atlas, warm-up, the top-level exports)
asks this module.
"""

from __future__ import annotations

import importlib
import pkgutil
import sys
import threading
import warnings
from importlib.metadata import entry_points
from pathlib import Path

from semifoot_gen.errors import InputTypeError, ParameterError

GROUP = "semifoot_gen.models"
_BY_CLASS: dict = {}
_BY_NAME: dict = {}
_BROKEN: dict = {}
_PENDING: list = []  # plug-in entry points not loaded yet
_LOADED = False
_LOCK = threading.RLock()


def register(model) -> None:
    """Add a model (a HybridModel); a second model of the same name or parameter class is an error."""
    with _LOCK:
        other = _BY_NAME.get(model.name)
        if other is not None and other is not model:
            raise ParameterError(f"two models are named {model.name!r} ({other.params_class.__module__}, "
                                 f"{model.params_class.__module__})")
        _BY_CLASS[model.params_class] = model
        _BY_NAME[model.name] = model


def _model_from(obj, where: str):
    from semifoot_gen.models.base import HybridModel

    obj = getattr(obj, "MODEL", obj)
    if not isinstance(obj, HybridModel):
        raise TypeError(f"{where} gives {type(obj).__name__}, not a HybridModel (or a module with MODEL)")
    return obj


def builtin_names() -> list[str]:
    """The model packages under semifoot_gen/models/, sorted."""
    here = Path(__file__).parent
    return sorted(i.name for i in pkgutil.iter_modules([str(here)]) if i.ispkg and not i.name.startswith("_"))


def _load() -> None:
    global _LOADED
    if _LOADED:
        return
    with _LOCK:
        if _LOADED:
            return
        for name in builtin_names():
            where = f"{__package__}.{name}.model"
            register(_model_from(importlib.import_module(where), where))
        # a plug-in may look the built-in models up while it loads (it builds on them): they are complete now
        _LOADED = True
        _PENDING.extend(sorted(entry_points(group=GROUP), key=lambda e: e.name))
        _load_plugins()


def _initialising(ep) -> bool:
    """True while the module an entry point names is itself being imported (it imported us first)."""
    mod = sys.modules.get(ep.value.partition(":")[0].strip())
    return mod is not None and getattr(getattr(mod, "__spec__", None), "_initializing", False)


def _load_plugins() -> None:
    """Load the pending plug-ins; one whose module is still importing (and so led here) is tried again later."""
    with _LOCK:
        todo, _PENDING[:] = list(_PENDING), []
        for ep in todo:
            if _initialising(ep):
                _PENDING.append(ep)
                continue
            try:
                model = _model_from(ep.load(), f"entry point {ep.name} = {ep.value}")
                if model.name in _BY_NAME and _BY_NAME[model.name] is not model:
                    raise ParameterError(f"its model name {model.name!r} is taken by a registered model")
                register(model)
            except Exception as exc:  # a broken plug-in must not hide the other models
                _BROKEN[ep.name] = f"{type(exc).__name__}: {exc}"
                warnings.warn(f"semifoot_gen: the model plug-in {ep.name!r} ({ep.value}) failed to load: {exc}",
                              RuntimeWarning, stacklevel=3)


def model_of(params):
    """The registered model of a parameter object (InputTypeError for anything else)."""
    _load()
    if _PENDING and type(params) not in _BY_CLASS:
        _load_plugins()
    try:
        return _BY_CLASS[type(params)]
    except KeyError:
        names = ", ".join(sorted(c.__name__ for c in _BY_CLASS))
        raise InputTypeError(f"expected the parameters of a registered model ({names}); got {type(params).__name__}") from None


def model_named(name: str):
    """The registered model called ``name`` (ParameterError naming the registered ones)."""
    _load()
    if _PENDING and name not in _BY_NAME:
        _load_plugins()
    try:
        return _BY_NAME[name]
    except (KeyError, TypeError):
        raise ParameterError(f"unknown model {name!r} (registered: {', '.join(sorted(_BY_NAME))})") from None


def models() -> tuple:
    """Every registered model, sorted by name."""
    _load()
    if _PENDING:
        _load_plugins()
    return tuple(_BY_NAME[n] for n in sorted(_BY_NAME))


def names() -> tuple:
    """The registered model names, sorted."""
    return tuple(m.name for m in models())


def with_capability(name: str) -> tuple:
    """Names of the registered models that have the capability ``name`` (e.g. "sv_sweep", "foot_shape")."""
    return tuple(m.name for m in models() if name in m.capabilities)


def default_name() -> str:
    """The model used when none is named: the one registered with ``default=True`` (else the first by name)."""
    ms = models()
    return next((m.name for m in ms if m.default), ms[0].name)


def describe() -> str:
    """'name (description), ...' of every registered model, for help texts."""
    return "; ".join(f"{m.name} ({m.description})" for m in models())


def broken() -> dict:
    """{entry-point name: why it failed} of the plug-ins that did not load."""
    _load()
    return dict(_BROKEN)


def exports() -> dict:
    """{public name: object} every model adds to the top-level package: its parameter class and its ``exports``."""
    out = {}
    for m in models():
        out[m.params_class.__name__] = m.params_class
        out.update(m.exports)
    return out
