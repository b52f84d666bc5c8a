"""R x phi gait maps of any registered model, in parallel, with saving.

Each row (one R) is a continuation in phi (or, for a passive walker, in the
slope gamma); rows run on a pool of threads (the compiled engine releases
the GIL), ``workers`` = 2 by default, with a tqdm progress bar over points.
Every point gets a status string; any failure in a point is recorded and the
sweep carries on.  Limits: ``point_timeout`` [s] per point (status
"timeout"), the find_gait options (``max_steps`` per phase); Ctrl-C stops
the rows between points (within about a second) and re-raises
KeyboardInterrupt, and no file is written.  Unstable gaits are recorded where the family continues
through them (``stable`` is a field, not a filter).
"""

from __future__ import annotations

import dataclasses
import json
import math
import threading
import time
import zipfile
from concurrent.futures import FIRST_COMPLETED, ThreadPoolExecutor, wait

import numpy as np

from semifoot_gen import _checks
from semifoot_gen._liveness import Watch
from semifoot_gen.reporting import checksums, outputs
from semifoot_gen.analysis.continuation import continuation, error_gait, set_parameter  # noqa: F401  (continuation: re-exported)
from semifoot_gen.analysis.gait import check_find_options, find_gait
from semifoot_gen.controllers import UVPDW, Passive
from semifoot_gen.analysis.engine import check_axis
from semifoot_gen.errors import CapabilityError, InputError
from semifoot_gen.models.registry import model_of

# A map trades the last digits for speed: integration rtol 1e-10 and Newton
# tolerance 1e-9 (find_gait's own defaults are 1e-12 and 1e-11); a point the
# row's continuation misses is searched by walking from the model's guesses
# (search="walk": cheap where there is no gait, and rows continue anyway);
# point_timeout [s] bounds the wall-clock time of one point (status "timeout" past it).
MAP_FIND_DEFAULTS = dict(rtol=1e-10, atol=1e-12, tol=1e-9, settle_steps=10, search="walk", point_timeout=120.0)

FIELDS = ("period", "step_length", "speed", "alpha", "energy_loss", "max_multiplier", "residual", "balance_residual")


# ------------------------------------------------------------------ maps
@dataclasses.dataclass(frozen=True)
class GaitMap:
    """UVPDW (or passive) gaits over R [m] x phi [rad]; every array has shape (len(R), len(phi)).

    ``provenance``: the record written into saved files (parameters with R
    swept, the axes R and phi, the options, the controller, the model); not
    an array, so not in :meth:`as_arrays`.
    """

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
    provenance: dict = dataclasses.field(default=None, compare=False, repr=False)

    def as_arrays(self) -> dict:
        return {f.name: np.asarray(getattr(self, f.name)) for f in dataclasses.fields(self) if f.name != "provenance"}

    def items(self):
        return self.as_arrays().items()

    def save(self, path) -> None:
        """Write every array and the provenance to an .npz, atomically (outputs.save_npz; ``load`` reads it back)."""
        meta = self.provenance or outputs.provenance(kind="gait_map", grid={"R": self.R, "phi": self.phi})
        outputs.save_npz(path, self.as_arrays(), meta)

    @classmethod
    def load(cls, path) -> "GaitMap":
        """A map written by :meth:`save` or ``semifoot gait-map``; optional members may be missing (NaN).

        Every member is checked against the checksum in the provenance: a file damaged after it was written
        (cut short, a member overwritten) raises IntegrityError (an InputError) naming it.
        """
        try:
            if zipfile.is_zipfile(path):
                checksums.verify_npz(path)  # every member against its checksum (IntegrityError naming the file)
            z = np.load(path, allow_pickle=False)
            if not isinstance(z, np.lib.npyio.NpzFile):
                raise ValueError("a single array, not an .npz archive")
            with z:
                kw = {f.name: z[f.name] for f in dataclasses.fields(cls) if f.name in z.files and f.name != "provenance"}
                meta = json.loads(str(z["provenance"])) if "provenance" in z.files else None
        except checksums.IntegrityError:
            raise
        except (ValueError, EOFError, zipfile.BadZipFile) as exc:  # not an .npz, a torn file, pickled members
            raise InputError(f"cannot read {path} as a gait map: {exc}") from None
        missing = [k for k in ("R", "phi", "exists", "status") if k not in kw]
        if missing:
            raise InputError(f"{path} is not a gait map: no {', '.join(missing)}")
        shape = (kw["R"].size, kw["phi"].size)
        for k in FIELDS:
            kw.setdefault(k, np.full(shape, np.nan))
        kw.setdefault("stable", kw["exists"] & (np.nan_to_num(kw["max_multiplier"], nan=np.inf) < 1.0))
        kw.setdefault("state", np.full(shape + (0,), np.nan))
        kw["seconds"] = float(kw["seconds"]) if "seconds" in kw else math.nan
        return cls(**kw, provenance=meta)


def _row(params, controller, axis, r, values, find_kw, stop):
    """One map row: continuation along ``axis`` (phi, or gamma for Passive) at foot radius r; never raises.

    ``stop`` (a threading.Event) is checked before each point; once set the row returns what it has.
    """
    out = []
    last = None
    p_r = params.replace(**{foot_field(params): float(r)})
    for v in values:
        if stop.is_set():
            break
        try:
            p, c = set_parameter(p_r, controller, axis, v)
            g = find_gait(p, c, guess=last, stop=stop, **find_kw) if last is not None else None
            if (g is None or not g.converged) and not stop.is_set():
                g = find_gait(p, c, stop=stop, **find_kw)
        except Exception as exc:  # noqa: BLE001  (a point's failure is data)
            g = error_gait(model_of(params), exc)
        out.append(g)
        last = g if g.converged else None
    return out


def _check(params, R, phi, controller, workers, find_kw):
    """(R, phi, controller, axis) validated, with the options checked on the first point."""
    Rs = np.asarray(_checks.angles(R, "R", 0.0, math.inf, hi_open=False), float)
    ph = np.asarray(_checks.angles(phi, "phi", 0.0, math.pi / 4, lo_open=True), float)
    if Rs.ndim != 1 or ph.ndim != 1 or Rs.size == 0 or ph.size == 0:
        raise InputError(f"R and phi must be non-empty 1-D arrays; got shapes {Rs.shape} and {ph.shape}")
    if isinstance(workers, bool) or not (isinstance(workers, int) and workers >= 1):
        raise InputError(f"workers={workers!r} must be an integer >= 1")
    model_of(params)
    if "stop" in find_kw:
        raise InputError("stop= is gait_map's own (Ctrl-C); it cannot be given in the find_gait options")
    _checks.check_grid_memory(Rs.size * ph.size, 8 * (len(FIELDS) + 16), "the R x phi gait map")
    foot = foot_field(params)
    check_axis(params, foot, Rs)  # the model's own range of the foot size, before any work
    ctrl = default_controller(params, float(ph[0])) if controller is None else controller
    axis = "gamma" if getattr(ctrl, "name", None) == "passive" else "phi"
    # options and the controller are checked once here, so a bad keyword is an error, not a map of errors
    p0, c0 = set_parameter(params.replace(**{foot: float(Rs[0])}), ctrl, axis, ph[0]) if dataclasses.is_dataclass(ctrl) \
        else (params, ctrl)
    check_find_options(p0, c0, **find_kw)
    return Rs, ph, ctrl, axis


def _run_rows(row, Rs, n_cols, workers, progress):
    """The rows on a thread pool; Ctrl-C sets the stop event, cancels what has not started and re-raises."""
    from tqdm import tqdm

    stop = threading.Event()
    rows = [None] * Rs.size
    pool = ThreadPoolExecutor(max_workers=workers)
    watch = Watch("gait map", enabled=progress)
    try:
        with tqdm(total=Rs.size * n_cols, desc="gait map", unit="pt", disable=None if progress else True) as bar:
            futs = {pool.submit(row, r, stop): i for i, r in enumerate(Rs)}
            pending = set(futs)
            while pending:
                done, pending = wait(pending, timeout=0.2, return_when=FIRST_COMPLETED)
                for f in done:
                    rows[futs[f]] = f.result()
                    bar.update(n_cols)
                    watch.tick()
                watch.check(lambda: _waiting(futs, pending, Rs))
    except BaseException:
        stop.set()
        pool.shutdown(wait=False, cancel_futures=True)
        raise
    pool.shutdown(wait=True)
    return rows


def _waiting(futs, pending, Rs) -> str:
    running = sorted(futs[f] for f in pending if f.running())
    where = ", ".join(f"{Rs[i]:g}" for i in running[:4]) + (" ..." if len(running) > 4 else "")
    return (f"the rows at R = {where} ({len(pending)} rows left): numba compiling on first use, or a slow point "
            "(each point is bounded by point_timeout)")


def foot_field(params) -> str:
    """The model's foot-size field (R, or the convex model's rho0); CapabilityError for a model without one."""
    model = model_of(params)
    if model.foot_field is None:
        raise CapabilityError(f"the {model.name} model has no foot-size field to sweep")
    return model.foot_field


def default_controller(params, phi: float):
    """UVPDW(phi) on level ground, or Passive() (slope phi) for a model that walks passively only."""
    return UVPDW(phi=phi) if model_of(params).default_controller == "uvpdw" else Passive()


def gait_map(params, R, phi, controller=None, *, progress: bool = True, workers: int = 2, **find_kw) -> GaitMap:
    """Gaits over the grid R [m] (the model's foot size: R, or rho0) x phi [rad] (UVPDW on level ground by default).

    With a :class:`Passive` controller (the default of a passive-only model) the second axis is the slope: the
    point (R[i], phi[j]) uses gamma = phi[j].  Rows run in parallel on
    ``workers`` threads with a progress bar.  Other keywords go to
    :func:`find_gait` (defaults: ``MAP_FIND_DEFAULTS``, including
    ``point_timeout`` [s] per point) and are checked before any work
    (InputError for an unknown or bad one).  Ctrl-C stops within about a
    second (KeyboardInterrupt is re-raised).  The result's ``provenance``
    records the parameters, the axes, the options, the controller and the model.
    """
    model = model_of(params)
    find_kw = {**MAP_FIND_DEFAULTS, **find_kw}
    Rs, ph, ctrl, axis = _check(params, R, phi, controller, workers, find_kw)

    def row(r, stop):
        return _row(params, ctrl, axis, r, ph, find_kw, stop)

    t0 = time.perf_counter()
    rows = _run_rows(row, Rs, ph.size, workers, progress)
    secs = time.perf_counter() - t0
    arr, state, exists, status = _collect(model, rows, (Rs.size, ph.size))
    stable = exists & (np.nan_to_num(arr["max_multiplier"], nan=np.inf) < 1.0)
    meta = outputs.provenance(params, kind="gait_map", grid={"R": Rs, "phi": ph}, options={"find_gait": find_kw},
                              controller=repr(ctrl), model=model.name, second_axis=axis,
                              note="rows R [m], columns phi [rad] (gamma for Passive)")
    return GaitMap(Rs, ph, exists, stable, status.astype(str), state, arr["period"], arr["step_length"], arr["speed"],
                   arr["alpha"], arr["energy_loss"], arr["max_multiplier"], arr["residual"], arr["balance_residual"], secs,
                   meta)


def _collect(model, rows, shape):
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
    return arr, state, exists, status
