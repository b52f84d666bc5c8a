"""semifoot_gen: bipeds with semicircular feet (Asano & Luo), from SymPy to numba.

    from semifoot_gen import CompassParams, impact_singular_values
    p = CompassParams(R=0.3)
    impact_singular_values(p, 0.2)

Names are imported on first use (PEP 562), so ``import semifoot_gen`` and the
``semifoot derive`` command work even while generated/ is stale; the first
use of a kernel-backed name then raises KernelManifestError with the fix.
"""

from importlib import import_module
from importlib.util import find_spec

__version__ = "0.1.0"

_EXPORTS = {
    "semifoot_gen.errors": ["CapabilityError", "InputError", "InputTypeError", "KernelManifestError", "ParameterError",
                            "WalkingError"],
    "semifoot_gen.analysis.shape": ["shape_sweep"],
    "semifoot_gen.analysis.optimise": ["FootOptimum", "optimise_foot"],
    "semifoot_gen.models.registry": ["model_of", "model_named", "models"],
    "semifoot_gen.models.params_base": ["Params"],
    "semifoot_gen.analysis.dynamics": [
        "acceleration", "bias", "com_x", "com_x_dot", "contact_force", "energy", "gravity", "mass_matrix", "points",
    ],
    "semifoot_gen.impact": ["HeelStrike", "heel_strike", "impact_matrix", "impact_singular_values",
                            "knee_strike", "sv_sweep"],
    "semifoot_gen.controllers": ["UVPDW", "Passive"],
    "semifoot_gen.analysis.simulate": ["Events", "Impacts", "Trajectory", "simulate"],
    "semifoot_gen.analysis.contact": ["ContactCheck", "contact_check", "contact_forces"],
    "semifoot_gen.analysis.gait": ["Gait", "find_gait", "floquet_multipliers", "gait_sensitivities"],
    "semifoot_gen.analysis.sensitivity": ["Sensitivities"],
    "semifoot_gen.analysis.continuation": ["GaitFamily", "continuation"],
    "semifoot_gen.analysis.arclength": ["Branch", "arclength"],
    "semifoot_gen.analysis.bifurcation": ["bifurcations"],
    "semifoot_gen.analysis.bifurcation_branch": ["BifurcationBranch", "Event"],
    "semifoot_gen.analysis.cascade": ["Cascade", "FEIGENBAUM", "cascade", "switch_at_flip"],
    "semifoot_gen.analysis.gaitmap": ["GaitMap", "gait_map"],
    "semifoot_gen.analysis.speed": ["SpeedDecomposition", "speed_decomposition"],
    "semifoot_gen.analysis.terrain": ["Terrain", "height_terrain", "slope_terrain"],
    "semifoot_gen.analysis.mfpt": ["MFPTResult", "MonteCarloMFPT", "mfpt", "mfpt_monte_carlo"],
    "semifoot_gen.analysis.gsn": ["GSN", "gait_sensitivity_norm"],
    "semifoot_gen.reporting.animation": ["Animation", "animate"],
    "semifoot_gen.analysis.basin": ["Basin", "basin"],
    "semifoot_gen.atlases": ["ATLAS_FIND_DEFAULTS", "atlas", "atlas_plot", "open_atlas", "warm_cluster"],
    "semifoot_gen.atlases.orbit": ["open_orbit", "orbit_diagram"],
    "semifoot_gen.atlases.orbit_plot": ["orbit_plot"],
    "semifoot_gen.analysis.lyapunov": ["lyapunov_spectrum"],
}
_WHERE = {name: mod for mod, names in _EXPORTS.items() for name in names}


def _model_exports() -> dict:
    """What the registered models add: each parameter class and the model's own exports (models/registry.py)."""
    return import_module("semifoot_gen.models.registry").exports()


def __getattr__(name):
    if name == "__all__":  # computed on demand: it loads every model
        return sorted(set(_WHERE) | set(_model_exports()))
    if name in _WHERE:
        value = getattr(import_module(_WHERE[name]), name)
    elif not name.startswith("_") and find_spec(f"{__name__}.{name}") is None and name in (models := _model_exports()):
        value = models[name]
    else:
        raise AttributeError(f"module 'semifoot_gen' has no attribute {name!r}")
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(_WHERE) | set(_model_exports()))
