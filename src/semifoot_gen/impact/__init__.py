"""Impacts of every registered model: heel-strike (Sec. III), knee-strike, N(alpha) and its singular values (Sec. IV).

Each function looks the parameters' model up in the registry and calls that
model's implementation (a capability); a model without it raises
CapabilityError naming both.  The two-link numerics are in
:mod:`semifoot_gen.models.compass.impact`, the knee-strike in
:mod:`semifoot_gen.models.kneed.knee_strike`.
"""

from __future__ import annotations

from semifoot_gen import _checks
from semifoot_gen.impact.algebra import HeelStrike
from semifoot_gen.models.registry import model_of

SWEEP_BYTES_PER_POINT = 32  # sigma1, sigma2 and, in blocks, one copy of each [bytes]


def heel_strike(params, theta, dtheta) -> HeelStrike:
    """Inelastic heel-strike (eqs. 10-15) at pre-impact angles theta [rad] and rates dtheta [rad/s]; legs swapped."""
    return model_of(params).capability("heel_strike")(params, theta, dtheta)


def knee_strike(params, theta, dtheta):
    """Inelastic knee-strike at theta with the knee extended (models with a knee)."""
    return model_of(params).capability("knee_strike")(params, theta, dtheta)


def impact_matrix(params, alpha):
    """N(alpha) of eq. (20) [kg m^2]: Delta E_hs = -1/2 dtheta^T N dtheta (eq. 21); alpha [rad], float or array."""
    return model_of(params).capability("impact_matrix")(params, alpha)


def impact_singular_values(params, alpha):
    """(sigma1, sigma2) of N(alpha), eq. (29) [kg m^2]; floats for a float alpha, arrays otherwise."""
    return model_of(params).capability("impact_singular_values")(params, alpha)


def sv_sweep(params, R, alpha, *, progress: bool = False):
    """sigma1, sigma2 of N on the grid R [m] x alpha [rad] (Fig. 6), shape (len(R), len(alpha)), parallel over the cores.

    ``progress=True``: computed in blocks of R rows under a tqdm bar (shown only
    when stderr is a terminal); the numbers are the same.
    """
    run = model_of(params).capability("sv_sweep")
    # before any conversion: a 10^7 x 10^7 grid is refused here, with the estimate, not by numpy's MemoryError
    _checks.check_grid_memory(_checks.grid_points(R, alpha), SWEEP_BYTES_PER_POINT, "sv_sweep: the R x alpha grid")
    if not progress:
        return run(params, R, alpha)
    return _sv_sweep_blocks(run, params, R, alpha)


def _sv_sweep_blocks(run, params, R, alpha, block_points: int = 200_000):
    import numpy as np
    from tqdm import tqdm

    Rs, al = np.asarray(R), np.asarray(alpha)
    if Rs.ndim != 1 or al.ndim != 1 or Rs.size == 0:
        return run(params, R, alpha)  # the model's own checks and message
    rows = max(1, block_points // max(al.size, 1))
    parts = []
    try:
        with tqdm(total=Rs.size, desc="sv sweep", unit="R", disable=None, leave=False) as bar:
            for i in range(0, Rs.size, rows):
                parts.append(run(params, Rs[i : i + rows], alpha))
                bar.update(len(parts[-1][0]))
    except (ValueError, FloatingPointError):
        return run(params, R, alpha)  # raises again, naming the index in the whole grid
    return np.concatenate([p[0] for p in parts]), np.concatenate([p[1] for p in parts])


def closed_form_R_eq_l(params, alpha):
    """Derived N_{R=l}(alpha) of eqs. (33)-(36) [kg m^2] (evaluated with R = l)."""
    return model_of(params).capability("closed_form_R_eq_l")(params, alpha)


def closed_form_alpha0(params) -> float:
    """Derived N_{alpha=0} of eqs. (39)-(40) [kg m^2]."""
    return model_of(params).capability("closed_form_alpha0")(params)


__all__ = ["HeelStrike", "closed_form_R_eq_l", "closed_form_alpha0", "heel_strike", "impact_matrix",
           "impact_singular_values", "knee_strike", "sv_sweep"]
