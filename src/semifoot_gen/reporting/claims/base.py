"""Claim records, verdicts and the shared inputs of the checks."""

from __future__ import annotations

import math

import numpy as np

from semifoot_gen import _checks
from semifoot_gen.errors import InputError
from semifoot_gen import CompassParams

VERDICTS = ("holds", "qualified", "fails", "unavailable", "error")

# Tolerances (relative to the scale named beside each): these are round-off
# bounds for double precision, never tuned to make a verdict come out.
RTOL_EXACT = 1e-10  # closed forms against numeric N
RTOL_ZERO = 1e-12  # "exactly zero", relative to the largest sigma1 / kinetic energy involved
RTOL_MONO = 1e-12  # an increase of sigma1 smaller than this x sigma1 counts as round-off


def claim(id, statement, verdict, check, evidence, inputs) -> dict:
    if verdict not in VERDICTS:
        raise ValueError(f"verdict {verdict!r} not in {VERDICTS}")
    return {"id": id, "statement": statement, "verdict": verdict, "check": check, "evidence": evidence, "inputs": inputs}


def default_R(params, n=201):
    return np.linspace(0.0, params.l, n)


def default_alpha(n=121, hi=0.6):
    return np.linspace(0.0, hi, n)


def grid(values, name: str, lo=0.0, hi=math.inf, hi_open=False) -> np.ndarray:
    """A claim's input grid as a non-empty 1-D float array in [lo, hi] (InputError for bools, strings, NaN, ...).

    alpha [rad] uses grid(alpha, "alpha", 0, pi/2, hi_open=True); R [m] the default [0, inf].
    """
    arr = np.asarray(_checks.angles(values, name, lo, hi, hi_open=hi_open), float)
    if arr.ndim != 1 or arr.size == 0:
        raise InputError(f"{name} must be a non-empty 1-D array; got shape {arr.shape}")
    return arr


def alpha_grid(alpha) -> np.ndarray:
    """Half inter-leg angles [rad], each in [0, pi/2)."""
    return grid(alpha, "alpha", 0.0, 0.5 * math.pi, hi_open=True)


def parameter_family(n=6, seed=20240607):
    """Table I plus n - 1 deterministic random parameter sets (a != b on purpose)."""
    rng = np.random.default_rng(seed)
    out = [CompassParams()]
    for _ in range(n - 1):
        l = float(rng.uniform(0.6, 1.4))
        out.append(CompassParams(m_H=float(rng.uniform(2, 20)), m=float(rng.uniform(0.5, 10)), l=l,
                                 a=float(rng.uniform(0.15, 0.85)) * l))
    return out


def _grid(R, alpha):
    return {"R": {"min": float(R[0]), "max": float(R[-1]), "n": int(R.size)},
            "alpha": {"min": float(alpha[0]), "max": float(alpha[-1]), "n": int(alpha.size)}}


