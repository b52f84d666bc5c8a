"""What a hybrid walking model is: the description every analysis runs on."""

from __future__ import annotations

import dataclasses
import threading
from types import ModuleType
from typing import Callable

import numba as nb
import numpy as np

from semifoot_gen.errors import CapabilityError
from semifoot_gen.hybrid import layout as L

JAC_SIGS = (L.FLOW_JAC_SIG, L.JUMP_JAC_SIG, L.SECTION_JAC_SIG)
FLOW_SIGS = (L.RHS_SIG, L.GUARD_SIG, L.CHECK_SIG, L.RESET_SIG, L.SECTION_SIG, L.SECTION_SIG, L.OUTPUT_SIG) + 2 * JAC_SIGS
_COMPILE = threading.Lock()


@dataclasses.dataclass(frozen=True)
class ModelOption:
    """A model-specific simulation option, appended to the controller vector (layout.C_MODEL + index)."""

    name: str
    default: object
    doc: str
    encode: Callable[[object], float]  # value -> float; raises InputError for a bad value


@dataclasses.dataclass(frozen=True, eq=False)
class HybridModel:
    """One walking model: parameters, kernels, modes, compiled functions, section, statuses, capabilities.

    name            registry name (CLI ``--model``)
    params_class    the frozen parameter dataclass
    kernels         the generated kernel module (with its layouts: P_*, X_*, PT_*, names, units)
    modes           names of the modes of the cycle, in index order
    events          name of each mode's event (its reset)
    flow            the plain functions (rhs, guard, check, reset, to_full, to_section, output) with the
                    signatures of hybrid/layout.py; compiled to numba cfuncs (``funcs``) on first
                    use, so a registered model that is never used costs no compilation
    variational     the plain functions (flow_jac, jump_jac, section_jac) of hybrid/layout.py: exact
                    derivatives of the flow, the events and the section maps in the state (the state-only
                    variant: what Newton's exact Jacobian needs); compiled (``jac_funcs``) on first use;
                    () for a model without them (the engine then differentiates numerically)
    wide_variational  the same three with the parameter columns (and the energy change's row) as well,
                    for sensitivities and arclength; compiled (``wide_jac_funcs``) only when parameter
                    columns are first asked for
    n_section       dimension of the Poincaré section
    n_aux           width of the reset's aux record (aux[0] = Delta E [J])
    statuses        engine status -> name (hybrid/layout.py), beyond "walked"
    engine_vector   (params, impact_params) -> float vector p of the compiled functions
    impact_model    params -> the parameters of the model whose heel-strike map is used
                    (the two-link model of Sec. III); impact_params must be of the same class
    guesses         (params, controller) -> section points to start a gait search from
    anchors         (params, controller) -> [(params, controller)] of gaits the guesses find,
                    to continue from when the target's own guesses fail
    options         model-specific simulation options (ModelOption)
    links           landmark pairs (kernels' POINT_NAMES) drawn as the model's stick figure
    check_state     model-specific checks of a start state (raises InputError), or None
    walk_problems   params -> list of reasons these parameters cannot walk, or None
    capabilities    name -> implementation (impact_matrix, heel_strike, knee_strike, ...)
    landmarks       (theta, p) -> (points (N_POINTS, 2), X_g, Z_g) of a state whose stance contact
                    follows from theta (convex: pivoting on a sole end); None: the kernels' points, com_x, com_z
    event_kind      (mode, aux[-1]) -> event name, for models whose modes end in one of several
                    events (the reset writes a code in the last aux slot); None: ``events[mode]``
    """

    name: str
    params_class: type
    kernels: ModuleType
    modes: tuple
    events: tuple
    flow: tuple
    n_section: int
    n_aux: int
    statuses: dict
    engine_vector: Callable
    impact_model: Callable
    guesses: Callable
    anchors: Callable
    options: tuple = ()
    R_max: Callable | None = None  # params -> the largest foot radius R [m] (None: no R field)
    links: tuple = ()  # (point, point) name pairs drawn as the stick figure (figures/gait.py)
    check_state: Callable | None = None  # extra checks of a start state (raises InputError)
    walk_problems: Callable | None = None  # params -> reasons the model cannot walk (e.g. massless legs)
    capabilities: dict = dataclasses.field(default_factory=dict)
    event_kind: Callable | None = None  # (mode, last aux entry) -> event name (competing events of a mode)
    landmarks: Callable | None = None  # (theta, p) -> (points, X_g, Z_g) where they depend on the contact mode
    description: str = ""
    variational: tuple = ()
    wide_variational: tuple = ()

    @property
    def funcs(self) -> tuple:
        """The engine's six compiled cfuncs of ``flow`` (rhs, guard, check, reset, to_full, to_section)."""
        return self._compiled(slice(0, 6))

    @property
    def output_func(self):
        """The compiled per-sample output cfunc (only simulations need it)."""
        return self._compiled(slice(6, 7))[0]

    @property
    def jac_funcs(self) -> tuple:
        """The compiled state-only cfuncs of ``variational`` (flow_jac, jump_jac, section_jac)."""
        if not self.variational:
            raise CapabilityError(f"the {self.name} model has no exact derivatives (no variational functions)")
        return self._compiled(slice(7, 10))

    @property
    def wide_jac_funcs(self) -> tuple:
        """The compiled cfuncs of ``wide_variational``: the derivatives with their parameter columns."""
        if not self.wide_variational:
            raise CapabilityError(f"the {self.name} model has no parameter derivatives (no wide variational functions)")
        return self._compiled(slice(10, 13))

    def _compiled(self, part: slice) -> tuple:
        key = f"_cfuncs_{part.start}"
        plain = self.flow + tuple(self.variational) + tuple(self.wide_variational)
        with _COMPILE:
            if key not in self.__dict__:
                self.__dict__[key] = tuple(nb.cfunc(sig, cache=True)(f) for sig, f in zip(FLOW_SIGS[part], plain[part]))
        return self.__dict__[key]

    def section_point(self, y, p) -> np.ndarray:
        """to_section of the flow, run as plain Python (no compilation for a one-off map)."""
        x = np.empty(self.n_section)
        if self.flow[5](np.ascontiguousarray(y, float), p, x) != 0:
            x[:] = np.nan
        return x

    def full_state(self, x, p) -> np.ndarray:
        """to_full of the flow, run as plain Python."""
        y = np.empty(self.n_state)
        if self.flow[4](np.ascontiguousarray(x, float), p, y) != 0:
            y[:] = np.nan
        return y

    @property
    def n_state(self) -> int:
        return self.kernels.N_STATE

    @property
    def n_dof(self) -> int:
        return self.kernels.N_DOF

    @property
    def state_names(self) -> tuple:
        return self.kernels.STATE_NAMES

    def status_name(self, code: int) -> str:
        return "walked" if code == 0 else self.statuses.get(int(code), "integration_failed")

    def capability(self, name: str):
        """The implementation of a capability, or CapabilityError naming the model and the capability."""
        try:
            return self.capabilities[name]
        except KeyError:
            have = ", ".join(sorted(self.capabilities)) or "none"
            raise CapabilityError(f"the {self.name} model has no {name!r} (its capabilities: {have})") from None

    def landmark_values(self, theta, p):
        """(points (N_POINTS, 2) [m], X_g [m], Z_g [m]) at leg angles theta in the stance frame (metrics, frame offsets)."""
        th = np.ascontiguousarray(theta, dtype=float)
        if self.landmarks is not None:
            return self.landmarks(th, p)
        K = self.kernels
        P = np.empty((K.N_POINTS, 2))
        K.points(th, p, P)
        return P, K.com_x(th, p), K.com_z(th, p)

    def vector(self, params) -> np.ndarray:
        """Kernel parameter vector of ``params`` in the generated layout (PARAM_FIELDS)."""
        return np.array([float(getattr(params, f)) for f in self.kernels.PARAM_FIELDS])
