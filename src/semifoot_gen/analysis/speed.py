"""Where the speed gain with R comes from: stance rolling or heel-strike (the paper's claim).

Four gait families over the foot radius R, each followed by continuation:

    full       R in stance and in the collision (the real walker)
    stance     R in stance, the collision of point feet (impact_params R = R_ref)
    collision  point-foot stance (R = R_ref), the collision with feet of radius R
    base       R = R_ref everywhere (one gait, the reference speed v0)

R_ref = 0 (point feet) by default.

The "stance" and "collision" walkers are hybrid models that split the two
effects: the stance dynamics (M, C, g, X_g and the UVPDW torque) use one
radius, the heel-strike map (eqs. 10-15) the other; the guard does not depend
on R (models/compass/model.py).  Any model whose heel-strike takes impact_params
(every registered one) can be split this way.  The speed gains v - v0 of the split walkers, as shares of
the full walker's gain, say how much of the gain each effect carries;
1 - share_stance - share_collision is the interaction.
"""

from __future__ import annotations

import dataclasses
import numpy as np

import math

from semifoot_gen import _checks
from semifoot_gen.analysis.gait import check_find_options, find_gait
from semifoot_gen.analysis.engine import check_axis
from semifoot_gen.analysis.gaitmap import foot_field
from semifoot_gen.errors import InputError


@dataclasses.dataclass(frozen=True)
class SpeedDecomposition:
    """The four gait families of speed_decomposition over the foot radius R [m] (module docstring).

    speed_* [m/s] (NaN where no gait), loss_* |Delta E_hs| per step [J], frac_* that loss over the pre-impact
    kinetic energy, stable_* (bool) for the full, stance-only and collision-only walkers over R; *_base the
    reference walker with R = R_ref [m] everywhere.
    """

    R: np.ndarray
    R_ref: float
    speed_full: np.ndarray  # [m/s], NaN where no gait
    speed_stance: np.ndarray
    speed_collision: np.ndarray
    speed_base: float
    loss_full: np.ndarray  # |Delta E_hs| per step [J]
    frac_full: np.ndarray  # |Delta E_hs| / pre-impact kinetic energy
    frac_stance: np.ndarray
    frac_collision: np.ndarray
    frac_base: float
    loss_stance: np.ndarray
    loss_collision: np.ndarray
    loss_base: float
    stable_full: np.ndarray
    stable_stance: np.ndarray
    stable_collision: np.ndarray

    def _share(self, v):
        gain = self.speed_full - self.speed_base
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(np.abs(gain) > 1e-9, (v - self.speed_base) / gain, np.nan)

    @property
    def share_stance(self) -> np.ndarray:
        """(v_stance - v0) / (v_full - v0); NaN where the full gain is 0 (R = R_ref)."""
        return self._share(self.speed_stance)

    @property
    def share_collision(self) -> np.ndarray:
        """(v_collision - v0) / (v_full - v0); NaN where the full gain is 0 (R = R_ref)."""
        return self._share(self.speed_collision)

    @property
    def collision_part(self) -> np.ndarray:
        """Collision part of the speed gain v_full - v0 [m/s], averaged over both orders of switching
        the two effects on (a two-player Shapley split): [(v_coll - v0) + (v_full - v_stance)] / 2."""
        v0 = self.speed_base
        return 0.5 * ((self.speed_collision - v0) + (self.speed_full - self.speed_stance))

    @property
    def stance_part(self) -> np.ndarray:
        """Stance part of the gain, [(v_stance - v0) + (v_full - v_coll)] / 2; with collision_part it sums to the gain."""
        v0 = self.speed_base
        return 0.5 * ((self.speed_stance - v0) + (self.speed_full - self.speed_collision))

    def table(self) -> str:
        rows = [f"{'R [m]':>6} {'v_full':>8} {'v_stance':>9} {'v_coll':>8} {'share_st':>9} {'share_col':>9}"
                f" {'loss%full':>9} {'loss%st':>8} {'loss%col':>8}"]
        for i, r in enumerate(self.R):
            rows.append(f"{r:6.3f} {self.speed_full[i]:8.4f} {self.speed_stance[i]:9.4f} {self.speed_collision[i]:8.4f}"
                        f" {self.share_stance[i]:9.3f} {self.share_collision[i]:9.3f} {100 * self.frac_full[i]:9.2f}"
                        f" {100 * self.frac_stance[i]:8.2f} {100 * self.frac_collision[i]:8.2f}")
        rows.append(f"base (R = {self.R_ref}): v0 = {self.speed_base:.4f} m/s, |dE_hs| = {self.loss_base:.4f} J "
                    f"({100 * self.frac_base:.2f} % of the pre-impact kinetic energy)")
        return "\n".join(rows)


def _family(make, controller, R, guess0, find_kw):
    speed, loss, stable = np.full(R.size, np.nan), np.full(R.size, np.nan), np.zeros(R.size, bool)
    frac = np.full(R.size, np.nan)
    last = guess0
    for i, r in enumerate(R):
        p, ip = make(float(r))
        g = find_gait(p, controller, guess=last, impact_params=ip, **find_kw)
        if not g.converged:
            g = find_gait(p, controller, impact_params=ip, **find_kw)
        if g.converged:
            speed[i], loss[i], stable[i], frac[i] = g.speed, g.energy_loss, g.stable, g.loss_fraction
            last = g
    return speed, loss, stable, frac


def speed_decomposition(params, controller, R_values, R_ref: float = 0.0, **find_kw) -> SpeedDecomposition:
    """The four families of the module docstring over ``R_values`` [m] (increasing from R_ref).

    R is the model's foot size (its ``foot_field``: R, or the convex model's rho0).
    ``params`` gives everything but R (slope gamma for Passive, gamma = 0 for
    UVPDW).  ``R_ref`` replaces 0 as the reference radius (the "point foot"
    of the split walkers and the base gait): UVPDW on level ground has no
    point-foot gait (the law of eq. 4 turns singular), so it needs R_ref > 0.
    The base gait must exist (else InputError).
    """
    R = np.asarray(_checks.angles(R_values, "R", 0.0, math.inf, hi_open=False), float)
    if R.ndim != 1 or R.size == 0:
        raise InputError(f"R_values must be a non-empty 1-D array; got shape {R.shape}")
    ref = _checks.angles(R_ref, "R_ref", 0.0, math.inf, hi_open=False)
    if ref.ndim != 0:
        raise InputError(f"R_ref must be one number [m]; got shape {ref.shape}")
    R_ref = float(ref)
    foot = foot_field(params)
    check_axis(params, foot, np.append(R, R_ref))  # the model's own range of the foot size, before any work

    def sized(r):
        return params.replace(**{foot: float(r)})

    p0 = sized(R_ref)
    check_find_options(p0, controller, **find_kw)
    base = find_gait(p0, controller, **find_kw)
    if not base.converged:
        raise InputError(f"no base gait at {foot} = R_ref = {R_ref} for {controller.describe()}: {base.reason}")
    full = _family(lambda r: (sized(r), None), controller, R, base, find_kw)
    stance = _family(lambda r: (sized(r), p0), controller, R, base, find_kw)
    coll = _family(lambda r: (p0, sized(r)), controller, R, base, find_kw)
    return SpeedDecomposition(R, float(R_ref), full[0], stance[0], coll[0], base.speed, full[1], full[3], stance[3], coll[3],
                              base.loss_fraction, stance[1], coll[1], base.energy_loss, full[2], stance[2], coll[2])
