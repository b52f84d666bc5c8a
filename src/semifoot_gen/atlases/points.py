"""One atlas chunk, computed where it runs (a Dask worker): gaits point by point, never raising for a point.

The gait atlas's worker module for the atlas engine (engine.py documents the
protocol: LABEL, warm, run_chunk, sizes_of, template, attributes).

Seeding: along the fastest axis, each point starts Newton from the gait of
the previous point when that one converged (natural-parameter continuation,
so a family is followed through its unstable stretches), and falls back to
find_gait's default search when that fails; the first point of each line
uses the default search.  This is gait_map's rule, so a chunk made of whole
lines gives gait_map's numbers.
"""

from __future__ import annotations

import time

import numpy as np

from semifoot_gen import ParameterError, find_gait

import semifoot_gen.atlases.meta as meta
import semifoot_gen.atlases.store as store
from semifoot_gen.atlases.spec import AtlasSpec
from semifoot_gen.atlases.store import FLOATS, STATUS_WIDTH

LABEL = "atlas"


def _one_line(exc: BaseException) -> str:
    return " ".join(str(exc).split()) or type(exc).__name__


def solve_point(spec: AtlasSpec, coords: dict, seed):
    """(gait or None, status) at one point; every failure becomes a status."""
    try:
        p, c = spec.point(coords)
    except ParameterError as exc:
        return None, f"invalid: {_one_line(exc)}"
    try:
        g = find_gait(p, c, guess=seed, **spec.find_kw) if seed is not None else None
        if g is None or not g.converged:
            g = find_gait(p, c, **spec.find_kw)
    except Exception as exc:  # noqa: BLE001  (a point's failure is data, as in gait_map)
        return None, f"error: {type(exc).__name__}"
    return g, str(g.status)


def _empty(shape: tuple, sizes: dict) -> dict:
    out = {k: np.full(shape, np.nan) for k in FLOATS}
    out["state"] = np.full(shape + (sizes["state"],), np.nan)
    out["multipliers_real"] = np.full(shape + (sizes["multiplier"],), np.nan)
    out["multipliers_imag"] = np.full(shape + (sizes["multiplier"],), np.nan)
    out["exists"] = np.zeros(shape, bool)
    out["stable"] = np.zeros(shape, bool)
    out["status"] = np.full(shape, "", dtype=f"<U{STATUS_WIDTH}")
    return out


def _record(out: dict, j: tuple, g, status: str, sizes: dict) -> bool:
    """Store gait ``g`` at local index ``j``; True if it is a converged gait (a seed for the next point)."""
    if g is not None and g.converged:
        state, mult = np.asarray(g.state, float), np.asarray(g.multipliers, complex)
        if state.size != sizes["state"] or mult.size != sizes["multiplier"]:
            out["status"][j] = f"error: {state.size} states, {mult.size} multipliers (store: {sizes})"[:STATUS_WIDTH]
            return False
        out["state"][j] = state
        out["multipliers_real"][j] = mult.real
        out["multipliers_imag"][j] = mult.imag
        for k in FLOATS:
            out[k][j] = float(getattr(g, k))
        out["exists"][j] = True
        out["stable"][j] = bool(g.stable)
    out["status"][j] = status[:STATUS_WIDTH]
    return g is not None and g.converged


def run_chunk(spec: AtlasSpec, index: tuple, sizes: dict) -> dict:
    """The arrays of chunk ``index`` (shapes: the chunk's region), its index and compute time."""
    t0 = time.perf_counter()
    region = spec.slices(index)
    vals = [v[s] for v, s in zip(spec.values, region)]
    shape = tuple(v.size for v in vals)
    out = _empty(shape, sizes)
    seed = None
    for j in np.ndindex(*shape):
        if j[-1] == 0:
            seed = None  # a new line along the fastest axis
        coords = {n: v[i] for n, v, i in zip(spec.names, vals, j)}
        g, status = solve_point(spec, coords, seed)
        seed = g if _record(out, j, g, status, sizes) else None
    return {"index": tuple(index), "arrays": out, "seconds": time.perf_counter() - t0, "points": int(np.prod(shape))}


def warm(spec: AtlasSpec) -> dict:
    """Compile (or load from numba's cache) the kernels in this process: one find_gait at the first point.

    Returns the array sizes of the model (state and multiplier counts) and the seconds it took.
    Bad find_gait options raise here (InputError), before any chunk runs.
    """
    t0 = time.perf_counter()
    p, c = spec.first_point()
    g = find_gait(p, c, **spec.find_kw)
    return {"state": int(np.asarray(g.state).size), "multiplier": int(np.asarray(g.multipliers).size),
            "seconds": time.perf_counter() - t0}


def sizes_of(group) -> dict:
    """The model's array sizes (state and multiplier counts) read from an existing store's arrays."""
    return store.sizes_of(group)


def template(spec: AtlasSpec, sizes: dict, attrs: dict):
    """(Dataset, encoding) of the empty gait-atlas store (store.create writes it)."""
    return store._template(spec, sizes, attrs)


def attributes(spec: AtlasSpec) -> dict:
    """The gait atlas's Dataset attrs (units, parameters, model, controller, options, versions)."""
    return meta.attributes(spec)
