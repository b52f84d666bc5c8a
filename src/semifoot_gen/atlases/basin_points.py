"""Basin cells where they run (a Dask worker): each cell of the slice walks until it falls, converges or stops.

The atlas engine (engine.run) takes this module as its ``worker``.  A chunk
is a run of cells (``inputs["cells"]``: their section points); each worker
prepares the model's engine once and walks the chunk with
analysis/basin_walk.py ``walk_cells``, the function the in-process basin uses,
so the store holds the same numbers.  A cell whose walk raises is recorded
(outcome 3, its ``status``), never a failed chunk.
"""

from __future__ import annotations

import time

import numpy as np

from semifoot_gen.analysis.basin_walk import walk_cells
import semifoot_gen.atlases.rows as R
from semifoot_gen.atlases.spec import canonical
from semifoot_gen.atlases.store import MARKER, SUMS

LABEL = "basin"
DEFAULT_CHUNK = 64  # cells per chunk: up to max_steps steps each
DESCRIPTIONS = {
    "cell_state": "the cell's section point (the slice's coordinates varied, the others at the fixed point)",
    "outcome": "0 fell, 1 reached the gait, 2 step limit, 3 failed (see status); -1 = chunk not computed yet",
    "steps": "steps walked by the cell",
    "status": "'fell', 'reached the gait', 'step limit' or why the walk failed; '' = chunk not computed yet",
    SUMS: "SHA-256 of the chunk's files in every variable ('' = not done), checked on open and resume",
    MARKER: "completed writes of each chunk (0 = not done; 1 after any interruptions and resumes)",
}
UNITS = {"steps": "steps"}
_ENGINES: dict = {}


def engine_of(spec: R.RowSpec):
    """The model's prepared engine for the spec (built once per process)."""
    from semifoot_gen.analysis.engine import prepare

    fp = spec.fingerprint()
    key = canonical({"params": fp["params"], "controller": fp["controller"], "engine": spec.problem["engine"]})
    if key not in _ENGINES:
        _ENGINES.clear()
        _ENGINES[key] = prepare(spec.params, spec.controller, **spec.problem["engine"])
    return _ENGINES[key]


def _walk(spec: R.RowSpec, X) -> dict:
    pr = spec.problem
    return walk_cells(engine_of(spec), X, np.asarray(pr["targets"], float), np.asarray(pr["scale"], float),
                      pr["tol"], pr["max_steps"])


def sizes_of(group) -> dict:
    return {"state": int(group["cell_state"].shape[-1])}


def warm(spec: R.RowSpec) -> dict:
    """Prepare the engine here (numba compiles or loads its cache) and walk the first cell one step; the sizes."""
    t0 = time.perf_counter()
    eng = engine_of(spec)
    walk_cells(eng, spec.inputs["cells"][:1], np.asarray(spec.problem["targets"], float),
               np.asarray(spec.problem["scale"], float), spec.problem["tol"], 1)
    return {"state": int(spec.inputs["cells"].shape[1]), "seconds": time.perf_counter() - t0}


def empty(n: int, sizes: dict) -> dict:
    return {"cell_state": np.full((n, sizes["state"]), np.nan), "outcome": np.full(n, -1, np.int8),
            "steps": np.zeros(n, np.int64), "status": R.status_array(n)}


def run_chunk(spec: R.RowSpec, index: tuple, sizes: dict) -> dict:
    """The cells of chunk ``index``: their outcome, steps and status; its index and compute time."""
    t0 = time.perf_counter()
    X = spec.inputs["cells"][spec.region(index)]
    out = _walk(spec, X)
    out = {"cell_state": X, "outcome": out["outcome"].astype(np.int8), "steps": out["steps"].astype(np.int64),
           "status": R.statuses(out["status"])}
    return {"index": tuple(index), "arrays": out, "seconds": time.perf_counter() - t0, "points": int(X.shape[0])}


def attributes(spec: R.RowSpec) -> dict:
    """The Dataset's attrs (rows.attributes under this store's title)."""
    fp = spec.fingerprint()
    return R.attributes(spec, f"basin cells: {fp['model']}, {fp['controller']['type']}")


def template(spec: R.RowSpec, sizes: dict, attrs: dict):
    """(Dataset, encoding) of the empty store (store.create)."""
    return R.template(spec, empty(spec.cells, sizes), {"cell_state": (R.AXIS, "coordinate")}, attrs, UNITS,
                      DESCRIPTIONS)
