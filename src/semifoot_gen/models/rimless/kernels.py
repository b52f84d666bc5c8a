"""The rimless wheel's generated kernels (generated/rimless.py), loaded after the manifest check."""

from semifoot_gen._kernels import load

K = load("rimless")
