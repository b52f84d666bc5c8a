"""MFPT transition rows where they run (a Dask worker): each mesh state's images over the disturbance nodes.

The atlas engine (engine.run) takes this module as its ``worker``.  A chunk
is a run of mesh states (``inputs["states"]``, ``inputs["layers"]``); each
worker rebuilds the chain problem once (analysis/chain_rows.py
``chain_problem``, from the spec's parameters, controller, terrain, nodes and
options) and evaluates the rows with ``chain_rows.rows``, the function the
in-process MFPT uses, so the store holds the same numbers.  A state whose
transitions raise is a failed row (its ``status``), never a failed chunk.
"""

from __future__ import annotations

import time

import numpy as np

import semifoot_gen.analysis.chain_rows as CR
import semifoot_gen.atlases.rows as R
from semifoot_gen.atlases.spec import canonical
from semifoot_gen.atlases.store import MARKER, SUMS

LABEL = "mfpt"
DEFAULT_CHUNK = 250  # mesh states per chunk: 20 nodes x 250 states = 5000+ step-map evaluations per task
NAMES = ("state", "layer", "target", "target_layer", "weight", "landed", "status")
DESCRIPTIONS = {
    "state": "mesh state: section point (the chain's coordinates)",
    "layer": "mesh state: layer (index of the previous step's disturbance node; 0 for a one-layer chain)",
    "target": "image of the state on each disturbance node (section point; 0 where it falls)",
    "target_layer": "layer of each image",
    "weight": "probability that the step on the node's disturbance cell lands and survives at the image",
    "landed": "expected steps completed in the transition (the landed mass, doomed landings included)",
    "status": "'ok' or why the state's transitions failed (then counted as a fall); '' = chunk not computed yet",
    SUMS: "SHA-256 of the chunk's files in every variable ('' = not done), checked on open and resume",
    MARKER: "completed writes of each chunk (0 = not done; 1 after any interruptions and resumes)",
}
UNITS = {"weight": "1", "landed": "steps"}
_PROBLEMS: dict = {}  # this process's chain problems, by their settings


def problem_of(spec: R.RowSpec):
    """The chain problem of the spec (built once per process)."""
    fp = spec.fingerprint()
    built = {k: v for k, v in spec.problem.items() if k != "mesh"}  # the mesh sizes do not change the problem
    key = canonical({"params": fp["params"], "controller": fp["controller"], "problem": built})
    if key not in _PROBLEMS:
        opts = {**spec.problem["options"], **spec.objects}
        _PROBLEMS.clear()  # one problem at a time: a worker serves one run
        _PROBLEMS[key] = CR.chain_problem(spec.params, spec.controller, _terrain(spec), spec.problem["nodes"],
                                          **opts)[0]
    return _PROBLEMS[key]


def _terrain(spec):
    from semifoot_gen.analysis.terrain import Terrain

    pr = spec.problem
    return Terrain(pr["terrain"], pr["sigma"], pr["mean"])


def sizes_of(group) -> dict:
    return {"state": int(group["state"].shape[-1]), "nodes": int(group["weight"].shape[-1])}


def warm(spec: R.RowSpec) -> dict:
    """Build the chain problem here (numba compiles or loads its cache) and evaluate the first row; the sizes."""
    t0 = time.perf_counter()
    problem = problem_of(spec)
    CR.rows(problem, spec.inputs["states"][:1], spec.inputs["layers"][:1])
    return {"state": int(spec.inputs["states"].shape[1]), "nodes": CR.node_count(problem),
            "seconds": time.perf_counter() - t0}


def empty(n: int, sizes: dict) -> dict:
    d, q = sizes["state"], sizes["nodes"]
    return {"state": np.full((n, d), np.nan), "layer": np.zeros(n, np.int64), "target": np.full((n, q, d), np.nan),
            "target_layer": np.zeros((n, q), np.int64), "weight": np.full((n, q), np.nan),
            "landed": np.full(n, np.nan), "status": R.status_array(n)}


def run_chunk(spec: R.RowSpec, index: tuple, sizes: dict) -> dict:
    """The rows of chunk ``index`` (a run of mesh states), its index and compute time."""
    t0 = time.perf_counter()
    sl = spec.region(index)
    X, lay = spec.inputs["states"][sl], spec.inputs["layers"][sl]
    out = CR.rows(problem_of(spec), X, lay)
    out["status"] = R.statuses(out["status"])
    out["state"], out["layer"] = X, lay
    return {"index": tuple(index), "arrays": out, "seconds": time.perf_counter() - t0, "points": int(X.shape[0])}


def attributes(spec: R.RowSpec) -> dict:
    """The Dataset's attrs (rows.attributes under this store's title)."""
    fp = spec.fingerprint()
    return R.attributes(spec, f"MFPT transition rows: {fp['model']}, {fp['controller']['type']}, "
                              f"{spec.problem['terrain']} terrain")


def template(spec: R.RowSpec, sizes: dict, attrs: dict):
    """(Dataset, encoding) of the empty store (store.create)."""
    dims = {"state": (R.AXIS, "coordinate"), "target": (R.AXIS, "node", "coordinate"),
            "target_layer": (R.AXIS, "node"), "weight": (R.AXIS, "node")}
    return R.template(spec, empty(spec.cells, sizes), dims, attrs, UNITS, DESCRIPTIONS)
