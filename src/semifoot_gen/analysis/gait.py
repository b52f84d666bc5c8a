"""Period-1 gaits of any registered model: Newton on the step map, Floquet multipliers, gait metrics.

The Poincaré section sits just after the heel-strike; the model's
``to_full`` / ``to_section`` map between its points and the full state
(hybrid/newton.py).  A gait is a fixed point of the step map P, found by the
one compiled Newton solver; the multipliers are the eigenvalues of DP(x*),
exact by default (the monodromy matrix of the variational equations), or
central differences (step fd_step relative) with a finite-difference
``jacobian``; stable when all have modulus < 1.  Without a guess, :func:`find_gait` searches in the documented
order of analysis/search.py.
"""

from __future__ import annotations

import dataclasses
import math
import time

import numpy as np

from semifoot_gen import _checks
from semifoot_gen.analysis import periodic_gait as PG
from semifoot_gen.analysis import search as S
from semifoot_gen.analysis.engine import MAX_STEPS_PER_PHASE, prepare
from semifoot_gen.analysis.gait_result import Gait, failed_gait  # noqa: F401  (public here)
from semifoot_gen.analysis.metrics import step_metrics
from semifoot_gen.analysis.options import SCHEMES, newton_problems, timeout_problems
from semifoot_gen.analysis.sensitivity import gait_sensitivities_of
from semifoot_gen.analysis.simulate import events_of
from semifoot_gen.errors import CapabilityError, InputError
from semifoot_gen.hybrid import layout as L
from semifoot_gen.hybrid import newton as NW



class PointTimeout(Exception):
    """Internal: the point's wall-clock limit passed or its stop event was set (find_gait returns a failed gait)."""


class Solver:
    """The compiled Newton solver bound to one validated engine and one set of Newton options.

    ``deadline``: a ``time.monotonic()`` value [s]; ``stop``: None or an
    object with ``is_set()`` (threading.Event).  Each Newton attempt or walk
    first checks both and raises :class:`PointTimeout` past the deadline or
    once stop is set.
    """

    def __init__(self, eng, tol, max_iter, fd_step, scheme, halvings, deadline=math.inf, stop=None):
        self.eng, self.model = eng, eng.model
        self.tol, self.max_iter, self.fd, self.scheme, self.halvings = tol, max_iter, fd_step, scheme, halvings
        self.deadline, self.stop = deadline, stop

    def tick(self) -> None:
        """Raise PointTimeout once the deadline has passed or stop is set (checked between compiled calls)."""
        if time.monotonic() > self.deadline or (self.stop is not None and self.stop.is_set()):
            raise PointTimeout()

    def _args(self, wide=False):
        """The engine's cfuncs: the model's flow and its exact derivatives (``wide``: with the parameter columns)."""
        return (*self.model.funcs, *(self.eng.wide_jac_funcs if wide else self.eng.jac_funcs))

    def section(self, y) -> np.ndarray:
        return self.model.section_point(y, self.eng.p)

    def full(self, x) -> np.ndarray:
        return self.model.full_state(x, self.eng.p)

    def settle(self, x0, steps) -> np.ndarray:
        """The section point after walking up to ``steps`` steps from x0 (x0 if not one step was walked)."""
        self.tick()
        e = self.eng
        y0 = self.full(x0)
        status, k, T, Y, MS, EV = e.walk(y0, steps)
        if k < 1:
            return x0
        return self.section(EV[EV.shape[0] - 1, L.EV_Y + self.model.n_state : L.EV_Y + 2 * self.model.n_state])

    def rebound(self, params, controller) -> "Solver":
        """The same solver (options, impact-parameter rule, model options) at other parameters."""
        e = self.eng
        ip = None if e.impact_params is e.params else e.impact_params
        o = e.opts
        eng = prepare(params, controller, impact_params=ip, t_max=o[L.O_TMAX], rtol=o[L.O_RTOL], atol=o[L.O_ATOL],
                      h_max=o[L.O_HMAX], min_alpha=float(e.c[L.C_MIN_ALPHA]), max_steps=int(o[L.O_MAXSTEPS]),
                      model_options=e.options)
        return Solver(eng, self.tol, self.max_iter, self.fd, self.scheme, self.halvings, self.deadline, self.stop)

    def step(self, x, m=None):
        """(engine status, P(x), DP, EV, DEV): one step with m derivative columns (default: dP/dx when exact)."""
        e, mod = self.eng, self.model
        d = mod.n_section
        if m is None:
            m = d if self.scheme == NW.EXACT else 0
        if m not in (0, d, d + e.p.size + e.c.size):  # the compiled step fills exactly these widths
            raise InputError(f"m={m!r} derivative columns: 0, {d} (dP/dx) or {d + e.p.size + e.c.size} (dP/d[x, p, c])")
        return NW.step_map_var(*self._args(m > mod.n_section), np.ascontiguousarray(x, float), e.p, e.c, e.opts,
                               mod.n_state, mod.n_aux, int(m))

    def jacobian(self, x, fd=None):
        """(status, DP(x)): exact (scheme "exact") or central differences with step fd."""
        e, m = self.eng, self.model
        scheme = NW.EXACT if self.scheme == NW.EXACT and fd is None else NW.CENTRAL
        outcome, wst, _, _, _, J, _ = NW.newton(*self._args(), np.ascontiguousarray(x, float), e.p, e.c, e.opts,
                                                m.n_state, m.n_aux, self.tol, self.max_iter,
                                                self.fd if fd is None else fd, scheme, self.halvings, True)
        return (L.WALKED if outcome == NW.CONVERGED else wst), J

    def failed(self, status, reason) -> Gait:
        return failed_gait(self.model, np.full(self.model.n_state, np.nan), status, reason)

    def newton_only(self, x0):
        """(converged, x): Newton alone, no multipliers or metrics (continuation steps)."""
        self.tick()
        outcome, wst, x, res, its, _, _ = self._newton(x0)
        return outcome == NW.CONVERGED, x

    def newton_outcome(self, x0):
        """(outcome, engine status of the last failed step, x, residual, DP): Newton alone (hybrid/newton.py codes)."""
        self.tick()
        outcome, wst, x, res, its, DP, _ = self._newton(x0)
        return outcome, wst, x, res, DP

    def with_halvings(self, halvings) -> "Solver":
        """The same solver with another step-halving rule (the search's fail-fast pass)."""
        return Solver(self.eng, self.tol, self.max_iter, self.fd, self.scheme, int(halvings), self.deadline, self.stop)

    def walk_from(self, x0, steps):
        """(section point where the walk ended, engine status, steps walked): up to ``steps`` steps from x0.

        The point is x0 when not one step was walked.
        """
        self.tick()
        status, k, T, Y, MS, EV = self.eng.walk(self.full(x0), steps)
        if k < 1:
            return x0, int(status), 0
        n = self.model.n_state
        return self.section(EV[EV.shape[0] - 1, L.EV_Y + n : L.EV_Y + 2 * n]), int(status), int(k)

    def _newton(self, x0):
        e, m = self.eng, self.model
        return NW.newton(*self._args(), np.ascontiguousarray(x0, float), e.p, e.c, e.opts, m.n_state, m.n_aux,
                         self.tol, self.max_iter, self.fd, self.scheme, self.halvings, False)

    def solve(self, x0, found_by="") -> Gait:
        self.tick()
        m = self.model
        outcome, wst, x, res, its, DP, EV = self._newton(x0)
        if outcome != NW.CONVERGED:
            why = NW.NEWTON_NAMES[outcome]
            if outcome == NW.STEP_FAILED or (outcome == NW.NO_PROGRESS and wst != L.WALKED):
                why = f"{why}: {m.status_name(wst)}"
            return failed_gait(m, self.full(x), why, f"Newton did not converge ({why}) after {its} iterations, "
                               f"residual {res:.3g}", res, its)
        return self.finish(x, its, found_by, DP, EV)

    def finish(self, x, its, found_by, DP=None, EV=None) -> Gait:
        """The gait at the converged section point x (DP, EV: Newton's exact Jacobian and events at x, if known)."""
        e, m = self.eng, self.model
        y0 = self.full(x)
        status = sj = L.WALKED
        if EV is None or (self.scheme == NW.EXACT and DP.shape[1] == 0):
            status, _, DP, EV, _ = self.step(x)
        J = DP
        if self.scheme != NW.EXACT:
            sj, J = self.jacobian(x)
        if sj != L.WALKED or status != L.WALKED:
            bad = m.status_name(sj if sj != L.WALKED else status)
            return failed_gait(m, y0, "step_failed: " + bad, "a probe of the converged state failed", math.inf, its)
        ev = events_of(m, EV)
        xn = self.section(ev.state_plus[-1])
        mult = np.linalg.eigvals(J).astype(complex)
        mult = mult[np.argsort(-np.abs(mult))]
        met = step_metrics(m, e.params, e.controller, e.impact_params, y0, ev)
        return Gait(y0, met["period"], met["step_length"], met["speed"], met["alpha"], met["energy_loss"], mult,
                    float(np.max(np.abs(xn - x))), True, "converged", met["com_advance"], met["energy_input"],
                    met["balance_residual"], J, int(its), "", met["pre_impact"], met["loss_fraction"],
                    met["heel_strike_loss"], met["knee_strike_loss"], m.name, found_by)


def solver(params, controller, *, impact_params=None, tol=1e-11, max_iter=40, fd_step=1e-6, rtol=1e-12, atol=1e-13,
           min_alpha=0.01, t_max=10.0, h_max=0.05, max_steps=MAX_STEPS_PER_PHASE, settle_steps=20,
           jacobian=None, halvings=11, model_options=None, point_timeout=None, deadline=math.inf, stop=None) -> Solver:
    """A validated :class:`Solver` (every problem with the options in one InputError).

    The solver stops (PointTimeout) at the earlier of ``deadline`` (a
    ``time.monotonic()`` value [s]) and ``point_timeout`` [s] from now, or
    once ``stop`` (a threading.Event) is set.
    """
    problems = newton_problems(tol, max_iter, fd_step, settle_steps, jacobian, halvings)
    problems += timeout_problems(point_timeout, deadline, stop)
    try:
        eng = prepare(params, controller, impact_params=impact_params, t_max=t_max, rtol=rtol, atol=atol, h_max=h_max,
                      min_alpha=min_alpha, max_steps=max_steps, model_options=model_options)
    except InputError as exc:  # one error listing the engine's and the search's problems
        if not problems or isinstance(exc, TypeError):
            raise
        raise InputError(f"{exc}; " + "; ".join(problems)) from None
    if problems:
        raise InputError("invalid gait-search options: " + "; ".join(problems))
    if jacobian is None:
        jacobian = "exact" if eng.model.variational else "forward"
    if jacobian == "exact" and not eng.model.variational:
        raise CapabilityError(f"the {eng.model.name} model has no exact derivatives: use jacobian='forward' or 'central'")
    if point_timeout is not None:
        deadline = min(deadline, time.monotonic() + float(point_timeout))
    return Solver(eng, float(tol), int(max_iter), float(fd_step), SCHEMES[jacobian], int(halvings), float(deadline), stop)


def section_point(slv: Solver, guess, name="guess") -> np.ndarray:
    """A guess (a Gait, a full state or a section point) as a section point."""
    m = slv.model
    if isinstance(guess, Gait):
        guess = guess.state
    arr = _checks.real_array(guess, name, f" (a state of shape ({m.n_state},) or a section point of shape ({m.n_section},))")
    if arr.ndim != 1 or arr.shape[0] not in (m.n_state, m.n_section):
        raise InputError(f"{name} must be a post-impact state of shape ({m.n_state},) [{', '.join(m.state_names)}] "
                         f"or a section point of shape ({m.n_section},); got shape {arr.shape}")
    _checks.finite(arr, name)
    return slv.section(arr) if arr.shape[0] == m.n_state else arr.copy()


def find_gait(params, controller, guess=None, *, impact_params=None, tol: float = 1e-11, max_iter: int = 40,
              fd_step: float = 1e-6, rtol: float = 1e-12, atol: float = 1e-13, min_alpha: float = 0.01,
              t_max: float = 10.0, h_max: float = 0.05, settle_steps: int = 20, jacobian: str | None = None,
              halvings: int = 11, max_steps: int = MAX_STEPS_PER_PHASE, search: str = "full",
              point_timeout: float | None = None, stop=None, sensitivities=False, prefer: str = "stable",
              period: int = 1, **model_options) -> Gait:
    """The period-``period`` gait of ``params`` (any registered model) under ``controller`` (Passive or UVPDW).

    ``period`` n > 1: Newton on P^n(x) = x with the chain of exact step
    Jacobians (analysis/periodic.py); the result carries the n states, the
    per-step periods, lengths and losses and the multipliers of P^n, and
    without a guess the search of analysis/periodic_gait.py (from the flip
    eigenvector, then by walking) replaces the one below.

    ``guess``: a post-impact state, a section point or a :class:`Gait`
    (continuation).  Without one, the search of analysis/search.py:
    Newton from the model's guesses; walking ``settle_steps`` steps from them
    first (a stable gait attracts); and (``search="full"``, the default; not
    with ``"guesses"``) continuation from the model's anchor walkers;
    ``search="walk"`` only walks from the guesses, then Newton (maps).  Never
    raises for a gait that is not found: the result has ``converged`` False
    and the reason.  ``jacobian``: "exact" (the step map's Jacobian from the
    variational equations and the saltation at each event,
    hybrid/variational.py; the default, None, for every model with exact
    derivatives, "forward" for one without) or a finite-difference scheme
    ("forward" or "central", relative step ``fd_step``); ``halvings`` the
    step-halving rule.  Model
    options (kneed: scuff_tol, allow_scuff) are keywords.

    Limits: ``max_steps`` integrator steps per phase (a longer phase fails
    with status "step_limit"); ``point_timeout`` [s] of wall-clock time for
    the whole search (None: no limit), checked in Python before each Newton
    attempt, walk or continuation step: past it the result has status
    "timeout" (``converged`` False), so a map records the point and carries
    on.  ``stop`` (a threading.Event, checked at the same places) ends the
    search early with status "stopped" (gait_map's Ctrl-C).  Every option
    is checked before any work (one InputError).

    ``sensitivities``: True (every parameter and controller field) or a list
    of field names fills ``Gait.sensitivities`` (analysis/sensitivity.py:
    implicit-function theorem on the fixed point, from the exact step).

    ``prefer``: "stable" (the default) or "unstable", the stability that ends
    the search from the guesses at once (the other kind is returned only when
    no guess leads to the preferred one, analysis/search.py); e.g. the short-
    period gait of the simplest walker, which coexists with the stable long-period one.
    """
    kw = dict(impact_params=impact_params, tol=tol, max_iter=max_iter, fd_step=fd_step, rtol=rtol, atol=atol,
              min_alpha=min_alpha, t_max=t_max, h_max=h_max, max_steps=max_steps, settle_steps=settle_steps,
              jacobian=jacobian, halvings=halvings, model_options=model_options)
    slv = check_find_options(params, controller, search=search, point_timeout=point_timeout, stop=stop,
                             prefer=prefer, **kw)
    kw.update(deadline=slv.deadline, stop=stop)  # every solver of the search shares the point's deadline
    names = _sensitivity_names(sensitivities)
    n = check_period(period)
    if n != 1 and names is not False:
        raise InputError("sensitivities are computed for period-1 gaits only; use period=1 or sensitivities=False")
    try:
        if n != 1:
            start = None if guess is None else section_point(slv, guess)
            return PG.solve_n(slv, start, n) if guess is not None else PG.search_n(
                slv, n, lambda: S.default_search(slv, int(settle_steps), search, kw, solver, prefer == "stable"))
        if guess is not None:
            g = slv.solve(section_point(slv, guess), "guess")
        else:
            g = S.default_search(slv, int(settle_steps), search, kw, solver, prefer == "stable")
        if names is not False and g.converged:
            g = dataclasses.replace(g, sensitivities=gait_sensitivities_of(slv, g, names))
        return g
    except PointTimeout:
        if stop is not None and stop.is_set():
            return failed_gait(slv.model, np.full(slv.model.n_state, np.nan), "stopped", "the search was stopped",
                               n_steps=n)
        return failed_gait(slv.model, np.full(slv.model.n_state, np.nan), "timeout",
                           f"no gait within point_timeout={point_timeout} s (the search was stopped)", n_steps=n)


def check_period(period) -> int:
    """period as an int in [1, 1024], or InputError."""
    if isinstance(period, bool) or not isinstance(period, (int, np.integer)) or not 1 <= period <= 1024:
        raise InputError(f"period={period!r} must be an integer number of steps in [1, 1024]")
    return int(period)


def _sensitivity_names(value):
    """False, None (all parameters) or a tuple of names, from find_gait's ``sensitivities``."""
    if value is False or value is None:
        return False
    if value is True:
        return None
    if isinstance(value, str) or not all(isinstance(v, str) for v in value):
        raise InputError(f"sensitivities={value!r} must be True, False or a list of parameter names")
    return tuple(value)


def gait_sensitivities(params, controller, gait, parameters=None, **kw):
    """d(gait quantities)/d(parameters) at a converged gait (analysis/sensitivity.py: Sensitivities).

    ``parameters``: field names of the parameters or the controller (default:
    all of them); keywords as for find_gait (the integration tolerances).
    """
    slv = solver(params, controller, **_split(kw))
    return gait_sensitivities_of(slv, gait, None if parameters is None else tuple(parameters))


def check_find_options(params, controller, *, search="full", sensitivities=False, prefer="stable", **kw) -> Solver:
    """Validate find_gait's options (InputError listing every problem) and return the bound solver.

    Keywords other than the solver's are model options.
    """
    if not isinstance(search, str) or search not in S.SEARCHES:
        raise InputError(f"search={search!r} must be one of {S.SEARCHES}")
    if not isinstance(prefer, str) or prefer not in S.PREFER:
        raise InputError(f"prefer={prefer!r} must be one of {S.PREFER}")
    _sensitivity_names(sensitivities)
    if "model_options" not in kw:
        kw = _split(kw)
    return solver(params, controller, **kw)


def floquet_multipliers(params, controller, state, fd_step=1e-6, jacobian=None, **kw) -> np.ndarray:
    """Eigenvalues of the step map's Jacobian at a post-impact state (by decreasing modulus).

    ``jacobian="exact"`` (the default, None, for a model with exact
    derivatives): the monodromy matrix from the variational equations
    (hybrid/variational.py); ``"central"`` or ``"forward"``: central
    differences of whole steps with the relative step ``fd_step``.
    """
    slv = solver(params, controller, fd_step=fd_step, jacobian=jacobian, **_split(kw))
    x = section_point(slv, state, "state")
    sj, J = slv.jacobian(x)
    if sj != L.WALKED:
        how = "" if slv.scheme == NW.EXACT else f" with fd_step={fd_step}"
        raise InputError(f"the step map fails near this state ({slv.model.status_name(sj)}){how}")
    mult = np.linalg.eigvals(J).astype(complex)
    return mult[np.argsort(-np.abs(mult))]


def step_map_full(params, controller, state, **kw):
    """P applied once to a post-impact state; returns (status name, next post-impact full state)."""
    slv = solver(params, controller, **_split(kw))
    x = section_point(slv, state, "state")
    st, xn, _, _, _ = slv.step(x, 0)
    return slv.model.status_name(st), slv.full(xn)


_SOLVER_KEYS = {"impact_params", "tol", "max_iter", "rtol", "atol", "min_alpha", "t_max", "h_max", "max_steps",
                "settle_steps", "jacobian", "halvings", "point_timeout", "deadline", "stop"}


def _split(kw) -> dict:
    """Solver keywords and the rest as model options (unknown names are refused by prepare)."""
    out = {k: v for k, v in kw.items() if k in _SOLVER_KEYS}
    out["model_options"] = {k: v for k, v in kw.items() if k not in _SOLVER_KEYS}
    return out
