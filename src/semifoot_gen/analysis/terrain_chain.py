"""The generic terrain chain of any model: states (x, delta_prev) on the integrated step map.

A walker just after landing is its section point x plus the disturbance of
the step it landed from (the ground it stands on: the slope under it, or the
height of the foothold it stepped up to), which fixes the full state
(``Ground.full``).  The chain's layers are n equal-probability nodes of the
disturbance (CDF midpoints, ``Terrain.quantiles``; each node stands for its
CDF cell, so a bisected boundary splits a cell's mass consistently): a state (x, delta_j) walks one step on each node delta_i and
lands at (x', delta_i) with probability w_i.  Between neighbouring nodes
whose steps differ (one lands, one falls), the landing boundary is found by
bisection and the node's mass is moved to it, so the fall probability decided
by the disturbance just drawn is exact to the bisection (not quantised to the
node weights).  A fall decided by the state alone (it cannot complete the next
step on any probe ground) is bisected too: that mass lands (one step) and
leaves the chain, so it is not quantised to the node weights either.

The mesh covers the reachable part of the section only: ``box_walks`` seeded
walks of ``box_steps`` steps on the terrain from the fixed point give sample
states; a mesh of n cells per layer takes n of them (spread through the
sample) and walks each one step on every node, so layer j's cells are
centred on reachable points (x', delta_j).  An image goes to the nearest
centre of its layer (Voronoi cells in coordinates scaled by the sample's
spread): cell mapping, first order in the cell size, and no cell off the
reachable set (a box grid around a thin reachable set would put most of its
cells where no walker goes).
"""

from __future__ import annotations

import functools

import numpy as np
from scipy.special import ndtr

from semifoot_gen.analysis.engine import full_state, prepare
from semifoot_gen.analysis.terrain import Ground
from semifoot_gen.errors import InputError, WalkingError
from semifoot_gen.hybrid import layout as L
from semifoot_gen.hybrid import variational as V
from semifoot_gen.hybrid.batch import step_batch


class StepMapChain:
    """The chain problem (analysis/markov.py) of a walker on a terrain, from its integrated step map."""


    def __init__(self, params, controller, terrain, nodes: int = 20, *, gait=None, box_walks: int = 200, box_steps: int = 30, bisections: int = 14, rtol: float = 1e-10,
                 atol: float = 1e-12, min_alpha: float = 0.01, t_max: float = 10.0, seed=0):
        from semifoot_gen.analysis.gait import find_gait

        if not (isinstance(nodes, (int, np.integer)) and nodes >= 2):
            raise InputError(f"nodes={nodes!r} must be an integer >= 2")
        self.terrain, self.params = terrain, params
        self.mu, self.sigma = terrain.mean_of(params), float(terrain.sigma)
        mean_opts = {}
        if terrain.kind == "height" and self.mu != 0.0:
            mean_opts = {"foothold_height": self.mu}
        elif terrain.kind == "slope" and self.mu != float(params.gamma):
            raise InputError(f"slope terrain: the mean {self.mu} must be the parameters' gamma={params.gamma} "
                             "(give params.replace(gamma=mean) and mean=None)")
        self.eng = prepare(params, controller, rtol=rtol, atol=atol, min_alpha=min_alpha, t_max=t_max,
                           model_options=mean_opts)
        self.model = self.eng.model
        self.ground = Ground(self.eng, terrain.kind)
        if gait is None:
            gait = find_gait(params, controller, rtol=rtol, atol=atol, min_alpha=min_alpha, **mean_opts)
        if not gait.converged:
            raise WalkingError(f"no gait on the mean ground to start from: {gait.reason or gait.status}", gait)
        self.gait = gait
        self.x_star = self.model.section_point(full_state(self.model, gait.state), self.ground.vectors(self.mu)[0])
        self.nodes, self.w = terrain.quantiles(params, nodes)
        self.n_layers, self.bisections = int(nodes), int(bisections)
        self.names = tuple(self.model.section_names) + ("previous disturbance",)
        self.default_mesh = (100, 200, 400)
        self.evaluations = 0
        self._box = (int(box_walks), int(box_steps), seed)

    @functools.cached_property
    def sample(self) -> list:
        """[(post-impact full state, its disturbance)] of the seeded walks on the terrain (built on first use:
        a worker that only evaluates rows never walks them)."""
        walks, steps, seed = self._box
        return self._reach(np.random.default_rng(seed), walks, steps)

    @functools.cached_property
    def scale(self) -> np.ndarray:
        """(D,) the sample's spread per section coordinate, the units of the mesh's Voronoi distances."""
        pts = np.array([self.ground.section(y, d) for y, d in self.sample])
        return np.maximum(pts.std(axis=0), 1e-9 * np.maximum(1.0, np.abs(pts).max(axis=0)))

    def mesh(self, n: int):
        """n cells per layer: n sample states (spread evenly through the sample) walked one step on each node."""
        from semifoot_gen.analysis.markov import PointMesh

        order = np.random.default_rng(len(self.sample)).permutation(len(self.sample))
        pick = order[np.linspace(0, len(order) - 1, min(int(n), len(order))).astype(int)]
        Y = np.array([self.ground.full(*self._xd(self.sample[i])) for i in pick])
        q = self.nodes.size
        ok, Y1 = self.steps(np.repeat(Y, q, axis=0), np.tile(self.nodes, Y.shape[0]))
        layers = []
        for j in range(q):
            rows = np.flatnonzero(ok[j::q]) * q + j
            pts = np.array([self.ground.section(Y1[r], self.nodes[j]) for r in rows]).reshape(-1, self.model.n_section)
            layers.append(pts[np.all(np.isfinite(pts), axis=1)])
        return PointMesh(layers, self.scale)

    def _xd(self, sample):
        y, d = sample
        return self.ground.section(y, d), d

    # ---------------------------------------------------------------- one step
    def steps(self, Y, deltas):
        """(landed (N,), post-impact full states (N, n)) of one step from each row of Y on its ground.

        A landing counts only if the full state rebuilt from its section point is finite: a walker stepping up
        onto a foothold can strike it with its legs together, a state the section cannot hold (a trip), which
        is a fall here, in the chain and in the Monte Carlo alike (the chain walks from rebuilt states).
        """
        Y = np.ascontiguousarray(Y, float)
        N = Y.shape[0]
        if N == 0:
            return np.zeros(0, bool), np.zeros((0, self.model.n_state))
        deltas = np.broadcast_to(np.asarray(deltas, float), (N,))
        P = np.tile(self.eng.p, (N, 1))
        C = np.tile(self.eng.c, (N, 1))
        if self.ground.kind == "slope":
            P[:, self.ground.slots] = deltas[:, None]
        else:
            C[:, self.ground.c_slot] = deltas
        bad = ~np.all(np.isfinite(Y), axis=1)
        Y = np.where(bad[:, None], 0.0, Y)
        st, Y1, _ = step_batch(*self.eng.funcs, V.NULL_FLOW_JAC, V.NULL_JUMP_JAC, Y, P, C, self.eng.opts,
                               self.model.n_aux)
        self.evaluations += N
        ok = (st == L.WALKED) & ~bad
        for r in np.flatnonzero(ok):  # a landing the section cannot hold (legs together on a step up) is a fall
            ok[r] = np.all(np.isfinite(self.ground.full(self.ground.section(Y1[r], deltas[r]), deltas[r])))
        return ok, Y1

    def step(self, y, delta):
        """(landed, post-impact full state) of one step from the full state y on the ground delta."""
        ok, Y1 = self.steps(np.asarray(y, float)[None, :], [delta])
        return bool(ok[0]), (Y1[0] if ok[0] else None)

    def _reach(self, rng, walks, steps):
        """[(post-impact full state, the disturbance it landed on)] of seeded walks from the fixed point."""
        y0 = self.ground.full(self.x_star, self.mu)
        Y = np.tile(y0, (int(walks), 1))
        out = [(y0, self.mu)]
        for _ in range(int(steps)):
            d = self.terrain.sample(self.params, Y.shape[0], rng)
            ok, Y1 = self.steps(Y, d)
            Y, d = Y1[ok], d[ok]
            if Y.shape[0] == 0:
                break
            out.extend(zip(Y, d))
        return out

    # ---------------------------------------------------------------- the chain's rows
    def rows(self, Y):
        """(targets (N, q, d), surviving weights (N, q), landed mass (N,)) of the full states Y over the nodes.

        A node's image is *doomed* when its next step falls on every probe ground (the outer nodes and the
        mean): its mass lands (it counts in the landed mass, one step completed) but leaves the chain.  The
        boundary in the disturbance between a doomed image and a live one is bisected like the fall boundary,
        so a fall decided by the state is not quantised to the node weights either.
        """
        N, q, d = Y.shape[0], self.nodes.size, self.model.n_section
        YY = np.repeat(Y, q, axis=0)
        ok, Y1 = self.steps(YY, np.tile(self.nodes, N))
        targets = np.zeros((N * q, d))
        for r in np.flatnonzero(ok):
            x1 = self.ground.section(Y1[r], self.nodes[r % q])
            if np.all(np.isfinite(x1)):
                targets[r] = x1
            else:
                ok[r] = False
        live = ok & ~self._doomed(Y1, ok)
        landed = self._weights(Y, ok.reshape(N, q), self._lands).sum(axis=1)
        return targets.reshape(N, q, d), self._weights(Y, live.reshape(N, q), self._lives), landed

    def _doomed(self, Y1, ok):
        """Rows of Y1 that landed (``ok``) but whose next step falls on every probe ground."""
        doomed = ok.copy()
        r = np.flatnonzero(ok)
        for delta in (self.nodes[0], self.mu, self.nodes[-1]):
            if r.size == 0:
                break
            walked, _ = self.steps(Y1[r], delta)
            doomed[r[walked]] = False
            r = r[~walked]
        return doomed

    def _lands(self, Y, deltas):
        return self.steps(Y, deltas)[0]

    def _lives(self, Y, deltas):
        ok, Y1 = self.steps(Y, deltas)
        return ok & ~self._doomed(Y1, ok)

    def _weights(self, Y, landed, predicate):
        """Node weights with the boundaries of ``predicate`` between unlike neighbours placed by bisection."""
        w = np.where(landed, self.w[None, :], 0.0)
        edges = np.cumsum(self.w)  # the cell edge between nodes j and j+1, in CDF
        i, j = np.nonzero(landed[:, :-1] != landed[:, 1:])
        if i.size == 0:
            return w
        a, b = self.nodes[j].copy(), self.nodes[j + 1].copy()  # landed[i, j] holds at a
        want = landed[i, j]
        for _ in range(self.bisections):
            mid = 0.5 * (a + b)
            same = predicate(Y[i], mid) == want
            a = np.where(same, mid, a)
            b = np.where(same, b, mid)
        u = ndtr((0.5 * (a + b) - self.mu) / self.sigma)
        cut = edges[j]
        live = np.where(want, j, j + 1)
        np.add.at(w, (i, live), np.where(want, u - cut, cut - u))
        return np.clip(w, 0.0, None)

    def transitions(self, states, layers):
        N, q = states.shape[0], self.nodes.size
        Y = np.array([self.ground.full(states[k], self.nodes[layers[k]]) for k in range(N)])
        targets, weights, landed = self.rows(Y)
        tl = np.broadcast_to(np.arange(q), (N, q)).copy()
        return targets, tl, weights, landed

    def start_transition(self):
        t, w, landed = self.rows(self.ground.full(self.x_star, self.mu)[None, :])
        return t[0], np.arange(self.nodes.size), w[0], float(landed[0])

    # ---------------------------------------------------------------- Monte Carlo
    def monte_carlo(self, runs, max_steps, rng):
        """(steps completed per run, censored per run) of walks from the fixed point on fresh ground."""
        steps = np.zeros(runs, np.int64)
        idx = np.arange(runs)
        Y = np.tile(self.ground.full(self.x_star, self.mu), (runs, 1))
        for _ in range(int(max_steps)):
            if idx.size == 0:
                break
            ok, Y1 = self.steps(Y, self.mu + self.sigma * rng.standard_normal(idx.size))
            steps[idx[ok]] += 1
            idx, Y = idx[ok], Y1[ok]
        censored = np.zeros(runs, bool)
        censored[idx] = True
        return steps, censored
