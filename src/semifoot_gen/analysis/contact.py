"""Contact forces along a run and the contact check of a gait, for any model with a contact-force kernel."""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from semifoot_gen.analysis.engine import prepare
from semifoot_gen.analysis.gait import Gait
from semifoot_gen.analysis.simulate import Trajectory, simulate
from semifoot_gen.controllers import ConstantTorque
from semifoot_gen.errors import CapabilityError, InputError, InputTypeError
from semifoot_gen.hybrid import layout as L
from semifoot_gen.hybrid.loop import rates
from semifoot_gen.models.registry import model_of


def contact_forces(params, traj: Trajectory) -> np.ndarray:
    """(N, 2) ground reaction on the stance foot along a trajectory [N]: [along the slope, normal].

    The accelerations come from each sample's own mode (a locked knee stays
    locked) with the sampled hip torque, so this holds for any controller.
    The stance foot stays down only while the normal part is > 0 and rolls
    without slipping only while |along| / normal is below the friction
    coefficient.
    """
    model = model_of(params)
    model.capability("contact_force")
    if not isinstance(traj, Trajectory):
        raise InputTypeError(f"contact_forces needs a Trajectory (from simulate); got {type(traj).__name__}")
    if traj.state.ndim != 2 or traj.state.shape[1] != model.n_state:
        raise InputError(f"the trajectory has states of shape {traj.state.shape[1:]}, not the {model.name} model's "
                         f"({model.n_state},): simulated with other parameters?")
    modes = model.capability("contact_force")  # True: every mode; else the modes the kernel is derived for
    if modes is not True:
        other = sorted({model.modes[int(m)] for m in np.unique(traj.phase)} - set(modes))
        if other:
            raise CapabilityError(f"the {model.name} model's contact-force kernel is derived for its {', '.join(modes)} "
                                  f"mode only; this trajectory also has {', '.join(other)} phases")
    K, nd = model.kernels, model.n_dof
    Y = np.ascontiguousarray(traj.state)
    MS = np.ascontiguousarray(np.column_stack([traj.phase, traj.step]).astype(np.int64))
    eng = prepare(params, ConstantTorque(0.0))
    F = np.empty((Y.shape[0], 2))
    p = model.vector(params)
    for i in range(Y.shape[0]):
        c = eng.c.copy()
        c[L.C_GAIN] = traj.u_H[i]
        dy = rates(model.funcs.rhs, Y[i : i + 1], MS[i : i + 1], eng.p, c)[0]
        K.contact_force(Y[i, :nd].copy(), Y[i, nd:].copy(), np.ascontiguousarray(dy[nd:]), p, F[i])
    return F


class ContactCheck(NamedTuple):
    """Is a gait realisable by a foot that can only push on the ground? (:func:`contact_check`)"""

    min_normal_force: float  # [N] smallest ground reaction normal to the slope over the step
    max_friction_ratio: float  # max |along| / normal over the step: the friction the rolling needs
    normal_impulse: float  # [N s] ground impulse normal to the slope at heel-strike
    trailing_lift_speed: float  # [m/s] the trailing foot's speed away from the ground just after heel-strike

    @property
    def ok(self) -> bool:
        """The ground pushes throughout and the trailing foot leaves it; friction is not judged."""
        return self.min_normal_force > 0.0 and self.normal_impulse > 0.0 and self.trailing_lift_speed > 0.0


def contact_check(params, controller, gait, impact_params=None, **model_options) -> ContactCheck:
    """Contact forces over one step of a gait of any model (contact_forces, Impacts.ground_impulse).

    The gait model assumes the stance foot stays on the ground, the ground
    impulse at heel-strike pushes and the trailing foot lifts off at once (no
    double support); this says whether the found gait honours that.  The
    trailing foot's contact point moves away from the ground as fast as its
    foot centre does (the model's ``trailing_foot_velocity``: dq+ = H+ w+ of its impact model).
    """
    if not isinstance(gait, Gait):
        raise InputTypeError(f"contact_check needs a Gait (from find_gait); got {type(gait).__name__}")
    if not gait.converged:
        raise InputError(f"contact_check needs a converged gait; this one failed: {gait.reason}")
    model = model_of(params)
    trailing = model.capability("trailing_foot_velocity")
    tr = simulate(params, controller, gait.state, steps=1, impact_params=impact_params, **model_options)
    F = contact_forces(params, tr)
    Fn = F[:, 1]
    J = tr.impacts.ground_impulse(params.gamma)
    ip = params if impact_params is None else impact_params
    v_trailing = trailing(ip, tr.impacts.theta_minus[0], tr.impacts.dtheta_plus[0])
    n_dir = np.array([math.sin(params.gamma), math.cos(params.gamma)])
    return ContactCheck(float(Fn.min()), float(np.max(np.abs(F[:, 0]) / Fn)), float(J[0, 1]), float(n_dir @ v_trailing))
