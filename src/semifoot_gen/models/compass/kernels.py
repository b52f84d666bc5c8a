"""The compass model's generated kernels (generated/compass.py), loaded after the manifest check."""

from semifoot_gen._kernels import load

K = load("compass")
