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
from semifoot_gen.reporting.outputs import write_error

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
    "chunk_sha256": "SHA-256 of the chunk's files in every variable ('' = not done), checked on open and resume",
    "chunk_writes": "completed writes of each atlas chunk (0 = not done; 1 after any interruptions and resumes)",
}
MARKER = "chunk_writes"
SUMS = "chunk_sha256"  # per atlas chunk: SHA-256 of its files in every variable, written just before the marker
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
    data[SUMS] = ([f"chunk_{n}" for n in dims], da.full(spec.grid, "", dtype="<U64", chunks=(1,) * len(dims)))
    coords = {n: (n, v, {"units": attrs["axis_units"].get(n, "")}) for n, v in zip(spec.names, spec.values)}
    coords["component"] = np.arange(ns)
    coords["multiplier"] = np.arange(nm)
    ds = xr.Dataset(data, coords=coords, attrs={k: v for k, v in attrs.items() if k != "axis_units"})
    for k, var in ds.data_vars.items():
        var.attrs.update({"units": UNITS.get(k, ""), "description": DESCRIPTIONS.get(k, "")})
    # no fill-value masking for flags, counters and strings: their zero / "" is a value
    encoding = {k: {"_FillValue": None} for k in ("exists", "stable", "status", MARKER, SUMS)}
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
        raise write_error(path, exc) from None
    finally:
        if tmp.exists():
            shutil.rmtree(tmp, ignore_errors=True)


def lock(path: Path):
    """The store's write lock (a ``.NAME.lock`` file beside it, naming the holder); BusyError if another run has it."""
    from semifoot_gen._locks import exclusive

    path.parent.mkdir(parents=True, exist_ok=True)
    return exclusive(path.parent / f".{path.name}.lock", f"the atlas store {path}")


def open_group(path: Path):
    import zarr

    return zarr.open_group(str(path), mode="r+", zarr_format=ZARR_FORMAT)


def sizes_of(group) -> dict:
    return {"state": int(group["state"].shape[-1]), "multiplier": int(group["multipliers_real"].shape[-1])}


def pending(group, spec: AtlasSpec, path: Path, say=None) -> list:
    """Chunk indices not completed (marker 0) or whose files do not verify, in grid order.

    ``say(text)`` is told about each chunk that was complete but does not verify (it is recomputed).
    """
    done = np.asarray(group[MARKER][...])
    out = []
    arrays = open_arrays(group)
    for idx in spec.chunks():
        if done[idx] == 0:
            out.append(idx)
        elif not verifies(path, arrays, idx):
            out.append(idx)
            if say is not None:
                say(f"chunk {idx} ({_region(spec, idx)}) does not verify (its files changed after it was written); "
                    "recomputing it")
    return out


def _chunk_files(path: Path, arrays: dict, index: tuple):
    """(name, file) of every variable's chunk file of atlas chunk ``index`` (the marker and sums excluded)."""
    for name in sorted(arrays):
        arr = arrays[name]
        if name in (MARKER, SUMS) or arr.ndim < len(index) or name in arr.attrs.get("_ARRAY_DIMENSIONS", [])[:1]:
            continue
        key = arr.metadata.encode_chunk_key(tuple(index) + (0,) * (arr.ndim - len(index)))
        yield name, path / name / key


def digest(path: Path, arrays: dict, index: tuple) -> str:
    """SHA-256 over the bytes of chunk ``index`` in every variable (an absent file, zarr's all-fill chunk, counts too)."""
    import hashlib

    h = hashlib.sha256()
    for name, f in _chunk_files(path, arrays, index):
        try:
            data = f.read_bytes()
        except FileNotFoundError:
            data = b"<absent>"
        h.update(f"{name}:{len(data)}:".encode() + data)
    return h.hexdigest()


def verifies(path: Path, arrays: dict, index: tuple) -> bool:
    """The chunk's files hash to its recorded digest (a store written before digests existed: True)."""
    if SUMS not in arrays:
        return True
    return str(arrays[SUMS][index]) == digest(path, arrays, index)


def _region(spec: AtlasSpec, index) -> str:
    return ", ".join(f"{n} {v[s][0]:g}..{v[s][-1]:g}" for n, v, s in zip(spec.names, spec.values, spec.slices(index)))


def open_arrays(group) -> dict:
    """The store's zarr arrays by name, opened once (their metadata is read once per run, not per chunk)."""
    return {name: arr for name, arr in group.arrays()}


def write_chunk(arrays: dict, spec: AtlasSpec, index: tuple, values: dict, path: Path) -> None:
    """Every variable of one chunk, its digest, then its marker (last: the chunk is complete or not marked)."""
    region = spec.slices(index)
    try:
        for name, data in values.items():
            arrays[name][region] = data
        if SUMS in arrays:
            arrays[SUMS][index] = digest(path, arrays, index)
        marker = arrays[MARKER]
        marker[index] = int(marker[index]) + 1
    except OSError as exc:  # a full disk: the chunk stays unmarked (recomputed on resume), zarr removed its partial file
        raise write_error(path, exc) from None


def open_atlas(store, verify: bool = True):
    """The atlas in ``store`` as an xarray Dataset (lazily loaded; ``.load()`` reads it all).

    ``verify``: every completed chunk's files are hashed against the digest recorded when it was written;
    InputError naming the first chunk that does not verify (a truncated or overwritten chunk file).
    """
    import xarray as xr
    import zarr

    path = store_path(store)
    read_fingerprint(path)
    if not path.exists():
        raise InputError(f"no atlas store at {path}")
    if verify:
        group = zarr.open_group(str(path), mode="r", zarr_format=ZARR_FORMAT)
        arrays = open_arrays(group)
        done = np.asarray(arrays[MARKER][...])
        for index in zip(*np.nonzero(done)):
            index = tuple(int(i) for i in index)
            if not verifies(path, arrays, index):
                raise InputError(f"atlas store {path}: chunk {index} does not verify (its files changed after it was "
                                 "written: truncated or overwritten); rerun the same `semifoot atlas` to recompute it")
    return xr.open_zarr(path, consolidated=False, chunks=None, zarr_format=ZARR_FORMAT)


def chunks_done(store) -> tuple:
    """(done, total) chunks of a store."""
    import zarr

    group = zarr.open_group(str(store_path(store)), mode="r", zarr_format=ZARR_FORMAT)
    done = np.asarray(group[MARKER][...])
    return int(np.count_nonzero(done)), int(done.size)
