"""The compass biped with general convex feet: parameters, compiled model, impact and contact numerics."""

from semifoot_gen.models.convex.model import MODEL
from semifoot_gen.models.convex.params import ConvexFootParams

__all__ = ["MODEL", "ConvexFootParams"]
