"""Hip controllers of the walkers: passive (u_H = 0) and UVPDW (eq. 4).

A controller is a small frozen dataclass that validates itself against the
parameters and packs into the float vector the compiled right-hand sides
read (hybrid/layout.py: C_KIND, C_GAIN, C_SINGULAR, C_MIN_ALPHA, then the
model's own options).  Every model's parameters have ``M``, ``g`` and
``gamma``.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from semifoot_gen.errors import InputTypeError, ParameterError
from semifoot_gen.hybrid import layout as L
from semifoot_gen.models.params_base import validate


@dataclasses.dataclass(frozen=True)
class Passive:
    """No hip torque, u_H = 0: passive dynamic walking down the slope gamma of the parameters."""

    name = "passive"

    def check(self, params) -> None:
        pass

    def vector(self, params, min_alpha: float) -> np.ndarray:
        return np.array([L.KIND_PASSIVE, 0.0, 0.0, min_alpha])

    def energy_input(self, params, dX: float, dZ: float) -> float:
        """Energy fed in over a CoM displacement (dX, dZ) [m]: M g times the vertical drop [J]."""
        return -params.M * params.g * dZ

    def describe(self) -> str:
        return "Passive()"


@dataclasses.dataclass(frozen=True)
class UVPDW:
    """Underactuated virtual passive dynamic walking on level ground (Sec. II-B).

    u_H = M g tan(phi) dX_g/dt / dtheta_H (eq. 4), which makes
    dE/dt = M g tan(phi) dX_g/dt (eq. 2): the walker behaves as if going down
    a virtual slope phi [rad], 0 < phi < pi/4.  The law is singular where
    dtheta_H = dtheta1 - dtheta2 -> 0: when |dtheta_H| < singular_threshold
    [rad/s] the run stops with status "singular" (never a NaN or inf torque).
    Needs level ground (gamma = 0).
    """

    phi: float
    singular_threshold: float = 1e-3

    name = "uvpdw"

    def __post_init__(self):
        validate(self, _uvpdw_problems)

    def check(self, params) -> None:
        if params.gamma != 0.0:
            raise ParameterError(
                f"UVPDW walks on level ground: the parameters have gamma={params.gamma} rad; "
                "use params.replace(gamma=0.0) (the virtual slope is phi)"
            )

    def vector(self, params, min_alpha: float) -> np.ndarray:
        return np.array([L.KIND_UVPDW, params.M * params.g * math.tan(self.phi), self.singular_threshold, min_alpha])

    def energy_input(self, params, dX: float, dZ: float) -> float:
        """Energy fed in over a CoM displacement (dX, dZ) [m]: M g tan(phi) dX (eq. 2) [J]."""
        return params.M * params.g * math.tan(self.phi) * dX

    def describe(self) -> str:
        return f"UVPDW(phi={self.phi})"


@dataclasses.dataclass(frozen=True)
class ConstantTorque:
    """A constant hip torque u_H [N m]: evaluates a model's flow at sampled torques (contact forces)."""

    u_H: float

    name = "torque"

    def __post_init__(self):
        validate(self, lambda c: [])

    def check(self, params) -> None:
        pass

    def vector(self, params, min_alpha: float) -> np.ndarray:
        return np.array([L.KIND_TORQUE, self.u_H, 0.0, min_alpha])

    def energy_input(self, params, dX: float, dZ: float) -> float:
        return math.nan  # depends on the hip motion, not on the CoM displacement

    def describe(self) -> str:
        return f"ConstantTorque(u_H={self.u_H})"


def _uvpdw_problems(c: UVPDW) -> list[str]:
    problems = []
    if not 0.0 < c.phi < math.pi / 4:
        problems.append(f"phi={c.phi} must lie in (0, pi/4) rad")
    if not c.singular_threshold > 0.0:
        problems.append(f"singular_threshold={c.singular_threshold} must be > 0 rad/s")
    return problems


CONTROLLERS = (Passive, UVPDW, ConstantTorque)


def controller_vector(controller, params, min_alpha: float) -> np.ndarray:
    if type(controller) not in CONTROLLERS:
        raise InputTypeError(f"controller must be Passive() or UVPDW(phi=...); got {controller!r}")
    controller.check(params)
    return controller.vector(params, min_alpha)
