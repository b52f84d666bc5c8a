"""Walking the cells of a basin slice: every cell in one compiled batch per step, a failing cell recorded.

``walk_cells`` is what analysis/basin.py runs in process and what the atlas
engine's workers run on each chunk of cells (atlases/basin_points.py): the
cells are independent (each walks alone from its own section point), so a
chunk's numbers do not depend on the chunking.
"""

from __future__ import annotations

import numpy as np

from semifoot_gen.hybrid import layout as L
from semifoot_gen.hybrid import variational as V
from semifoot_gen.hybrid.batch import step_batch

FELL, REACHED, LIMIT, FAILED = 0, 1, 2, 3
WORDS = {FELL: "fell", REACHED: "reached the gait", LIMIT: "step limit"}


def walk_cells(eng, X, targets, scale, tol: float, max_steps: int) -> dict:
    """{outcome (N,), steps (N,), status (N,) str} of the cells' section points X (N, D).

    Each cell walks until it falls (FELL), comes within ``tol`` (max-norm, relative to ``scale``) of a
    row of ``targets`` (REACHED) or has walked ``max_steps`` (LIMIT).  If the batch raises, the cells are
    walked one by one and a cell that raises alone is FAILED, its status naming the error.
    """
    X = np.atleast_2d(np.asarray(X, float))
    try:
        outcome, steps = _walk(eng, X, targets, scale, tol, max_steps)
        return {"outcome": outcome, "steps": steps, "status": np.array([WORDS[int(o)] for o in outcome], dtype=str)
                if outcome.size else np.zeros(0, str)}
    except Exception as exc:  # noqa: BLE001  (a cell's failure is data: recorded, the sweep goes on)
        if X.shape[0] > 1:
            parts = [walk_cells(eng, X[i:i + 1], targets, scale, tol, max_steps) for i in range(X.shape[0])]
            return {k: np.concatenate([p[k] for p in parts]) for k in parts[0]}
        return {"outcome": np.array([FAILED]), "steps": np.zeros(1, np.int64),
                "status": np.array([f"error: {type(exc).__name__}: {' '.join(str(exc).split())}"])}


def _walk(eng, X, targets, scale, tol, max_steps):
    model = eng.model
    N = X.shape[0]
    outcome = np.full(N, LIMIT)
    steps = np.zeros(N, np.int64)
    Y = np.array([model.full_state(x, eng.p) for x in X]).reshape(N, model.n_state)
    live = np.flatnonzero(np.all(np.isfinite(Y), axis=1))
    outcome[np.setdiff1d(np.arange(N), live)] = FELL
    P = np.tile(eng.p, (N, 1))
    C = np.tile(eng.c, (N, 1))
    for _ in range(int(max_steps)):
        if live.size == 0:
            break
        st, Y1, _ = step_batch(*eng.funcs, V.NULL_FLOW_JAC, V.NULL_JUMP_JAC, np.ascontiguousarray(Y[live]), P[live],
                               C[live], eng.opts, model.n_aux)
        ok = st == L.WALKED
        outcome[live[~ok]] = FELL
        live, Y1 = live[ok], Y1[ok]
        steps[live] += 1
        x1 = np.array([model.section_point(y, eng.p) for y in Y1]).reshape(-1, model.n_section)
        near = np.min(np.max(np.abs(x1[:, None, :] - targets[None]) / scale, axis=2), axis=1) < tol
        outcome[live[near]] = REACHED
        live = live[~near]
        Y[live] = Y1[~near]
    return outcome, steps
