"""A store of independent rows (one per cell of a mesh or a basin slice) for the atlas engine, and its layout.

A :class:`RowSpec` is an atlas over one axis, ``cell`` (0 .. N-1), chunked
into contiguous runs of cells.  Its inputs (the cells' states and whatever
else decides each row) travel with the spec to the workers; the fingerprint
holds their SHA-256 and shape, with the problem's settings (``problem``, plain
JSON data), so a store made for another problem or another mesh is refused
with the differences named, and a rerun of the same problem resumes it.  The
rows are independent (each cell's numbers depend on that cell alone), so the
chunking does not change them.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json

import numpy as np

from semifoot_gen._checks import count
from semifoot_gen.atlases.meta import versions
from semifoot_gen.atlases.spec import AtlasSpec, _plain
from semifoot_gen.atlases.store import MARKER, STATUS_WIDTH, SUMS
from semifoot_gen.errors import InputError

ROWS_FORMAT = 1
AXIS = "cell"


@dataclasses.dataclass(frozen=True, eq=False)
class RowSpec(AtlasSpec):
    """Rows of ``kind`` for the cells 0..N-1; ``inputs`` {name: array with N rows}, ``problem`` the settings."""

    kind: str = ""
    problem: dict = dataclasses.field(default_factory=dict)
    inputs: dict = dataclasses.field(default_factory=dict)
    objects: dict = dataclasses.field(default_factory=dict)  # passed to the workers as they are; ``problem`` describes them

    def fingerprint(self) -> dict:
        ctl = {"type": type(self.controller).__name__}
        if dataclasses.is_dataclass(self.controller):
            ctl.update({f.name: _plain(getattr(self.controller, f.name)) for f in dataclasses.fields(self.controller)})
        return {
            "format": ROWS_FORMAT, "kind": self.kind, "model": type(self.params).__name__,
            "params": {f.name: _plain(getattr(self.params, f.name)) for f in dataclasses.fields(self.params)},
            "controller": ctl, "problem": self.problem, "chunk": list(self.chunk),
            "inputs": {k: f"{np.shape(v)} sha256 {digest(v)[:16]}" for k, v in sorted(self.inputs.items())},
        }

    @property
    def cells(self) -> int:
        return self.shape[0]

    def region(self, index) -> slice:
        return self.slices(index)[0]


def digest(arr) -> str:
    a = np.ascontiguousarray(arr)
    return hashlib.sha256(str(a.dtype).encode() + str(a.shape).encode() + a.tobytes()).hexdigest()


def make_row_spec(params, controller, kind: str, problem: dict, inputs: dict, chunk, default_chunk: int,
                  objects=None) -> RowSpec:
    """A RowSpec over the N rows of ``inputs`` (every array has N rows) in chunks of ``chunk`` cells."""
    n = {int(np.shape(v)[0]) for v in inputs.values()}
    if len(n) != 1 or min(n) < 1:
        raise InputError(f"{kind}: the inputs must share one number of rows >= 1; got {sorted(n)}")
    (n,) = n
    c = default_chunk if chunk is None else count(chunk, "chunk", "cells per chunk")
    return RowSpec(params, controller, (AXIS,), (np.arange(n, dtype=float),), ("cells",), (min(c, n),),
                   {}, kind, problem, {k: np.asarray(v) for k, v in inputs.items()}, dict(objects or {}))


def template(spec: RowSpec, empty: dict, dims: dict, attrs: dict, units: dict, descriptions: dict):
    """(Dataset, encoding) of the empty store: the arrays of ``empty`` (N rows each) chunked along the cells."""
    import dask.array as da
    import xarray as xr

    ch = spec.chunk[0]
    data = {k: (dims.get(k, (AXIS,)), da.from_array(arr, chunks=(ch,) + arr.shape[1:])) for k, arr in empty.items()}
    data[MARKER] = ((f"chunk_{AXIS}",), da.from_array(np.zeros(spec.grid, np.int32), chunks=(1,)))
    data[SUMS] = ((f"chunk_{AXIS}",), da.from_array(np.full(spec.grid, "", dtype="<U64"), chunks=(1,)))
    ds = xr.Dataset(data, coords={AXIS: np.arange(spec.cells)}, attrs=attrs)
    for k, var in ds.data_vars.items():
        var.attrs.update({"units": units.get(k, ""), "description": descriptions.get(k, "")})
    keep = [k for k, arr in empty.items() if arr.dtype.kind in "iub U"] + [MARKER, SUMS]
    return ds, {k: {"_FillValue": None} for k in keep}


def status_array(n: int) -> np.ndarray:
    return np.full(n, "", dtype=f"<U{STATUS_WIDTH}")


def statuses(texts) -> np.ndarray:
    """The rows' status texts as the store's fixed-width strings (cut to STATUS_WIDTH)."""
    return np.asarray([t[:STATUS_WIDTH] for t in texts], dtype=f"<U{STATUS_WIDTH}")


def attributes(spec: RowSpec, title: str) -> dict:
    """The Dataset's attrs (plain strings and numbers; structured ones as JSON), headed by ``title``."""
    fp = spec.fingerprint()
    return {"title": f"semifoot_gen {title}", "model": fp["model"], "params": json.dumps(fp["params"], sort_keys=True),
            "controller": json.dumps(fp["controller"], sort_keys=True),
            "problem": json.dumps(spec.problem, sort_keys=True), "chunk_shape": list(spec.chunk),
            "versions": json.dumps(versions(), sort_keys=True)}


def read_rows(path, names) -> dict:
    """The arrays ``names`` of a filled row store (every chunk verified against its digest)."""
    from semifoot_gen.atlases.store import open_atlas

    ds = open_atlas(path)
    try:
        return {k: np.asarray(ds[k].values) for k in names}
    finally:
        ds.close()
