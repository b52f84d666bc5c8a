"""Mean first-passage time on stochastic terrain: a Markov chain on a mesh, and its Monte Carlo check.

Convention: the MFPT is the expected number of steps a walker **completes**
(steps that land: heel-strikes, spoke-strikes) before it falls, counted from
its start state, the gait's fixed point on the mean ground (slope terrain: the
parameters' slope, or the terrain's mean).  A walker that falls in its first
step has walked 0 steps; one that always walks has an infinite MFPT.  The
Monte Carlo counts the same thing per run.

The chain (analysis/markov.py) is either a model's reduced exact chain (its
``exact_terrain`` capability: e.g. a closed-form step map whose fall is
decided by the disturbance just drawn) or the generic chain of
analysis/terrain_chain.py on the integrated step map.
"""

from __future__ import annotations

import dataclasses
import math
import time

import numpy as np

from semifoot_gen.analysis import chain_rows as CR
from semifoot_gen.analysis import markov as MK
from semifoot_gen.analysis.chain_rows import chain_problem
from semifoot_gen.analysis.chunked import in_process
from semifoot_gen.analysis.terrain import Terrain, check_terrain
from semifoot_gen.errors import CapabilityError, InputError
from semifoot_gen.models.registry import model_of

CONVENTION = "expected steps completed (landed) before the fall, from the fixed point on the mean ground"


@dataclasses.dataclass(frozen=True)
class MFPTResult:
    """The MFPT of a walker on a terrain, from its finest mesh, with the convergence study.

    mfpt             expected steps completed before the fall from the start (the fixed point) [steps]
    mfpt_metastable  1 / (1 - lambda2): the same from the quasi-stationary distribution [steps]
    lambda2          largest eigenvalue of the surviving chain (the full chain's second, after the fall's 1)
    qsd              quasi-stationary distribution over the mesh states (sums to 1), ``states`` its points
    states           (size, D) mesh points (repeated per layer), ``layers`` the layer of each
    convergence      ((cells, mfpt, mfpt_metastable), ...) over the mesh sizes, coarse to fine
    converged        the last two mfpt values agree within ``tol`` (relative)
    method           "exact" (a model's closed-form reduced chain) or "step_map" (the integrated step map)
    """

    mfpt: float
    mfpt_metastable: float
    lambda2: float
    qsd: np.ndarray
    states: np.ndarray
    layers: np.ndarray
    coordinates: tuple
    convergence: tuple
    converged: bool
    tol: float
    method: str
    terrain: Terrain
    evaluations: int
    seconds: float
    convention: str = CONVENTION
    failed: int = 0  # mesh states whose transitions failed (counted as falls at once: the MFPT is then a lower bound)
    store: str | None = None  # the Zarr store of the transition rows (atlas engine), None if computed in process

    def as_dict(self) -> dict:
        return {"mfpt": self.mfpt, "mfpt_metastable": self.mfpt_metastable, "lambda2": self.lambda2,
                "convergence": [list(c) for c in self.convergence], "converged": self.converged, "tol": self.tol,
                "method": self.method, "terrain": dataclasses.asdict(self.terrain), "coordinates": list(self.coordinates),
                "evaluations": self.evaluations, "seconds": self.seconds, "convention": self.convention,
                "failed": self.failed, "store": self.store}


@dataclasses.dataclass(frozen=True)
class MonteCarloMFPT:
    """Monte Carlo MFPT: the mean of the steps completed per run and its standard error."""

    mfpt: float
    se: float
    runs: int
    censored: int  # runs still walking at max_steps (counted at max_steps: the mean is then a lower bound)
    steps: np.ndarray  # steps completed per run
    method: str
    convention: str = CONVENTION


def _sizes(mesh, default: tuple) -> tuple:
    if mesh is None:
        return default
    if isinstance(mesh, (int, np.integer)) and not isinstance(mesh, bool):
        n = int(mesh)
        sizes = tuple(sorted({max(2, n // 4), max(2, n // 2), n}))
    else:
        try:
            sizes = tuple(int(v) for v in mesh)
        except (TypeError, ValueError):
            raise InputError(f"mesh={mesh!r} must be an integer (points per axis) or a sequence of them") from None
    if not sizes or min(sizes) < 2:
        raise InputError(f"mesh={mesh!r}: every mesh needs >= 2 points per axis")
    return sizes


def mfpt(params, controller, terrain: Terrain, mesh=None, *, nodes=None, tol: float = 0.01, store=None, chunk=None,
         client=None, scheduler=None, workers=None, progress: bool = False, **options) -> MFPTResult:
    """Mean first-passage time (steps completed before the fall) of the walker on the stochastic terrain.

    ``mesh``: points per axis of the section's mesh (an int: a study at n/4, n/2, n; a sequence: those
    sizes); ``nodes``: quadrature nodes of the disturbance.  Options of the generic chain
    (analysis/terrain_chain.py) pass through ``options``.  See the module docstring for the convention.

    Where the transition rows (every mesh state of every mesh of the study on every node: the step-map
    evaluations) are computed:

    store=None
        in this process, on ``workers`` threads (default 1), in chunks of ``chunk`` mesh states;
    store=PATH
        on the atlas engine: a Zarr directory, chunked and resumable (a store of another problem or mesh
        is refused with the differences), on ``client`` / ``scheduler`` / an embedded LocalCluster of
        ``workers`` processes (default one per core); ``progress`` a bar on stderr.

    Both give the same numbers.  A mesh state whose transitions fail is recorded (the store's ``status``)
    and counted as a fall at once (``failed`` in the result: the MFPT is then a lower bound).
    """
    check_terrain(terrain)
    t0 = time.perf_counter()
    problem, method = chain_problem(params, controller, terrain, nodes, **options)
    sizes = _sizes(mesh, problem.default_mesh)
    grids = [problem.mesh(n) for n in sizes]
    states = [g.states() for g in grids]
    X = np.concatenate([s[0] for s in states])
    lay = np.concatenate([s[1] for s in states])
    how = dict(store=store, chunk=chunk, client=client, scheduler=scheduler, workers=workers, progress=progress)
    rows = _rows(problem, method, (params, controller, terrain, nodes, options, sizes), X, lay, **how)
    study, sol, evals, start = [], None, 0, 0
    st_t, st_l, st_w, st_b = problem.start_transition()
    for grid in grids:
        sl = slice(start, start + grid.size)
        start = sl.stop
        Q = MK.assemble(grid, rows["target"][sl], rows["target_layer"][sl], rows["weight"][sl])
        evals += rows["weight"][sl].size
        sol = MK.solve(grid, Q, rows["landed"][sl], evals)
        study.append((grid.size, sol.value(st_t, st_l, st_w, st_b), sol.mfpt_metastable))
    conv = len(study) >= 2 and abs(study[-1][1] - study[-2][1]) <= tol * abs(study[-1][1])
    pts, lay = sol.mesh.states()
    return MFPTResult(study[-1][1], sol.mfpt_metastable, sol.lambda2, sol.qsd, pts, lay, tuple(problem.names),
                      tuple(study), bool(conv), float(tol), method, terrain, evals, time.perf_counter() - t0,
                      failed=int(np.sum(rows["status"] != CR.OK)), store=None if store is None else str(store))


def _rows(problem, method, request, X, lay, *, store, chunk, client, scheduler, workers, progress) -> dict:
    """The transition rows of the states X (layers ``lay``): in process, or on the atlas engine (``store``)."""
    import semifoot_gen.atlases.chain_points as worker

    if store is None:
        if client is not None or scheduler is not None:
            raise InputError("client= / scheduler= run on the atlas engine: give store= (a directory) as well")
        return in_process(lambda a, b: CR.rows(problem, a, b), X, lay, workers,
                          worker.DEFAULT_CHUNK if chunk is None else chunk)
    import semifoot_gen.atlases.engine as engine
    from semifoot_gen.atlases.rows import make_row_spec, read_rows
    from semifoot_gen.atlases.spec import _plain
    from semifoot_gen.atlases.store import store_path

    params, controller, terrain, nodes, options, sizes = request
    gait = options.get("gait")
    plain = {k: _plain(v) for k, v in sorted(options.items()) if k != "gait"}
    spec = make_row_spec(params, controller, "mfpt_rows", {
        "method": method, "terrain": terrain.kind, "sigma": float(terrain.sigma),
        "mean": None if terrain.mean is None else float(terrain.mean), "nodes": nodes, "node_count": CR.node_count(problem),
        "options": plain, "gait": None if gait is None else [float(v) for v in gait.state], "mesh": list(sizes)},
        {"states": X, "layers": lay}, chunk, worker.DEFAULT_CHUNK, {} if gait is None else {"gait": gait})
    path = store_path(store)
    engine.run(spec, path, client=client, scheduler=scheduler, workers=workers, progress=progress, worker=worker)
    return read_rows(path, ("target", "target_layer", "weight", "landed", "status"))


def mfpt_monte_carlo(params, controller, terrain: Terrain, runs: int = 2000, *, max_steps: int = 100_000, seed=0,
                     integrate: bool = False, **options) -> MonteCarloMFPT:
    """Monte Carlo MFPT: ``runs`` walks from the fixed point, each on its own ground (seeded), capped at max_steps.

    With a model's closed-form step map (``exact_terrain``) the walks are exact (no integrator) unless
    ``integrate``; otherwise each step is the integrated step map on its ground.  se = std / sqrt(runs).
    """
    check_terrain(terrain)
    if not (isinstance(runs, (int, np.integer)) and runs >= 2):
        raise InputError(f"runs={runs!r} must be an integer >= 2")
    if not (isinstance(max_steps, (int, np.integer)) and max_steps >= 1):
        raise InputError(f"max_steps={max_steps!r} must be an integer >= 1")
    rng = np.random.default_rng(seed)
    model = model_of(params)
    exact = model.capabilities.get("exact_terrain")
    steps = censored = None
    if exact is not None and terrain.kind in exact.kinds and not integrate:
        try:
            steps, censored = exact.monte_carlo(params, terrain, int(runs), int(max_steps), rng)
            method = "exact"
        except CapabilityError:
            steps = None
    if steps is None:
        from semifoot_gen.analysis.terrain_chain import StepMapChain

        steps, censored = StepMapChain(params, controller, terrain, nodes=2, **options).monte_carlo(
            int(runs), int(max_steps), rng)
        method = "step_map"
    s = np.asarray(steps, float)
    return MonteCarloMFPT(float(s.mean()), float(s.std(ddof=1) / math.sqrt(s.size)), int(runs), int(np.sum(censored)),
                          np.asarray(steps), method)
