"""Setting one named parameter of a (params, controller) pair: the axes of continuation, maps and sensitivities."""

from __future__ import annotations

import dataclasses

from semifoot_gen.errors import InputError, InputTypeError


def set_parameter(params, controller, name, value):
    """(params, controller) with the field ``name`` of either (e.g. 'R', 'gamma', 'm_H', 'phi') set to value."""
    if not isinstance(name, str):
        raise InputTypeError(f"the continuation parameter must be a field name (str); got {name!r}")
    if name in params.as_dict():
        return params.replace(**{name: float(value)}), controller
    fields = [f.name for f in dataclasses.fields(controller)]
    if name in fields:
        return params, dataclasses.replace(controller, **{name: float(value)})
    raise InputError(f"unknown continuation parameter {name!r}: use one of {sorted(params.as_dict()) + fields} "
                     f"({type(params).__name__} and {controller.describe()})")
