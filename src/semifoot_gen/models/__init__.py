"""The walking models: one package per model (models/NAME/), the description they share, the registry."""

from semifoot_gen.models.registry import model_named, model_of, models, names, register

__all__ = ["model_named", "model_of", "models", "names", "register"]
