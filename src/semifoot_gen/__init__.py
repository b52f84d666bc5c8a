"""semifoot_gen: bipeds with semicircular feet (Asano & Luo), from SymPy to numba.

    from semifoot_gen import CompassParams, impact_singular_values
    p = CompassParams(R=0.3)
    impact_singular_values(p, 0.2)
"""

from semifoot_gen.dynamics import bias, com_x, com_x_dot, energy, gravity, mass_matrix, points
from semifoot_gen.errors import InputError, KernelManifestError, ParameterError
from semifoot_gen.impact import HeelStrike, heel_strike, impact_matrix, impact_singular_values, sv_sweep
from semifoot_gen.params import CompassParams
from semifoot_gen.kneed_params import KneedParams
from semifoot_gen.kneed import KneeStrike, knee_strike
from semifoot_gen.controllers import UVPDW, Passive
from semifoot_gen.walking import Impacts, Trajectory, WalkingError, simulate
from semifoot_gen.gait import Gait, find_gait, floquet_multipliers
from semifoot_gen.gaitmap import GaitFamily, GaitMap, continuation, gait_map

__version__ = "0.1.0"

__all__ = [
    "CompassParams",
    "Gait",
    "GaitFamily",
    "GaitMap",
    "Impacts",
    "Passive",
    "Trajectory",
    "UVPDW",
    "WalkingError",
    "continuation",
    "find_gait",
    "floquet_multipliers",
    "gait_map",
    "simulate",
    "HeelStrike",
    "InputError",
    "KneeStrike",
    "KneedParams",
    "KernelManifestError",
    "ParameterError",
    "bias",
    "com_x",
    "com_x_dot",
    "energy",
    "gravity",
    "heel_strike",
    "impact_matrix",
    "impact_singular_values",
    "knee_strike",
    "mass_matrix",
    "points",
    "sv_sweep",
]
