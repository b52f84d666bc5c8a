"""The atlas store: an xarray Dataset in a Zarr (v2 format) directory, written one chunk at a time.

Layout: one Zarr chunk per atlas chunk in every variable, so a chunk's write
replaces whole chunk files (zarr's local store writes each file to a
temporary name and renames it: a file is old or new, never torn).  A chunk
counts as done only when its entry of ``chunk_writes`` (one Zarr chunk per
atlas chunk) is > 0; that entry is written last, after every variable, so a
run killed at any moment leaves chunks that are complete or not marked
(and recomputed).  ``chunk_writes`` counts the completed writes of each
chunk: after any sequence of interruptions and resumes it is 1 everywhere.

The store itself appears atomically: the empty template is written into a
temporary directory and renamed into place.  While a run writes, it holds
an advisory lock (``fcntl.flock`` on the store directory; the kernel drops it
when the process dies), so two runs cannot fill one store at once.
"""

from __future__ import annotations

import contextlib
import json
import os
import shutil
import uuid
from pathlib import Path

import numpy as np

from semifoot_gen import InputError

from semifoot_gen.atlases.spec import AtlasSpec, canonical, differences

STATUS_WIDTH = 64
FLOATS = ("period", "step_length", "speed", "alpha", "energy_loss", "max_multiplier", "residual", "balance_residual")
UNITS = {
    "period": "s", "step_length": "m", "speed": "m/s", "alpha": "rad", "energy_loss": "J", "max_multiplier": "1",
    "residual": "rad, rad/s (max |P(x) - x|)", "balance_residual": "J", "multipliers_real": "1", "multipliers_imag": "1",
    "state": "rad (angles), rad/s (rates)",
}
DESCRIPTIONS = {
    "state": "post-impact state of the gait (model's state order)",
    "period": "step period", "step_length": "advance of the contact point per step", "speed": "step_length / period",
    "alpha": "half inter-leg angle at heel-strike", "energy_loss": "|Delta E| per step (impacts)",
    "max_multiplier": "max |Floquet multiplier|", "residual": "Newton residual at the returned state",
    "balance_residual": "energy input - energy loss per step",
    "multipliers_real": "Floquet multipliers, real part", "multipliers_imag": "Floquet multipliers, imaginary part",
    "exists": "a period-1 gait was found (Newton converged)", "stable": "exists and max |multiplier| < 1",
    "status": "'converged' or why there is no gait ('' = chunk not computed yet)",
    "chunk_writes": "completed writes of each atlas chunk (0 = not done; 1 after any interruptions and resumes)",
}
MARKER = "chunk_writes"
# Zarr v2 layout: its fixed-width unicode strings (status) are part of the spec; zarr v3 has none yet
ZARR_FORMAT = 2
ATTR = "semifoot_atlas"  # the canonical fingerprint (JSON)


def store_path(store) -> Path:
    if not isinstance(store, (str, os.PathLike)):
        raise InputError(f"store must be a directory path (str or Path); got {type(store).__name__}")
    return Path(store)


def read_fingerprint(path: Path):
    """The stored fingerprint, None if ``path`` does not exist; InputError if it is not an atlas store."""
    if not path.exists():
        return None
    meta = path / ".zattrs"
    try:
        return json.loads(json.loads(meta.read_text())[ATTR])
    except (OSError, ValueError, KeyError, TypeError):
        raise InputError(f"{path} exists and is not a semifoot atlas store (no {ATTR} attribute in {meta})") from None


def refuse_if_different(path: Path, stored: dict, spec: AtlasSpec) -> None:
    diffs = differences(stored, spec.fingerprint())
    if diffs:
        raise InputError(f"store {path} holds a different atlas, refusing to write into it ({'; '.join(diffs)}); "
                         "rerun with its settings to resume it, or give another store")


def _template(spec: AtlasSpec, sizes: dict, attrs: dict):
    import dask.array as da
    import xarray as xr

    dims, shape, ch = list(spec.names), spec.shape, spec.chunk
    ns, nm = sizes["state"], sizes["multiplier"]
    data = {k: (dims, da.full(shape, np.nan, chunks=ch)) for k in FLOATS}
    data["state"] = (dims + ["component"], da.full(shape + (ns,), np.nan, chunks=ch + (ns,)))
    for part in ("real", "imag"):
        data[f"multipliers_{part}"] = (dims + ["multiplier"], da.full(shape + (nm,), np.nan, chunks=ch + (nm,)))
    data["exists"] = (dims, da.zeros(shape, dtype=bool, chunks=ch))
    data["stable"] = (dims, da.zeros(shape, dtype=bool, chunks=ch))
    data["status"] = (dims, da.full(shape, "", dtype=f"<U{STATUS_WIDTH}", chunks=ch))
    data[MARKER] = ([f"chunk_{n}" for n in dims], da.zeros(spec.grid, dtype=np.int32, chunks=(1,) * len(dims)))
    coords = {n: (n, v, {"units": attrs["axis_units"].get(n, "")}) for n, v in zip(spec.names, spec.values)}
    coords["component"] = np.arange(ns)
    coords["multiplier"] = np.arange(nm)
    ds = xr.Dataset(data, coords=coords, attrs={k: v for k, v in attrs.items() if k != "axis_units"})
    for k, var in ds.data_vars.items():
        var.attrs.update({"units": UNITS.get(k, ""), "description": DESCRIPTIONS.get(k, "")})
    # no fill-value masking for flags, counters and strings: their zero / "" is a value
    encoding = {k: {"_FillValue": None} for k in ("exists", "stable", "status", MARKER)}
    return ds, encoding


def create(path: Path, spec: AtlasSpec, sizes: dict, attrs: dict, template=None) -> None:
    """Write the empty store (metadata and coordinates only) atomically: into a temporary sibling, then rename.

    ``template``: (spec, sizes, attrs) -> (Dataset, encoding) of another kind of store (default the gait atlas's).
    """
    attrs = {ATTR: canonical(spec.fingerprint()), "state_size": sizes["state"], **attrs}
    ds, encoding = (template or _template)(spec, sizes, attrs)
    tmp = path.with_name(f".{path.name}.tmp-{uuid.uuid4().hex[:8]}")
    try:
        ds.to_zarr(tmp, mode="w-", compute=False, consolidated=False, zarr_format=ZARR_FORMAT, encoding=encoding)
        os.rename(tmp, path)
    except OSError as exc:
        raise InputError(f"cannot create the atlas store {path}: {exc.strerror or exc}") from None
    finally:
        if tmp.exists():
            shutil.rmtree(tmp, ignore_errors=True)


@contextlib.contextmanager
def lock(path: Path):
    """Hold the store's write lock (flock on the directory itself); InputError if another run holds it."""
    import fcntl

    fd = os.open(path, os.O_RDONLY)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            raise InputError(f"another atlas run is writing into {path} (it holds the store's lock)") from None
        yield
    finally:
        os.close(fd)


def open_group(path: Path):
    import zarr

    return zarr.open_group(str(path), mode="r+", zarr_format=ZARR_FORMAT)


def sizes_of(group) -> dict:
    return {"state": int(group["state"].shape[-1]), "multiplier": int(group["multipliers_real"].shape[-1])}


def pending(group, spec: AtlasSpec) -> list:
    """Chunk indices whose marker is 0 (never completed), in grid order."""
    done = np.asarray(group[MARKER][...])
    return [idx for idx in spec.chunks() if done[idx] == 0]


def open_arrays(group) -> dict:
    """The store's zarr arrays by name, opened once (their metadata is read once per run, not per chunk)."""
    return {name: arr for name, arr in group.arrays()}


def write_chunk(arrays: dict, spec: AtlasSpec, index: tuple, values: dict) -> None:
    """Every variable of one chunk, then its marker (last: the chunk is complete or not marked)."""
    region = spec.slices(index)
    for name, data in values.items():
        arrays[name][region] = data
    marker = arrays[MARKER]
    marker[index] = int(marker[index]) + 1


def open_atlas(store):
    """The atlas in ``store`` as an xarray Dataset (lazily loaded; ``.load()`` reads it all)."""
    import xarray as xr

    path = store_path(store)
    read_fingerprint(path)
    if not path.exists():
        raise InputError(f"no atlas store at {path}")
    return xr.open_zarr(path, consolidated=False, chunks=None, zarr_format=ZARR_FORMAT)


def chunks_done(store) -> tuple:
    """(done, total) chunks of a store."""
    import zarr

    group = zarr.open_group(str(store_path(store)), mode="r", zarr_format=ZARR_FORMAT)
    done = np.asarray(group[MARKER][...])
    return int(np.count_nonzero(done)), int(done.size)
