"""R x phi gait maps of any registered model, in parallel, with saving.

Each row (one R) is a continuation in phi (or, for a passive walker, in the
slope gamma); rows run on a pool of threads (the compiled engine releases
the GIL), ``workers`` = 2 by default, with a tqdm progress bar over points.
Every point gets a status string; any failure in a point is recorded and the
sweep carries on.  Unstable gaits are recorded where the family continues
through them (``stable`` is a field, not a filter).
"""

from __future__ import annotations

import dataclasses
import math
import time
from concurrent.futures import ThreadPoolExecutor, as_completed

import numpy as np

from semifoot_gen import _checks
from semifoot_gen.analysis.continuation import continuation, error_gait
from semifoot_gen.analysis.gait import check_find_options, find_gait
from semifoot_gen.controllers import UVPDW
from semifoot_gen.analysis.engine import check_axis
from semifoot_gen.errors import InputError
from semifoot_gen.models.registry import model_of

# A map trades the last digits for speed: integration rtol 1e-10 and Newton
# tolerance 1e-9 (find_gait's own defaults are 1e-12 and 1e-11); a point the
# row's continuation misses is searched by walking from the model's guesses
# (search="walk": cheap where there is no gait, and rows continue anyway).
MAP_FIND_DEFAULTS = dict(rtol=1e-10, atol=1e-12, tol=1e-9, settle_steps=10, search="walk")

FIELDS = ("period", "step_length", "speed", "alpha", "energy_loss", "max_multiplier", "residual", "balance_residual")


# ------------------------------------------------------------------ maps
@dataclasses.dataclass(frozen=True)
class GaitMap:
    """UVPDW (or passive) gaits over R x phi; every array has shape (len(R), len(phi))."""

    R: np.ndarray
    phi: np.ndarray
    exists: np.ndarray  # bool: Newton converged
    stable: np.ndarray  # bool: exists and max |multiplier| < 1
    status: np.ndarray  # str per point
    state: np.ndarray  # (nR, nphi, n) post-impact full state of the model
    period: np.ndarray
    step_length: np.ndarray
    speed: np.ndarray
    alpha: np.ndarray
    energy_loss: np.ndarray  # |Delta E_hs| per step [J]
    max_multiplier: np.ndarray
    residual: np.ndarray
    balance_residual: np.ndarray
    seconds: float = math.nan

    def as_arrays(self) -> dict:
        return {f.name: np.asarray(getattr(self, f.name)) for f in dataclasses.fields(self)}

    def items(self):
        return self.as_arrays().items()

    def save(self, path) -> None:
        """Write every array to an .npz (labels: R, phi; ``load`` reads it back)."""
        np.savez_compressed(path, **self.as_arrays())

    @classmethod
    def load(cls, path) -> "GaitMap":
        with np.load(path, allow_pickle=False) as z:
            kw = {f.name: z[f.name] for f in dataclasses.fields(cls)}
        kw["seconds"] = float(kw["seconds"])
        return cls(**kw)


def _row(params, controller, r, phis, find_kw):
    """One map row: continuation in phi at foot radius r; never raises."""
    out = []
    last = None
    p = params.replace(R=float(r))
    for ph in phis:
        try:
            c = dataclasses.replace(controller, phi=float(ph))
            g = find_gait(p, c, guess=last, **find_kw) if last is not None else None
            if g is None or not g.converged:
                g = find_gait(p, c, **find_kw)
        except Exception as exc:  # noqa: BLE001  (a point's failure is data)
            g = error_gait(model_of(p), exc)
        out.append(g)
        last = g if g.converged else None
    return out


def gait_map(params, R, phi, controller=None, *, progress: bool = True, workers: int = 2, **find_kw) -> GaitMap:
    """Gaits over the grid R [m] x phi [rad] (UVPDW on level ground by default).

    With a :class:`Passive` controller the second axis is the slope: the
    point (R[i], phi[j]) uses gamma = phi[j].  Rows run in parallel on
    ``workers`` threads with a progress bar.  Other keywords go to
    :func:`find_gait` (defaults: ``MAP_FIND_DEFAULTS``).
    """
    from tqdm import tqdm

    model = model_of(params)
    find_kw = {**MAP_FIND_DEFAULTS, **find_kw}
    Rs = np.asarray(_checks.angles(R, "R", 0.0, math.inf, hi_open=False), float)
    ph = np.asarray(_checks.angles(phi, "phi", 0.0, math.pi / 4, lo_open=True), float)
    if Rs.ndim != 1 or ph.ndim != 1 or Rs.size == 0 or ph.size == 0:
        raise InputError(f"R and phi must be non-empty 1-D arrays; got shapes {Rs.shape} and {ph.shape}")
    if isinstance(workers, bool) or not (isinstance(workers, int) and workers >= 1):
        raise InputError(f"workers={workers!r} must be an integer >= 1")
    check_axis(params, "R", Rs)  # the model's own range of R, before any work
    ctrl = UVPDW(phi=float(ph[0])) if controller is None else controller
    base = params
    # options and the controller are checked once here, so a bad keyword is an error, not a map of errors
    first = params.replace(R=float(Rs[0]), **({"gamma": float(ph[0])} if ctrl.name == "passive" else {}))
    check_find_options(first, dataclasses.replace(ctrl, phi=float(ph[0])) if ctrl.name == "uvpdw" else ctrl, **find_kw)
    if ctrl.name == "passive":
        # second axis = slope: run rows as continuations in gamma
        def row(r):
            fam = continuation(base.replace(R=float(r)), ctrl, "gamma", ph, **find_kw)
            return list(fam.gaits)
    else:
        def row(r):
            return _row(base, ctrl, r, ph, find_kw)

    t0 = time.perf_counter()
    rows = [None] * Rs.size
    with tqdm(total=Rs.size * ph.size, desc="gait map", unit="pt", disable=not progress) as bar:
        with ThreadPoolExecutor(max_workers=workers) as pool:
            futs = {pool.submit(row, r): i for i, r in enumerate(Rs)}
            for f in as_completed(futs):
                rows[futs[f]] = f.result()
                bar.update(ph.size)
    secs = time.perf_counter() - t0
    shape = (Rs.size, ph.size)
    arr = {k: np.full(shape, np.nan) for k in FIELDS}
    state = np.full(shape + (model.n_state,), np.nan)
    exists = np.zeros(shape, bool)
    status = np.empty(shape, dtype=object)
    for i, rr in enumerate(rows):
        for j, g in enumerate(rr):
            status[i, j] = g.status
            if g.converged:
                exists[i, j] = True
                state[i, j] = g.state
                for k in FIELDS:
                    arr[k][i, j] = getattr(g, k)
    stable = exists & (np.nan_to_num(arr["max_multiplier"], nan=np.inf) < 1.0)
    return GaitMap(Rs, ph, exists, stable, status.astype(str), state, arr["period"], arr["step_length"], arr["speed"],
                   arr["alpha"], arr["energy_loss"], arr["max_multiplier"], arr["residual"], arr["balance_residual"], secs)
