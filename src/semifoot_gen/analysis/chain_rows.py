"""The chain problem of a walker on a terrain, and its transition rows, computed so that a failing row is data.

``chain_problem`` picks the model's reduced exact chain or the generic chain
of the integrated step map (analysis/terrain_chain.py).  ``rows`` evaluates
the transitions of a batch of mesh states; if the batch raises, every state
is evaluated alone and a state that still raises becomes a failed row
(status ``"error: ..."``, no surviving mass and no completed step: it counts
as a fall at once, so an MFPT with failed rows is a lower bound).  The same
function runs in process and on the atlas engine's workers
(atlases/chain_points.py), so the two give the same numbers.
"""

from __future__ import annotations

import numpy as np

from semifoot_gen.errors import CapabilityError
from semifoot_gen.models.registry import model_of

OK = "ok"


def chain_problem(params, controller, terrain, nodes=None, **options):
    """(problem, method) of this walker on this terrain: the model's reduced exact chain ("exact"), or the generic
    chain of the step map ("step_map"; ``options`` are its options, analysis/terrain_chain.py)."""
    model = model_of(params)
    exact = model.capabilities.get("exact_terrain")
    if exact is not None and terrain.kind in exact.kinds and not options.get("integrate", False):
        try:
            return exact.ReducedChain(params, terrain, **({} if nodes is None else {"nodes": nodes})), "exact"
        except CapabilityError:
            pass
    from semifoot_gen.analysis.terrain_chain import StepMapChain

    opts = {k: v for k, v in options.items() if k != "integrate"}
    return StepMapChain(params, controller, terrain, nodes=nodes or 20, **opts), "step_map"


def _one_line(exc: BaseException) -> str:
    return f"error: {type(exc).__name__}: {' '.join(str(exc).split())}"


def rows(problem, states, layers) -> dict:
    """The transition rows of mesh states (points (N, D), layers (N,)): arrays target (N, q, D), target_layer
    (N, q), weight (N, q) [probability], landed (N,) [expected steps of the transition], status (N,) str."""
    states = np.atleast_2d(np.asarray(states, float))
    layers = np.asarray(layers, np.int64).reshape(-1)
    N, D = states.shape
    try:
        t, tl, w, b = problem.transitions(states, layers)
        status = np.full(N, OK)
    except Exception as exc:  # noqa: BLE001  (a state's failure is data: recorded, the sweep goes on)
        if N > 1:  # redo the batch state by state: only the states that raise alone fail
            parts = [rows(problem, states[i:i + 1], layers[i:i + 1]) for i in range(N)]
            return {k: np.concatenate([p[k] for p in parts]) for k in parts[0]}
        q = node_count(problem)
        t, tl, w, b = np.zeros((N, q, D)), np.zeros((N, q), np.int64), np.zeros((N, q)), np.zeros(N)
        status = np.full(N, f"error: {type(exc).__name__}: {' '.join(str(exc).split())}")
    return {"target": np.asarray(t, float).reshape(N, -1, D), "target_layer": np.asarray(tl, np.int64).reshape(N, -1),
            "weight": np.asarray(w, float).reshape(N, -1), "landed": np.asarray(b, float).reshape(N),
            "status": np.asarray(status, dtype=str)}


def node_count(problem) -> int:
    """q, the images per state (quadrature nodes of the disturbance)."""
    nodes = getattr(problem, "nodes", None)
    if nodes is not None and np.ndim(nodes) == 1:
        return int(np.size(nodes))
    return int(problem.q)
