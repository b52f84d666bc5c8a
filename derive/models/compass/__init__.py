"""Compass-like biped with semicircular feet (Fig. 1): mechanics.py derives, script.py emits generated/compass.py.

The package namespace is mechanics' (other model scripts build on it: the simplest walker is its m/M -> 0 limit).
"""

from derive.models.compass.mechanics import *  # noqa: F401,F403
from derive.models.compass.mechanics import _embedding, _in_cos_alpha  # noqa: F401
