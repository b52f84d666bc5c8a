"""The compass biped with general convex feet: parameters, compiled model, impact and contact numerics. The registry loads model.py (MODEL)."""
