"""The point-spoke rimless wheel's exact step map on slope terrain (closed form, no integrator).

Stance: the hub (mass M, inertia I about it) vaults over a point contact,
(I + M l^2) theta'' = M g l sin(theta), so energy gives

    w(theta)^2 = w0^2 + k (cos(theta0) - cos(theta)),    k = 2 M g l / (I + M l^2).

Step k starts just after the strike on ground k-1 (slope gamma_{k-1}) with
the stance spoke at theta0 = gamma_{k-1} - alpha from the vertical and ends
when the next spoke touches foothold k+1 at theta1 = gamma_k + alpha
(alpha = pi / n).  The strike keeps the angular momentum about the new
contact: w+ = c w-, c = (I + M l^2 cos(2 alpha)) / (I + M l^2) (cos(2 alpha)
for a hub point mass).  The step fails (the wheel rolls back) when the rate
reaches 0 on [theta0, theta1], i.e. when w0^2 + k (cos(theta0) - cos(theta_m)) <= 0
at theta_m = clip(0, theta0, theta1) (it cannot vault the vertical), or when
theta1 <= theta0 (the ground rises into the next spoke).

Reduced chain.  With s = w+^2 - k (1 - cos(theta0)), the squared rate at the
vertical, one step is s' = c^2 (s + k (1 - cos(gamma + alpha))) - k (1 - cos(gamma - alpha)),
and the next step fails when s' <= 0 and gamma - alpha <= 0: the fall is
decided by the slope just drawn, so the chain on s alone is exact up to the
corners theta1 < 0 (slopes below -alpha) and theta1 <= theta0 (slope drops
of more than 2 alpha), which the chain leaves out and the exact Monte Carlo
keeps (their probability is below 1e-6 per step for sigma <= 0.1 about
gamma0 >= 0).
"""

from __future__ import annotations

import math

import numpy as np
from scipy.special import ndtr

from semifoot_gen.errors import CapabilityError

kinds = ("slope",)  # the terrains this closed form covers


def constants(params) -> tuple[float, float, float]:
    """(alpha [rad], k [1/s^2], c [-]) of the point-spoke wheel (module docstring)."""
    if float(params.R) != 0.0:
        raise CapabilityError(f"the rimless wheel's closed-form step map needs point spokes (R=0); got R={params.R} m "
                              "(use the integrated step map)")
    a = math.pi / float(params.n)
    J = float(params.I) + float(params.M) * params.l ** 2
    k = 2.0 * params.M * params.g * params.l / J
    c = (params.I + params.M * params.l ** 2 * math.cos(2 * a)) / J
    return a, k, c


def fixed_point(params, gamma: float | None = None) -> float:
    """Post-strike rate w+ [rad/s] of the steady rolling on the constant slope gamma (default params.gamma)."""
    a, k, c = constants(params)
    g = float(params.gamma if gamma is None else gamma)
    w2 = c * c * k * (math.cos(g - a) - math.cos(g + a)) / (1.0 - c * c)
    return math.sqrt(w2) if w2 > 0 else math.nan


def step(params, w, gamma_prev, gamma):
    """(w+ of the next strike [rad/s], landed) of one exact step (arrays broadcast).

    w: post-strike rate on the ground of slope gamma_prev; gamma: the slope of the ground to the next foothold.
    Where not landed, the rate is NaN.
    """
    a, k, c = constants(params)
    w, gp, g = np.broadcast_arrays(np.asarray(w, float), np.asarray(gamma_prev, float), np.asarray(gamma, float))
    th0, th1 = gp - a, g + a
    thm = np.clip(0.0, th0, np.maximum(th0, th1))
    w2 = w * w
    landed = (th1 > th0) & (w2 + k * (np.cos(th0) - np.cos(thm)) > 0) & (w > 0)
    wm2 = w2 + k * (np.cos(th0) - np.cos(th1))
    out = np.where(landed, c * np.sqrt(np.where(landed, wm2, 0.0)), np.nan)
    return out, landed


def walk(params, w0, gamma_prev0, slopes):
    """Steps completed (landings) of one exact walk from w0 on gamma_prev0 over the given slopes."""
    w, gp = float(w0), float(gamma_prev0)
    for i, g in enumerate(np.asarray(slopes, float)):
        wn, ok = step(params, w, gp, g)
        if not ok:
            return i
        w, gp = float(wn), float(g)
    return len(slopes)


def monte_carlo(params, terrain, runs: int, max_steps: int, rng) -> tuple[np.ndarray, np.ndarray]:
    """(steps completed per run, censored per run) of ``runs`` exact walks from the fixed point at the mean slope.

    Each run draws gamma_k ~ N(mean, sigma^2) per step; a run still walking after
    max_steps is censored (its count is max_steps).
    """
    g0 = terrain.mean_of(params)
    w = np.full(runs, fixed_point(params, g0))
    gp = np.full(runs, g0)
    steps = np.zeros(runs, np.int64)
    alive = np.ones(runs, bool) & np.isfinite(w)
    idx = np.flatnonzero(alive)
    for _ in range(int(max_steps)):
        if idx.size == 0:
            break
        g = g0 + terrain.sigma * rng.standard_normal(idx.size)
        wn, ok = step(params, w[idx], gp[idx], g)
        steps[idx[ok]] += 1
        w[idx], gp[idx] = wn, g
        idx = idx[ok]
    censored = np.zeros(runs, bool)
    censored[idx] = True
    return steps, censored


class ReducedChain:
    """The exact Markov chain on s (module docstring) for ``analysis/mfpt.py``: one layer, one coordinate.

    ``transitions(s)`` -> (targets (N, q, 1), weights (N, q), landings (N,)):
    the images s' of the quadrature nodes over the surviving slopes and their
    probabilities (summing to the survival probability; the fall mass is the
    exact normal tail beyond the slope at which s' = 0).
    """

    names = ("s",)
    units = ("rad^2/s^2",)
    n_layers = 1
    default_mesh = (100, 200, 400)

    def __init__(self, params, terrain, nodes: int = 48):
        self.params, self.terrain, self.q = params, terrain, int(nodes)
        self.a, self.k, self.c = constants(params)
        self.g0, self.sigma = terrain.mean_of(params), float(terrain.sigma)
        if not self.sigma > 0:
            raise CapabilityError("the Markov chain needs sigma > 0 (a deterministic ground never falls from a stable gait)")
        w = fixed_point(params, self.g0)
        self.start = np.array([w * w - self.k * (1 - math.cos(self.g0 - self.a))])
        zmax = 8.0
        gmax = self.g0 + zmax * self.sigma
        # the largest reachable s: the fixed point of the map at the steepest slope considered
        top = (self.c ** 2 * self.k * (1 - math.cos(gmax + self.a)) - self.k * (1 - math.cos(gmax - self.a)))
        hi = max(top / (1 - self.c ** 2), float(self.start[0]))
        self.lo, self.hi = np.array([0.0]), np.array([hi])
        self.zmax = zmax

    def mesh(self, n: int):
        from semifoot_gen.analysis.markov import Mesh

        return Mesh(self.lo, self.hi, (int(n),), 1)

    def image(self, s, g):
        a, k, c = self.a, self.k, self.c
        return c * c * (s + k * (1 - np.cos(g + a))) - k * (1 - np.cos(g - a))

    def threshold(self, s):
        """The slope gamma_c(s) [rad] below which the next step fails (-inf when none in range)."""
        lo = np.full(s.shape, self.g0 - self.zmax * self.sigma)
        hi = np.full(s.shape, self.a)
        none = self.image(s, lo) > 0
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            up = self.image(s, mid) > 0
            hi = np.where(up, mid, hi)
            lo = np.where(up, lo, mid)
        return np.where(none, -np.inf, hi)

    def start_transition(self):
        """The images of the start state (the fixed point's s), as one state's row."""
        t, _, w, b = self.transitions(self.start[None, :], np.zeros(1, np.int64))
        if not (self.start[0] > 0 or self.g0 - self.a > 0):  # the fixed point cannot vault: 0 steps
            return t[0], np.zeros(t.shape[1], np.int64), np.zeros_like(w[0]), 0.0
        return t[0], np.zeros(t.shape[1], np.int64), w[0], float(b[0])

    def transitions(self, states, layers=None):
        s = np.asarray(states, float)[:, 0]
        zc = (self.threshold(s) - self.g0) / self.sigma
        zc = np.maximum(zc, -self.zmax)
        t, w = np.polynomial.legendre.leggauss(self.q)
        half = 0.5 * (self.zmax - zc)
        z = zc[:, None] + half[:, None] * (t[None, :] + 1.0)
        wz = half[:, None] * w[None, :] * np.exp(-0.5 * z * z) / math.sqrt(2 * math.pi)
        surv = ndtr(self.zmax) - ndtr(zc)
        wz *= (surv / np.maximum(wz.sum(axis=1), 1e-300))[:, None]
        targets = self.image(s[:, None], self.g0 + self.sigma * z)
        return targets[:, :, None], np.zeros(targets.shape, np.int64), wz, np.ones(s.size)
