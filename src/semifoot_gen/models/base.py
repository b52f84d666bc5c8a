"""What a hybrid walking model is: the description every analysis runs on."""

from __future__ import annotations

import dataclasses
import math
import threading
from types import ModuleType
from typing import Callable, NamedTuple

import numba as nb
import numpy as np

from semifoot_gen.errors import CapabilityError
from semifoot_gen.hybrid import layout as L

_COMPILE = threading.Lock()


class Flow(NamedTuple):
    """A model's plain flow functions, with the signatures of hybrid/layout.py (compiled: ``HybridModel.funcs``)."""

    rhs: Callable
    guard: Callable
    check: Callable
    reset: Callable
    to_full: Callable
    to_section: Callable
    output: Callable


class Variational(NamedTuple):
    """A model's exact derivatives (hybrid/layout.py): flow, event and section Jacobians."""

    flow_jac: Callable
    jump_jac: Callable
    section_jac: Callable


class Engine(NamedTuple):
    """The compiled cfuncs the walk loop takes, in its argument order (hybrid/loop.py)."""

    rhs: object
    guard: object
    check: object
    reset: object
    to_full: object
    to_section: object


FLOW_SIGS = Flow(L.RHS_SIG, L.GUARD_SIG, L.CHECK_SIG, L.RESET_SIG, L.SECTION_SIG, L.SECTION_SIG, L.OUTPUT_SIG)
JAC_SIGS = Variational(L.FLOW_JAC_SIG, L.JUMP_JAC_SIG, L.SECTION_JAC_SIG)


@dataclasses.dataclass(frozen=True)
class StepGeometry:
    """Where a step starts and lands, for the generic metrics and frame offsets (analysis/metrics.py, simulate.py).

    stance_point    landmark (kernels' POINT_NAMES) the stance contact is measured at, in the post-impact state
    landing_point   landmark of the contact that lands, in the pre-impact state
    half_angle      (y_minus, params) -> half the inter-leg angle at the step-ending impact, eq. (19) [rad]
    ground_impulse  columns of the heel-strike's impulse record (aux[1:]) that are the ground's impulse on the
                    landing foot, (X, Z) in the stance frame [N s], or None
    angles          state indices of the leg angles the heel-strike records report (Impacts.theta_minus)
    """

    stance_point: str
    landing_point: str
    half_angle: Callable
    ground_impulse: tuple | None = None
    angles: tuple = (0, 1)


def two_leg_half_angle(theta1: int, theta2: int) -> Callable:
    """half_angle of a two-legged walker: (theta1 - theta2) / 2 at the state indices theta1, theta2."""
    return lambda y, params: 0.5 * float(y[theta1] - y[theta2])


@dataclasses.dataclass(frozen=True)
class FootShape:
    """A model whose foot has a shape to search (the ``foot_shape`` capability: optimise_foot, optimise-foot).

    fields          the shape fields a search may vary
    default_params  () -> the parameters a search starts from when none are given
    paper_foot      params -> the same walker with the paper's semicircular foot (the baseline)
    plot            (feet [(label, params)], path stem, title) -> written files: the soles side by side
    """

    fields: tuple
    default_params: Callable
    paper_foot: Callable
    plot: Callable


@dataclasses.dataclass(frozen=True)
class MapAxes:
    """The default axes of a model's gait map and atlas: two parameter or controller fields, each (lo, hi, n).

    lo/hi may be callables of the parameters (e.g. 0.9 of the leg length).
    """

    x: tuple  # (name, lo, hi, n)
    y: tuple

    def grid(self, params) -> dict:
        out = {}
        for name, lo, hi, n in (self.x, self.y):
            lo = lo(params) if callable(lo) else lo
            hi = hi(params) if callable(hi) else hi
            out[name] = (float(lo), float(hi), int(n))
        return out


@dataclasses.dataclass(frozen=True)
class ModelOption:
    """A model-specific simulation option, appended to the controller vector (layout.C_MODEL + index)."""

    name: str
    default: object
    doc: str
    encode: Callable[[object], float]  # value -> float; raises InputError for a bad value


def _height(v) -> float:
    from semifoot_gen.errors import InputError

    if isinstance(v, bool) or not isinstance(v, (int, float, np.floating)) or not math.isfinite(v):
        raise InputError(f"foothold_height={v!r} must be a finite number [m]")
    return float(v)


FOOTHOLD_OPTION = ModelOption("foothold_height", 0.0, "height [m] of the next foothold over the stance foothold, along "
                              "the ground's normal (height terrain sets it per step)", _height)


@dataclasses.dataclass(frozen=True)
class FootholdHeight:
    """A model whose guard takes a raised next foothold (the ``foothold_height`` capability: height terrain).

    option          the model option (``FOOTHOLD_OPTION``) the guard reads: the landing contact lands where
                    its clearance over the stance plane equals this height [m]
    full_state      (x, h, p) -> full state of the section point x just after landing on a foothold raised
                    by h [m] over the previous one (the section's constraint with the height step)
    height_rate     (y_minus, p) -> d clearance/dt [m/s] of the landing contact at the pre-impact state
                    (the step map's derivative in the height, analysis/gsn.py)
    """

    full_state: Callable
    height_rate: Callable
    option: str = "foothold_height"


@dataclasses.dataclass(frozen=True, eq=False)
class HybridModel:
    """One walking model: parameters, kernels, modes, compiled functions, section, statuses, capabilities.

    name            registry name (CLI ``--model``)
    params_class    the frozen parameter dataclass
    kernels         the generated kernel module (with its layouts: P_*, X_*, PT_*, names, units)
    modes           names of the modes of the cycle, in index order
    events          name of each mode's event (its reset)
    flow            :class:`Flow`: the plain functions (rhs, guard, check, reset, to_full, to_section, output)
                    with the signatures of hybrid/layout.py; compiled to numba cfuncs (``funcs``) on first
                    use, so a registered model that is never used costs no compilation
    variational     :class:`Variational`: the plain functions (flow_jac, jump_jac, section_jac) of hybrid/layout.py: exact
                    derivatives of the flow, the events and the section maps in the state (the state-only
                    variant: what Newton's exact Jacobian needs); compiled (``jac_funcs``) on first use;
                    () for a model without them (the engine then differentiates numerically)
    wide_variational  the same three with the parameter columns (and the energy change's row) as well,
                    for sensitivities and arclength; compiled (``wide_jac_funcs``) only when parameter
                    columns are first asked for
    n_section       dimension of the Poincaré section
    section_names   names of the section coordinates (x[i] is section_names[i]; index with ``section_index``)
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
    drawing         :class:`~semifoot_gen.models.drawing.Drawing`: the feet's outlines, point masses and link
                    sides an animation draws (None: the links alone)
    check_state     model-specific checks of a start state (raises InputError), or None
    walk_problems   params -> list of reasons these parameters cannot walk, or None
    capabilities    name -> implementation (impact_matrix, heel_strike, knee_strike, ...)
    landmarks       (theta, p) -> (points (N_POINTS, 2), X_g, Z_g) of a state whose stance contact
                    follows from theta (convex: pivoting on a sole end); None: the kernels' points, com_x, com_z
    event_kind      (mode, aux[-1]) -> event name, for models whose modes end in one of several
                    events (the reset writes a code in the last aux slot); None: ``events[mode]``
    geometry        :class:`StepGeometry`: the contact landmarks, the step's half angle, the ground impulse
    foot_field      the parameter field that sizes the foot (foot-radius axes of sweeps, maps, the speed
                    split, the CLI's --R); None for a model without one
    map_axes        :class:`MapAxes`: the default axes of gait maps and atlases
    controllers     names of the controllers the model walks with (``Passive.name``, ``UVPDW.name``)
    exports         extra public names the model adds to the top-level package (the parameter class is
                    always exported)
    default         the model the CLI and the atlas use when none is named (one registered model)
    """

    name: str
    params_class: type
    kernels: ModuleType
    modes: tuple
    events: tuple
    flow: tuple
    n_section: int
    section_names: tuple
    n_aux: int
    statuses: dict
    engine_vector: Callable
    impact_model: Callable
    guesses: Callable
    anchors: Callable
    geometry: StepGeometry
    map_axes: MapAxes
    options: tuple = ()
    foot_field: str | None = None
    R_max: Callable | None = None  # params -> the largest value of foot_field [m] (None: no foot field)
    controllers: tuple = ("passive", "uvpdw")
    exports: dict = dataclasses.field(default_factory=dict)
    default: bool = False
    links: tuple = ()  # (point, point) name pairs drawn as the stick figure (figures/gait.py)
    drawing: object = None  # models/drawing.py Drawing (reporting/animation.py)
    check_state: Callable | None = None  # extra checks of a start state (raises InputError)
    walk_problems: Callable | None = None  # params -> reasons the model cannot walk (e.g. massless legs)
    capabilities: dict = dataclasses.field(default_factory=dict)
    event_kind: Callable | None = None  # (mode, last aux entry) -> event name (competing events of a mode)
    landmarks: Callable | None = None  # (theta, p) -> (points, X_g, Z_g) where they depend on the contact mode
    description: str = ""
    variational: Variational | None = None
    wide_variational: Variational | None = None

    @property
    def funcs(self) -> Engine:
        """The engine's six compiled cfuncs of ``flow`` (rhs, guard, check, reset, to_full, to_section)."""
        return Engine(*self._compiled("flow")[:6])

    @property
    def output_func(self):
        """The compiled per-sample output cfunc (only simulations need it)."""
        return self._compiled("flow").output

    @property
    def jac_funcs(self) -> Variational:
        """The compiled state-only cfuncs of ``variational`` (flow_jac, jump_jac, section_jac)."""
        if not self.variational:
            raise CapabilityError(f"the {self.name} model has no exact derivatives (no variational functions)")
        return self._compiled("variational")

    @property
    def wide_jac_funcs(self) -> Variational:
        """The compiled cfuncs of ``wide_variational``: the derivatives with their parameter columns."""
        if not self.wide_variational:
            raise CapabilityError(f"the {self.name} model has no parameter derivatives (no wide variational functions)")
        return self._compiled("wide_variational")

    def _compiled(self, part: str):
        key = f"_cfuncs_{part}"
        plain = getattr(self, part)
        sigs = FLOW_SIGS if part == "flow" else JAC_SIGS
        with _COMPILE:
            if key not in self.__dict__:
                self.__dict__[key] = type(plain)(*(nb.cfunc(sig, cache=True)(f) for sig, f in zip(sigs, plain)))
        return self.__dict__[key]

    def section_index(self, name: str) -> int:
        """Index of the section coordinate ``name`` (section_names)."""
        return self.section_names.index(name)

    def section_point(self, y, p) -> np.ndarray:
        """to_section of the flow, run as plain Python (no compilation for a one-off map)."""
        x = np.empty(self.n_section)
        if self.flow.to_section(np.ascontiguousarray(y, float), p, x) != 0:
            x[:] = np.nan
        return x

    def full_state(self, x, p) -> np.ndarray:
        """to_full of the flow, run as plain Python."""
        y = np.empty(self.n_state)
        if self.flow.to_full(np.ascontiguousarray(x, float), p, y) != 0:
            y[:] = np.nan
        return y

    def foot_size(self, params) -> float:
        """The value of the foot-size field [m] (NaN for a model without one)."""
        return math.nan if self.foot_field is None else float(getattr(params, self.foot_field))

    def half_angle(self, y_minus, params) -> float:
        """Half the inter-leg angle at the step-ending impact of the pre-impact state y_minus, eq. (19) [rad]."""
        return self.geometry.half_angle(y_minus, params)

    @property
    def default_controller(self) -> str:
        """The controller used when none is given: UVPDW where the model walks with it, else its first."""
        return "uvpdw" if "uvpdw" in self.controllers else self.controllers[0]

    def check_controller(self, controller) -> None:
        """CapabilityError unless the model walks with this controller."""
        name = getattr(controller, "name", None)
        if name in ("torque",) or name in self.controllers:
            return
        raise CapabilityError(f"the {self.name} model does not walk with {controller.describe()} "
                              f"(its controllers: {', '.join(self.controllers)})")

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

    def point_index(self, name: str) -> int:
        """Row of the landmark ``name`` in the kernels' points output (POINT_NAMES)."""
        return self.kernels.POINT_NAMES.index(name)
