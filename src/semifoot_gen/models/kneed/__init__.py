"""The kneed biped with semicircular feet (Sec. II-C, Fig. 2): parameters, compiled model, knee-strike."""

from semifoot_gen.models.kneed.model import MODEL
from semifoot_gen.models.kneed.params import KneedParams

__all__ = ["MODEL", "KneedParams"]
