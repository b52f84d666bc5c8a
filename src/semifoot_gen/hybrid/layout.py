"""Signatures, codes and vector layouts shared by the engine and every model.

A model is six ``numba.cfunc`` functions with these signatures (y the full
hybrid state, p the model's engine vector, c the controller vector below,
``mode`` the index of the current mode of the cycle):

``rhs(mode, t, y, p, c, dy) -> int``
    dy = f(y) of the mode's flow; 0, or an abort code > 0 (``ABORT_SINGULAR``
    for a singular controller).
``guard(mode, t, y, p, c) -> float``
    the mode's event is the first crossing from > 0 to <= 0 while armed.
``check(mode, t, y, p, c) -> int``
    after each accepted step: 1 armed, 0 not armed, < 0 ends the run
    (``CHECK_FELL`` or a model's own code).
``reset(mode, t, y, p, c, y_new, aux) -> int``
    the jump map of the mode's event; fills y_new and aux (aux[0] = Delta E
    [J], then the model's impulses).  Returns the next mode, plus
    ``STEP_END`` when the event ends a step (heel-strike) and ``INSTANT``
    when the next mode's event happens at once (zero-length phase); or a
    negative code (the run stops).  Called with ``mode = ENTRY`` at the
    start of a run to pick the first mode.
``to_full(x, p, y) -> int`` / ``to_section(y, p, x) -> int``
    the maps between the Poincaré section (just after the step-ending reset)
    and the full state; 0 on success.
``output(mode, t, y, p, c, out) -> int``
    per-sample outputs, ``out[OUT_*]``.

A model with exact derivatives adds three more, all row-major flattened
matrices; z = [p, c] (engine vector, then controller vector) are the
parameters derivatives are taken in, nz = len(p) + len(c).  It gives them in
two variants with the same signatures, so the compiled engine takes either:
the state-only ones (``HybridModel.variational``, w = n: what the Newton
solver's exact Jacobian needs; they compile no parameter-derivative kernel)
and the wide ones (``HybridModel.wide_variational``, any w, also
w = n + nz; compiled only when parameter columns are first asked for, by
sensitivities and arclength).  A state-only flow_jac or jump_jac fills what
it does not compute with NaN, so that a use of it shows: jump_jac's energy
row (the d aux0 rows of the walk's DEV, which only energy sensitivities
read), and all of J or D when given parameter columns.

``flow_jac(mode, t, y, p, c, F) -> int``
    F = [f (n), J (n rows of width w = len(F) // n - 1)]: f = rhs(y) (so the
    engine needs one call per stage) and J[i, j] = d rhs_i / d[y, z]_j.
    w = n: the state columns only (Newton); w = n + nz: also the parameter
    columns.  0, or the rhs abort code.
``jump_jac(mode, t, y, p, c, G, D) -> int``
    at the pre-event state y of the mode's event, with w = len(G) (n or
    n + nz): G = d guard / d[y, z] and D ((n + 1) rows of width w) =
    d [reset(y) (n); aux[0]] / d[y, z], i.e. the Jacobian of the jump map
    and of the energy change it records.  mode = ENTRY: D of the entry
    reset (G is not used).  0, or a negative code.
``section_jac(x, y, p, F, S) -> int``
    F (n rows of width d + len(p)) = d to_full(x) / d[x, p] and S (d rows
    of width n + len(p)) = d to_section(y) / d[y, p]; 0 on success.  The
    engine passes this width to both variants; a state-only section_jac may
    leave the parameter columns NaN (where they need parameter kernels).

The engine crosses each event with the saltation matrix built from these
(hybrid/variational.py).
"""

from __future__ import annotations

from numba import types as T

_ARR = T.float64[::1]
RHS_SIG = T.int64(T.int64, T.float64, _ARR, _ARR, _ARR, _ARR)
GUARD_SIG = T.float64(T.int64, T.float64, _ARR, _ARR, _ARR)
CHECK_SIG = T.int64(T.int64, T.float64, _ARR, _ARR, _ARR)
RESET_SIG = T.int64(T.int64, T.float64, _ARR, _ARR, _ARR, _ARR, _ARR)
SECTION_SIG = T.int64(_ARR, _ARR, _ARR)
OUTPUT_SIG = T.int64(T.int64, T.float64, _ARR, _ARR, _ARR, _ARR)
FLOW_JAC_SIG = T.int64(T.int64, T.float64, _ARR, _ARR, _ARR, _ARR)
JUMP_JAC_SIG = T.int64(T.int64, T.float64, _ARR, _ARR, _ARR, _ARR, _ARR)
SECTION_JAC_SIG = T.int64(_ARR, _ARR, _ARR, _ARR, _ARR)

# reset() return flags and the entry pseudo-mode
ENTRY = -1
MODE_MASK = 0xFF
STEP_END = 0x100
INSTANT = 0x200

# rhs abort codes (> 0) and check codes (< 0) the models share
ABORT_SINGULAR = 1
CHECK_FELL = -1

# engine statuses: 0 walked; the rest encode what stopped the run, and a
# model's STATUS table names them (mode m: + m; code k: + k)
WALKED = 0
FAILED = 1  # step-size underflow or a non-finite state
STEP_LIMIT = 2  # more integrator steps in one phase than max_steps
NO_EVENT = 100  # + mode: no event within t_max
ABORTED = 200  # + rhs code
CHECKED = 300  # + |check code|
RESET_FAILED = 400  # + |reset code|

# controller vector c (controllers.py fills it; models read it)
C_KIND = 0  # KIND_*
C_GAIN = 1  # UVPDW: M g tan(phi) [N]; KIND_TORQUE: u_H [N m]
C_SINGULAR = 2  # |dtheta_H| threshold of eq. (4) [rad/s]
C_MIN_ALPHA = 3  # heel-strike arming threshold [rad]
C_MODEL = 4  # first model option (kneed: scuff_tol, allow_scuff)
KIND_PASSIVE = 0.0
KIND_UVPDW = 1.0
KIND_TORQUE = 2.0  # a given constant u_H = C_GAIN (controllers.ConstantTorque: evaluating sampled torques)

# output() columns
OUT_U = 0  # hip torque u_H [N m]
OUT_E = 1  # total mechanical energy in the stance frame [J]
OUT_X = 2  # CoM X in the stance frame [m]
OUT_Z = 3  # CoM Z in the stance frame [m]
OUT_CLEARANCE = 4  # swing-sole height over the ground [m]
N_OUT = 5

# event record row: [mode, t, step, y- (n), y+ (n), aux (n_aux)]
EV_MODE, EV_T, EV_STEP, EV_Y = 0, 1, 2, 3

# opts vector of the walk loop
O_TMAX, O_RTOL, O_ATOL, O_HMAX, O_MAXSTEPS = 0, 1, 2, 3, 4
