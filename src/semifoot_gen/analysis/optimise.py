"""Foot-shape optimisation over a model's foot family (its ``foot_shape``; convex: e, rho0, rho1, rho2, psi_toe).

    from semifoot_gen import ConvexFootParams, optimise_foot
    opt = optimise_foot("sigma1", ConvexFootParams(rho0=0.4), bounds={"e": (-0.1, 0.1)}, alpha=0.2)
    opt.x, opt.value, opt.paper_value, opt.n_evaluations

Objectives (all minimised; ``value`` is reported in the objective's own sign):

* ``sigma1``: the largest singular value of N at the half inter-leg angle ``alpha`` [kg m^2];
* ``loss_per_metre``: heel-strike loss per metre of the UVPDW gait at virtual slope ``phi`` [J/m];
* ``speed``: the UVPDW gait's speed at ``phi`` [m/s] (maximised);
* ``slope_range``: the width [rad] of the range of slopes gamma (grid ``gammas``) with a stable
  passive gait (maximised);
* ``gsn``: the gait sensitivity norm of the UVPDW gait at ``phi`` (minimised), ``mfpt``: its mean
  first-passage time [steps] on stochastic terrain (maximised), ``basin``: its basin area on a fixed
  slice of the section (maximised).  Their gait is continued from the start's gait along the segment
  to each shape, so the objective is a function of the shape alone; options ``robust`` and the
  absence of exact shape gradients: analysis/optimise_robust.py.

The search is scipy.optimize.differential_evolution: derivative-free (the gait
objectives come from Newton solves and are not smooth where a gait family
ends), global over the box, deterministic for a given ``seed``, and it takes
a failed gait as a penalty value (recorded in ``failures``, never fatal).
Its budget is ``(maxiter + 1) * popsize * len(bounds)`` evaluations; the
defaults keep a search to seconds (sigma1) or about a minute (gaits).  The
gait objectives (speed, loss_per_metre) are then polished by L-BFGS-B with
their exact gradients: the gait's parameter sensitivities
(analysis/sensitivity.py; ``gradient_polish=False`` skips it).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from semifoot_gen.errors import InputError, ParameterError

OBJECTIVES = ("sigma1", "loss_per_metre", "speed", "slope_range", "gsn", "mfpt", "basin")
MAXIMISED = ("speed", "slope_range", "mfpt", "basin")
PENALTY = 1e6  # objective value of a failed gait (minimisation sign)


@dataclasses.dataclass(frozen=True)
class FootOptimum:
    """Result of :func:`optimise_foot`."""

    objective: str
    x: dict  # the optimal shape values {field: value} (SI units)
    value: float  # the objective at the optimum (its own sign: speed and slope_range are maxima)
    paper_value: float  # the objective at the paper's foot (e = rho1 = rho2 = 0, unbounded sole, same rho0)
    params: object  # the optimal parameters
    paper_params: object
    n_evaluations: int
    failures: list  # [(shape dict, reason)] of evaluations whose gait was not found
    settings: dict  # alpha, phi, gammas, maxiter, popsize, seed


def _bounds_problems(params, bounds, fields) -> list[str]:
    problems = []
    if not isinstance(bounds, dict) or not bounds:
        return [f"bounds must be a non-empty dict {{field: (lo, hi)}} over {', '.join(fields)}; got {bounds!r}"]
    for name, b in bounds.items():
        if name not in fields:
            problems.append(f"cannot vary {name!r} (shape fields: {', '.join(fields)})")
            continue
        try:
            lo, hi = (float(v) for v in b)
        except (TypeError, ValueError):
            problems.append(f"bounds[{name!r}] must be (lo, hi); got {b!r}")
            continue
        if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
            problems.append(f"bounds[{name!r}] = ({lo}, {hi}) must be finite with lo < hi")
    return problems


class _Evaluator:
    """The objective as a function of the shape vector, counting evaluations and recording failures."""

    def __init__(self, objective, params, names, alpha, phi, gammas, find_kw, shape_gaits=None):
        self.objective, self.params, self.names = objective, params, names
        self.alpha, self.phi, self.gammas, self.find_kw = alpha, phi, gammas, find_kw
        self.n = 0
        self.failures = []
        self.guess = None
        self.shape_gaits = shape_gaits  # optimise_robust.ShapeGaits for the robust objectives

    def shape(self, x) -> dict:
        return {n: float(v) for n, v in zip(self.names, x)}

    def __call__(self, x) -> float:
        self.n += 1
        s = self.shape(x)
        try:
            q = self.params.replace(**s)
        except ParameterError as exc:
            self.failures.append((s, f"invalid foot: {exc}"))
            return PENALTY
        v, why = self.value(q)
        if why is None and not math.isfinite(v):
            why = "no heel-strike configuration (objective not finite)"
        if why is not None:
            self.failures.append((s, why))
            return PENALTY
        return -v if self.objective in MAXIMISED else v

    def value(self, q):
        """(objective value in its own sign, None) or (nan, reason)."""
        from semifoot_gen import UVPDW, find_gait, impact_singular_values

        if self.objective == "sigma1":
            return impact_singular_values(q, self.alpha)[0], None
        if self.objective == "slope_range":
            return self._slope_range(q)
        if self.shape_gaits is not None:
            return self._robust(q)
        ctrl = UVPDW(phi=self.phi)
        q = q.replace(gamma=0.0)
        g = find_gait(q, ctrl, guess=self.guess, **self.find_kw) if self.guess is not None else None
        if g is None or not g.converged:
            g = find_gait(q, ctrl, **self.find_kw)
        if not g.converged:
            return math.nan, g.reason
        self.guess = g
        if self.objective == "speed":
            return g.speed, None
        return g.heel_strike_loss / g.step_length, None

    def value_and_gradient(self, x):
        """(objective, d objective/d shape) in the minimisation sign, from the gait's sensitivities."""
        from semifoot_gen import UVPDW, find_gait

        self.n += 1
        s = self.shape(x)
        try:
            q = self.params.replace(**s).replace(gamma=0.0)
        except ParameterError as exc:
            self.failures.append((s, f"invalid foot: {exc}"))
            return PENALTY, np.zeros(len(self.names))
        g = find_gait(q, UVPDW(phi=self.phi), guess=self.guess, sensitivities=self.names, **self.find_kw)
        if not g.converged:
            self.failures.append((s, g.reason))
            return PENALTY, np.zeros(len(self.names))
        self.guess = g
        S = g.sensitivities
        if self.objective == "speed":
            return -g.speed, -np.array(S.speed)
        L, d = g.heel_strike_loss, g.step_length
        return L / d, (np.array(S.heel_strike_loss) * d - L * np.array(S.step_length)) / d**2

    def _robust(self, q):
        from semifoot_gen.analysis.optimise_robust import robust_value

        from semifoot_gen.analysis.optimise_robust import ShapeGaits

        sg = self.shape_gaits
        if q.replace(gamma=0.0, **{n: getattr(sg.params, n) for n in self.names}) != sg.params:
            # another walker off the search's segments (the paper's foot, when the start's other fields differ)
            sg = ShapeGaits(q, self.names, sg.widths, sg.phi, sg.opts, sg.find_kw)
        q, g, why = sg.gait([float(getattr(q, n)) for n in self.names])
        if why is not None:
            return math.nan, why
        return robust_value(self.objective, q, sg.controller(), g, sg.opts)

    def _slope_range(self, q):
        from semifoot_gen import Passive, find_gait

        stable, guess = [], None
        for gam in self.gammas:
            qq = q.replace(gamma=float(gam))
            g = find_gait(qq, Passive(), guess=guess, **self.find_kw) if guess is not None else None
            if g is None or not g.converged:
                g = find_gait(qq, Passive(), search="guesses", **self.find_kw)
            guess = g if g.converged else None
            stable.append(bool(g.converged and g.stable))
        if not any(stable):
            return math.nan, "no stable passive gait on the slope grid"
        idx = np.flatnonzero(stable)
        return float(self.gammas[idx[-1]] - self.gammas[idx[0]]), None


def foot_shape(params) -> tuple:
    """(the FootShape of the params' model, problems); params None: the first registered model with one."""
    from semifoot_gen.models import registry

    if params is None:
        names = registry.with_capability("foot_shape")
        if not names:
            return None, ["no registered model has a foot shape to search"]
        return registry.model_named(names[0]).capability("foot_shape"), []
    try:
        model = registry.model_of(params)
    except TypeError as exc:
        return None, [str(exc)]
    if "foot_shape" not in model.capabilities:
        have = ", ".join(registry.with_capability("foot_shape")) or "none"
        return None, [f"optimise_foot searches a foot shape: the {model.name} model has none (models with one: {have})"]
    return model.capability("foot_shape"), []


def optimise_foot(objective: str, params=None, bounds=None, *, alpha: float = 0.2, phi: float = 0.01,
                  gammas=None, maxiter: int = 6, popsize: int = 5, seed: int = 0, gradient_polish: bool = True,
                  robust=None, **find_kw) -> FootOptimum:
    """Search a model's foot family for the best foot under ``objective`` (see the module docstring).

    params: the parameters of a model with a foot shape (default: that model's own start, for the convex
    feet Table I with rho0 = 0.4 m); bounds: {field: (lo, hi)}
    over e [m], rho0 [m], rho1 [m/rad], rho2 [m/rad^2], psi_toe [rad] (default e in
    [-0.1, 0.1] m); alpha [rad] for sigma1; phi [rad] for the UVPDW objectives;
    gammas [rad] the slope grid of slope_range (default 0.5 to 8 degrees, 8 points); robust: the
    options of the gsn, mfpt and basin objectives (analysis/optimise_robust.py: DEFAULTS).
    Keywords go to find_gait.  Raises InputError listing every bad input.
    """
    from scipy.optimize import differential_evolution

    shape, problems = foot_shape(params)
    params = shape.default_params() if params is None and shape is not None else params
    bounds = {"e": (-0.1, 0.1)} if bounds is None else bounds
    if objective not in OBJECTIVES:
        problems.append(f"objective {objective!r} is not one of {', '.join(OBJECTIVES)}")
    if shape is not None:
        problems += _bounds_problems(params, bounds, shape.fields)
    if not (0.0 < alpha < math.pi / 2):
        problems.append(f"alpha={alpha} must lie in (0, pi/2) rad")
    if not (0.0 < phi < math.pi / 4):
        problems.append(f"phi={phi} must lie in (0, pi/4) rad")
    for name, v in (("maxiter", maxiter), ("popsize", popsize)):
        if not (isinstance(v, int) and v >= 1):
            problems.append(f"{name}={v!r} must be an integer >= 1")
    if problems:
        raise InputError("; ".join(problems))
    gammas = np.radians(np.linspace(0.5, 8.0, 8)) if gammas is None else np.asarray(gammas, dtype=float)
    names = list(bounds)
    ev = _Evaluator(objective, params, names, alpha, phi, gammas, find_kw, _shape_gaits(objective, params, bounds, phi,
                                                                                       robust, find_kw))
    res = differential_evolution(ev, [tuple(map(float, bounds[n])) for n in names], maxiter=maxiter, popsize=popsize,
                                 seed=seed, polish=objective == "sigma1", tol=1e-8, updating="immediate")
    if gradient_polish and objective in ("speed", "loss_per_metre") and res.fun < PENALTY:
        res = _polish(ev, res, [tuple(map(float, bounds[n])) for n in names])
    x = ev.shape(res.x)
    best = params.replace(**x)
    paper = shape.paper_foot(params)
    n = ev.n
    pv, why = ev.value(paper)
    value = -res.fun if objective in MAXIMISED else res.fun
    if res.fun >= PENALTY:
        value = math.nan
    settings = dict(alpha=alpha, phi=phi, gammas=gammas.tolist(), maxiter=maxiter, popsize=popsize, seed=seed)
    if ev.shape_gaits is not None:
        settings["robust"] = ev.shape_gaits.opts
    return FootOptimum(objective, x, float(value), float(pv) if why is None else math.nan, best, paper, n,
                       ev.failures, settings)


def _shape_gaits(objective, params, bounds, phi, robust, find_kw):
    """The ShapeGaits of a robust objective (None for the others); InputError for bad ``robust`` options."""
    from semifoot_gen.analysis.optimise_robust import ROBUST, ShapeGaits, robust_options

    if objective not in ROBUST:
        if robust is not None:
            raise InputError(f"robust options apply to the objectives {', '.join(ROBUST)}, not {objective!r}")
        return None
    widths = [float(bounds[n][1]) - float(bounds[n][0]) for n in bounds]
    return ShapeGaits(params, list(bounds), widths, phi, robust_options(robust), find_kw)


def _polish(ev, res, box):
    """L-BFGS-B from the evolution's best point with the exact gradient; keeps the better of the two."""
    from scipy.optimize import minimize

    ev.guess = None
    pol = minimize(ev.value_and_gradient, res.x, jac=True, method="L-BFGS-B", bounds=box,
                   options=dict(maxiter=30, ftol=1e-12, gtol=1e-10))
    return pol if pol.fun < res.fun else res
