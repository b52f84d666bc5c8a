"""Stochastic terrain: one ground disturbance per step, for any registered model.

Two kinds (:class:`Terrain`):

``slope``   the ground from foothold k to foothold k+1 has slope gamma_k [rad]
            (step k walks on it and lands on it).  The engine's slope slots
            (every entry of the engine vector that is the parameter ``gamma``)
            are set to gamma_k for step k; the full state (angles from the
            vertical) carries over unchanged at the impact that starts it.
            For point contacts this is exact.  For a rolling foot the planes
            meet under the landing foot: at the impact that ends step k-1 the
            foot touches plane k-1; plane k is the line of slope gamma_k
            tangent to the same sole, so the two are tangents of one sole arc
            and meet R tan(|gamma_k - gamma_{k-1}| / 2) from either contact
            point.  The walker's configuration and velocities do not jump; the
            contact point moves along the sole by the slope change.
            Limitation: the clearance of the trailing foot is measured
            against the new plane also behind the stance foothold (where the
            real ground is the old plane), so a model that checks scuffing
            (a walker with knees here) sees its trailing foot under a steeper new plane
            at the start of the step and stops with "foot_scuffs".
``height``  foothold k+1 is raised by h_k [m] above foothold k, along the
            ground's normal (the stance frame's Z; vertical on level ground).
            The model's guard becomes the landing contact's clearance minus
            h_k (exact for every foot); a model declares this by its
            ``foothold_height`` capability (the option it reads and the state
            map of a post-impact section point over a height step).

Disturbances are i.i.d. normal, N(mean, sigma^2): ``mean`` None means the
parameters' own slope (slope terrain) or 0 (height terrain).  Draws come from
``numpy.random.default_rng(seed)``: the same seed gives the same ground.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from semifoot_gen.errors import CapabilityError, InputError

KINDS = ("slope", "height")
UNITS = {"slope": "rad", "height": "m"}


@dataclasses.dataclass(frozen=True)
class Terrain:
    """i.i.d. normal ground disturbances, one per step.

    kind    "slope" (gamma_k [rad]) or "height" (h_k [m]), see the module docstring
    sigma   standard deviation [rad or m], >= 0 (0: deterministic ground at the mean)
    mean    mean [rad or m]; None: the parameters' gamma (slope) or 0 (height)
    """

    kind: str
    sigma: float
    mean: float | None = None

    def __post_init__(self):
        problems = []
        if self.kind not in KINDS:
            problems.append(f"kind={self.kind!r} must be one of {', '.join(KINDS)}")
        if not (_real(self.sigma) and math.isfinite(self.sigma) and self.sigma >= 0):
            problems.append(f"sigma={self.sigma!r} must be a finite real >= 0")
        if self.mean is not None and not (_real(self.mean) and math.isfinite(self.mean)):
            problems.append(f"mean={self.mean!r} must be a finite real or None")
        if problems:
            raise InputError("invalid terrain: " + "; ".join(problems))

    def mean_of(self, params) -> float:
        """The mean disturbance for these parameters [rad or m]."""
        if self.mean is not None:
            return float(self.mean)
        return float(params.gamma) if self.kind == "slope" else 0.0

    def sample(self, params, n: int, seed=None) -> np.ndarray:
        """n draws (reproducible for a given seed)."""
        rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
        return self.mean_of(params) + self.sigma * rng.standard_normal(int(n))

    def hermite(self, params, n: int) -> tuple[np.ndarray, np.ndarray]:
        """(nodes, weights) of n-point Gauss-Hermite quadrature for this normal (weights sum to 1)."""
        z, w = np.polynomial.hermite_e.hermegauss(int(n))
        return self.mean_of(params) + self.sigma * z, w / w.sum()

    def quantiles(self, params, n: int) -> tuple[np.ndarray, np.ndarray]:
        """(nodes, weights) of n equal-probability cells of this normal: node i at the CDF midpoint (i + 1/2) / n.

        Node i stands for the disturbances of its CDF cell [i/n, (i+1)/n] (weight 1/n): the midpoint rule in
        probability, whose cell edges are where a landing boundary's mass is split (analysis/terrain_chain.py).
        """
        from scipy.special import ndtri

        n = int(n)
        return self.mean_of(params) + self.sigma * ndtri((np.arange(n) + 0.5) / n), np.full(n, 1.0 / n)

    def describe(self) -> str:
        unit = UNITS[self.kind]
        mean = "the slope of the parameters" if self.mean is None and self.kind == "slope" else f"{self.mean or 0.0:g} {unit}"
        return f"{self.kind} terrain N({mean}, ({self.sigma:g} {unit})^2)"


def slope_terrain(sigma: float, mean: float | None = None) -> Terrain:
    """Slope terrain: step k's ground has slope gamma_k ~ N(mean, sigma^2) [rad] (mean None: params.gamma)."""
    return Terrain("slope", sigma, mean)


def height_terrain(sigma: float, mean: float = 0.0) -> Terrain:
    """Height terrain: foothold k+1 is raised by h_k ~ N(mean, sigma^2) [m] above foothold k."""
    return Terrain("height", sigma, mean)


def _real(v) -> bool:
    return isinstance(v, (int, float, np.floating, np.integer)) and not isinstance(v, bool)


def check_terrain(terrain) -> Terrain:
    if not isinstance(terrain, Terrain):
        raise InputError(f"terrain must be a Terrain (slope_terrain(...), height_terrain(...)); got {type(terrain).__name__}")
    return terrain


class Ground:
    """The engine vectors of one validated engine on a per-step ground (what the walk loop reads).

    ``vectors(delta)`` -> (p, c) for a step whose disturbance is delta (a slope
    [rad] or a foothold height [m]); ``full(x, delta_prev)`` -> the full state
    of the section point x of a walker that stands on the ground of the
    previous step's disturbance.
    """

    def __init__(self, eng, kind: str):
        self.eng, self.model, self.kind = eng, eng.model, kind
        model = eng.model
        if kind == "slope":
            if "gamma" not in model.kernels.PARAM_FIELDS:
                raise CapabilityError(f"the {model.name} model has no slope parameter gamma (slope terrain)")
            self.slots = _gamma_slots(eng)
            self.c_slot = None
            self.section_at = None
        else:
            cap = model.capability("foothold_height")
            names = [o.name for o in model.options]
            self.c_slot = 4 + names.index(cap.option)  # layout.C_MODEL + the option's index
            self.section_at = cap.full_state
            self.slots = None

    def vectors(self, delta: float):
        p, c = self.eng.p, self.eng.c
        if self.kind == "slope":
            p = p.copy()
            p[self.slots] = float(delta)
        else:
            c = c.copy()
            c[self.c_slot] = float(delta)
        return p, c

    def full(self, x, delta_prev: float) -> np.ndarray:
        """The full state at the section point x on the ground that the last step's disturbance left."""
        p, _ = self.vectors(delta_prev)
        if self.kind == "slope":
            return self.model.full_state(x, p)
        return np.asarray(self.section_at(np.asarray(x, float), float(delta_prev), p), float)

    def section(self, y, delta: float) -> np.ndarray:
        p, _ = self.vectors(delta)
        return self.model.section_point(y, p)


def _gamma_slots(eng) -> np.ndarray:
    """Indices of the engine vector that are the slope gamma (its own and the impact parameters' copies)."""
    model, params, ip = eng.model, eng.params, eng.impact_params
    g = float(params.gamma)
    shift = 0.0625 if abs(g) < 0.5 else -0.0625
    p0 = model.engine_vector(params, ip)
    p1 = model.engine_vector(params.replace(gamma=g + shift), ip.replace(gamma=float(ip.gamma) + shift))
    slots = np.flatnonzero(p0 != p1)
    if slots.size == 0 or not np.allclose(p1[slots] - p0[slots], shift, rtol=0, atol=1e-15):
        raise CapabilityError(f"the {model.name} model's engine vector is not linear in gamma (slope terrain)")
    return slots


def walk_terrain(eng, kind: str, y0, disturbances, record: bool = False):
    """Walk len(disturbances) steps of eng from the full state y0, step k on the ground of disturbances[k].

    Returns (status, steps, T, Y, MS, EV) like ``Engine.walk`` (times, step indices and events run on
    across steps).
    """
    from semifoot_gen.hybrid import layout as L
    from semifoot_gen.hybrid import loop as LP
    from semifoot_gen.hybrid import variational as V

    ground = Ground(eng, kind)
    n = eng.model.n_state
    y = np.asarray(y0, float).copy()
    Ts, Ys, Ms, Es = [], [], [], []
    t0, status, k = 0.0, L.WALKED, 0
    for k_step, delta in enumerate(disturbances):
        p, c = ground.vectors(delta)
        out = LP.walk(*eng.funcs, V.NULL_FLOW_JAC, V.NULL_JUMP_JAC, y, np.zeros((n, 0)), 0, p, c, 1, eng.opts,
                      eng.model.n_aux, bool(record))
        status, done, T, Y, MS, EV = out[:6]
        MS = MS.copy()
        MS[:, 1] += k_step
        EV = EV.copy()
        EV[:, L.EV_T] += t0
        EV[:, L.EV_STEP] += k_step
        last = k_step + 1 == len(disturbances)
        keep = T.size if (last or status != L.WALKED) else max(T.size - 1, 0)  # the next step repeats its start
        Ts.append(T[:keep] + t0), Ys.append(Y[:keep]), Ms.append(MS[:keep]), Es.append(EV)
        k = k_step + int(done)
        if status != L.WALKED:
            break
        y = EV[-1, L.EV_Y + n : L.EV_Y + 2 * n].copy()
        t0 = float(EV[-1, L.EV_T])
    cat = lambda parts, shape: np.concatenate(parts) if parts else np.empty(shape)
    return (status, k, cat(Ts, (0,)), cat(Ys, (0, n)), cat(Ms, (0, 2)).astype(np.int64),
            cat(Es, (0, L.EV_Y + 2 * n + eng.model.n_aux)))


def disturbance_sequence(terrain, params, steps, seed=None, disturbances=None) -> np.ndarray:
    """The per-step disturbances of a terrain walk: the given sequence, or steps draws of ``terrain``."""
    if disturbances is not None:
        d = np.asarray(disturbances, float).ravel()
        if d.size != steps or not np.all(np.isfinite(d)):
            raise InputError(f"disturbances must be {steps} finite values (one per step); got {d.size}")
        return d
    return terrain.sample(params, steps, seed)
