"""The walking models: one module per model (compiled functions + description) and the registry."""

from semifoot_gen.models.registry import model_named, model_of, models, register

__all__ = ["model_named", "model_of", "models", "register"]
