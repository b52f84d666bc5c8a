"""The compass-like biped with semicircular feet (Fig. 1, Table I): parameters, compiled model, two-link heel-strike."""

from semifoot_gen.models.compass.model import MODEL
from semifoot_gen.models.compass.params import CompassParams

__all__ = ["MODEL", "CompassParams"]
