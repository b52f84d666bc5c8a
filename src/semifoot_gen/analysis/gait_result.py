"""The result of a gait search: :class:`Gait` (a period-n gait, n = 1 by default, or why there is none)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np


@dataclasses.dataclass(frozen=True)
class Gait:
    """A period-n gait (n = ``n_steps``, 1 by default; or a failed search: ``converged`` False and ``reason``).

    For n > 1 the scalar step quantities (period, step_length, energy_loss,
    heel_strike_loss, knee_strike_loss, com_advance, energy_input) are the
    means over the n steps of the cycle (so speed = step_length / period is
    the cycle's mean speed), alpha, pre_impact and loss_fraction belong to
    the first step, and multipliers, jacobian and residual to the n-step map P^n.

    state          post-impact full state of the model (rad, rad/s), e.g. [theta1, theta2, dtheta1, dtheta2]
    period         step period [s]
    step_length    advance of the contact point along the ground per step [m]
    speed          step_length / period [m/s]
    alpha          half inter-leg angle at heel-strike, eq. (19) [rad]
    energy_loss    |Delta E| of every impact of the step (heel-strike, and knee-strike for the kneed walker) [J]
    multipliers    eigenvalues of the step map's Jacobian on the section (complex, by decreasing modulus)
    residual       max |P(x) - x| at the returned state
    converged      Newton reached the tolerance
    status         "converged" or why not ("step_failed: fell", "max_iterations", ...)
    com_advance    CoM advance per step: X for UVPDW, along the slope for passive [m]
    energy_input   energy fed in per step: M g tan(phi) dX_g (UVPDW) or M g (vertical CoM drop) (passive) [J]
    balance_residual  energy_input - energy_loss [J] (0 on a steady gait)
    jacobian       DP(x*) on the section
    iterations     Newton iterations of the last solve
    reason         why the search failed ("" when converged)
    pre_impact     the full state just before heel-strike
    loss_fraction  heel-strike loss over the pre-impact kinetic energy (of the impact model)
    heel_strike_loss  |Delta E_hs| per step [J]
    knee_strike_loss  |Delta E| of the knee-strike per step [J]; NaN for models without a knee (by design)
    model          the registered model's name
    found_by       how the search found it ("guess", "newton from guess 2", "continuation from ...")
    sensitivities  d(state, period, step length, speed, losses, max |multiplier|)/d(parameter)
                   (analysis/sensitivity.py) when find_gait was asked for them, else None
    n_steps        the gait's least period in steps (1: a period-1 gait; P^n(x) = x, P^k(x) != x for k < n)
    states         (n, n_state) the post-impact full states of the cycle, states[0] == state (state[None] for n = 1)
    periods        (n,) the period of each step [s]
    step_lengths   (n,) the length of each step [m]
    losses         (n,) |Delta E| of every impact of each step [J]
    """

    state: np.ndarray
    period: float
    step_length: float
    speed: float
    alpha: float
    energy_loss: float
    multipliers: np.ndarray
    residual: float
    converged: bool
    status: str
    com_advance: float = math.nan
    energy_input: float = math.nan
    balance_residual: float = math.nan
    jacobian: np.ndarray = None
    iterations: int = 0
    reason: str = ""
    pre_impact: np.ndarray = None
    loss_fraction: float = math.nan
    heel_strike_loss: float = math.nan
    knee_strike_loss: float = math.nan
    model: str = ""
    found_by: str = ""
    sensitivities: object = None  # analysis/sensitivity.py: Sensitivities, when find_gait(sensitivities=...) asked
    n_steps: int = 1
    states: np.ndarray = None
    periods: np.ndarray = None
    step_lengths: np.ndarray = None
    losses: np.ndarray = None

    def __post_init__(self):
        # a period-1 gait built field by field gets its one-step cycle arrays
        if self.states is None:
            object.__setattr__(self, "states", np.asarray(self.state, float)[None].copy())
        for name, one in (("periods", self.period), ("step_lengths", self.step_length), ("losses", self.energy_loss)):
            if getattr(self, name) is None:
                object.__setattr__(self, name, np.full(self.n_steps, float(one)))

    @property
    def stable(self) -> bool:
        return bool(self.converged and np.max(np.abs(self.multipliers)) < 1.0)

    @property
    def max_multiplier(self) -> float:
        return float(np.max(np.abs(self.multipliers))) if self.converged else math.nan


def failed_gait(model, state, status, reason, residual=math.inf, iterations=0, n_steps=1) -> Gait:
    nan = math.nan
    return Gait(np.asarray(state, float), nan, nan, nan, nan, nan, np.full(model.n_section, np.nan + 0j),
                float(residual), False, status, reason=reason, iterations=int(iterations), model=model.name,
                n_steps=int(n_steps))
