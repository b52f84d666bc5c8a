"""The absorbing Markov chain of a walker on stochastic terrain, on a mesh (Byl and Tedrake 2009).

A chain problem (``analysis/mfpt.py`` builds one) has states z = (layer, x):
``x`` a point of a box ``lo``..``hi`` (D coordinates), meshed by a regular grid
with multilinear (hat-function) interpolation, and ``layer`` one of L discrete
values (the previous step's disturbance node; one layer for a reduced chain).
``transitions(states, layers)`` gives for each state q images (x', layer'),
their probabilities (the mass of the disturbance that lands and survives
there; the rest falls) and the expected number of steps completed in the
transition.  Images outside the box are clipped to it (the box is built to
hold the reachable part of the section).

The MFPT m solves m = b + Q m (Q the surviving part of the transition
matrix, b the expected steps of one transition): m(z) is the expected number
of steps completed from z before the fall.  lambda_2, the largest eigenvalue of
Q (the second of the full chain, whose first is the fall state's 1), gives the
MFPT from the quasi-stationary distribution, 1 / (1 - lambda_2).
"""

from __future__ import annotations

import dataclasses
import itertools

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla


@dataclasses.dataclass(frozen=True)
class Mesh:
    """A regular grid on [lo, hi] (D axes) times L layers; state index = layer * n_grid + flat grid index."""

    lo: np.ndarray
    hi: np.ndarray
    shape: tuple
    layers: int = 1

    @property
    def axes(self) -> list:
        return [np.linspace(a, b, n) for a, b, n in zip(self.lo, self.hi, self.shape)]

    @property
    def n_grid(self) -> int:
        return int(np.prod(self.shape))

    @property
    def size(self) -> int:
        return self.n_grid * self.layers

    def points(self) -> np.ndarray:
        """(n_grid, D) grid points, C order."""
        g = np.meshgrid(*self.axes, indexing="ij")
        return np.stack([a.ravel() for a in g], axis=1)

    def states(self):
        """(points (size, D), layers (size,)) of every state, in state-index order."""
        return np.tile(self.points(), (self.layers, 1)), np.repeat(np.arange(self.layers), self.n_grid)

    def hat(self, x: np.ndarray, layers=None):
        """(state indices (N, 2^D), weights (N, 2^D)) of the multilinear interpolation at x (N, D) in ``layers``."""
        idx, w = self._hat(x)
        if layers is not None:
            idx = idx + (np.asarray(layers, np.int64) * self.n_grid)[:, None]
        return idx, w

    def _hat(self, x: np.ndarray):
        """(indices (N, 2^D), weights (N, 2^D)) of the multilinear interpolation at points x (N, D), clipped."""
        D = len(self.shape)
        x = np.asarray(x, float)
        base, frac = [], []
        for d in range(D):
            n = self.shape[d]
            if n == 1:
                base.append(np.zeros(x.shape[0], np.int64)), frac.append(np.zeros(x.shape[0]))
                continue
            u = (np.clip(x[:, d], self.lo[d], self.hi[d]) - self.lo[d]) / (self.hi[d] - self.lo[d]) * (n - 1)
            i = np.minimum(np.floor(u).astype(np.int64), n - 2)
            base.append(i), frac.append(u - i)
        strides = np.cumprod((1,) + tuple(self.shape[::-1]))[:-1][::-1]
        idx, wts = [], []
        for corner in itertools.product((0, 1), repeat=D):
            k = np.zeros(x.shape[0], np.int64)
            w = np.ones(x.shape[0])
            for d, c in enumerate(corner):
                k += (base[d] + c) * strides[d]
                w *= frac[d] if c else (1.0 - frac[d])
            idx.append(k), wts.append(w)
        return np.stack(idx, axis=1), np.stack(wts, axis=1)


class PointMesh:
    """Cells of the reachable set: given points per layer (Voronoi cells, nearest point in scaled coordinates).

    ``layer_points[j]`` (n_j, D) are the cell centres of layer j; ``scale`` (D,) the coordinate scales the
    distances are measured in.  State index = offset of the layer + row.
    """

    def __init__(self, layer_points, scale):
        from scipy.spatial import cKDTree

        self.layer_points = [np.asarray(p, float) for p in layer_points]
        self.scale = np.asarray(scale, float)
        self.offsets = np.concatenate([[0], np.cumsum([p.shape[0] for p in self.layer_points])]).astype(np.int64)
        self.trees = [cKDTree(p / self.scale) if p.shape[0] else None for p in self.layer_points]
        self.layers = len(self.layer_points)

    @property
    def size(self) -> int:
        return int(self.offsets[-1])

    def states(self):
        pts = np.concatenate(self.layer_points)
        lay = np.repeat(np.arange(self.layers), np.diff(self.offsets))
        return pts, lay

    def hat(self, x, layers):
        x = np.asarray(x, float)
        layers = np.asarray(layers, np.int64)
        idx = np.zeros(x.shape[0], np.int64)
        w = np.zeros(x.shape[0])
        for j in range(self.layers):
            sel = np.flatnonzero(layers == j)
            if sel.size and self.trees[j] is not None:
                _, k = self.trees[j].query(x[sel] / self.scale)
                idx[sel], w[sel] = self.offsets[j] + k, 1.0
        return idx[:, None], w[:, None]


@dataclasses.dataclass(frozen=True)
class ChainSolution:
    """What one mesh gives: m at every state, lambda_2, the quasi-stationary distribution."""

    mesh: object  # Mesh or PointMesh
    m: np.ndarray  # (size,) expected steps before the fall from each state
    lambda2: float
    qsd: np.ndarray  # (size,) the quasi-stationary distribution over the states (sums to 1)
    evaluations: int  # step-map evaluations that built Q

    @property
    def mfpt_metastable(self) -> float:
        return 1.0 / (1.0 - self.lambda2) if self.lambda2 < 1 else np.inf

    def value(self, targets, layers, weights, b) -> float:
        """b + sum_q w_q m(target_q): m after one transition from a state given by its images."""
        idx, wts = self.mesh.hat(targets, layers)
        return float(b + np.sum(np.asarray(weights)[:, None] * wts * self.m[idx]))


def assemble(mesh, targets, layers, weights) -> sp.csr_matrix:
    """Q (size x size) from the images of every state (targets (N, q, D), layers (N, q), weights (N, q))."""
    N, q, D = targets.shape
    flat, wts = mesh.hat(targets.reshape(N * q, D), layers.reshape(N * q))
    rows = np.repeat(np.arange(N), q * flat.shape[1])
    vals = (weights.reshape(N * q)[:, None] * wts).ravel()
    ok = np.isfinite(vals) & (vals > 0)
    return sp.csr_matrix((vals[ok], (rows[ok], flat.ravel()[ok])), shape=(N, mesh.size))


def solve(mesh, Q: sp.csr_matrix, b: np.ndarray, evaluations: int) -> ChainSolution:
    """m = (I - Q)^-1 b, lambda_2 and the quasi-stationary distribution (left Perron vector of Q).

    One LU factorisation of I - Q serves both: m, and inverse iteration on (I - Q)^T (shift 1), which
    converges to the eigenvalue of Q nearest 1, the Perron root lambda_2, at the rate
    |1 - lambda_2| / |1 - lambda_3|.
    """
    n = Q.shape[0]
    A = (sp.identity(n, format="csc") - Q.tocsc()).tocsc()
    try:
        lu = spla.splu(A)
    except RuntimeError as exc:  # "Factor is exactly singular": a set of mesh states that never falls
        from semifoot_gen.errors import InputError

        raise InputError(f"the chain on this mesh ({n} states) has states that never fall (I - Q is singular: "
                         f"{exc}): the MFPT is infinite there, or the mesh is too coarse; refine the mesh or "
                         "raise the disturbance") from None
    m = lu.solve(np.asarray(b, float))
    v = np.full(n, 1.0 / n)
    lam = np.nan
    for _ in range(200):
        u = lu.solve(v, trans="T")
        u = np.abs(u) if np.all(u >= -1e-300) else u
        s = u.sum()
        if not np.isfinite(s) or s == 0:
            break
        u = u / s
        new = float(u @ (Q @ np.ones(n)))  # for the left eigenvector u Q = lam u: lam = (u Q) 1 / u 1
        if abs(new - lam) <= 1e-14 * max(1.0, abs(new)):
            lam, v = new, u
            break
        lam, v = new, u
    return ChainSolution(mesh, np.asarray(m, float), float(lam), np.clip(v, 0, None) / np.clip(v, 0, None).sum(),
                         evaluations)
