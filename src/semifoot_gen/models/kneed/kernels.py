"""The kneed model's generated kernels (generated/kneed.py), loaded after the manifest check."""

from semifoot_gen._kernels import load

K = load("kneed")
