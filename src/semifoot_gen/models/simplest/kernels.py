"""The simplest walker's generated kernels (generated/simplest.py), loaded after the manifest check."""

from semifoot_gen._kernels import load

K = load("simplest")
