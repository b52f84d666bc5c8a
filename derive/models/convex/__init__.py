"""Compass biped with general convex feet: script.py is the model script (mechanics.py derives, kernels.py and jac.py emit)."""
