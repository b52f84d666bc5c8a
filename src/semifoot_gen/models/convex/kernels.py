"""The convex model's generated kernels (generated/convex.py), loaded after the manifest check."""

from semifoot_gen._kernels import load

K = load("convex")
