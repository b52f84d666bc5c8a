"""Plain-data outputs (NPZ, CSV, JSON) that record their parameters and the toolchain.

Every file written here carries a ``provenance`` record: the package
version, the kernel manifest (SymPy version and hash of the derive sources
the kernels came from), the numpy/numba versions, the parameters and the grid.
Files are byte-deterministic: NPZ members get a fixed timestamp, JSON keys
are sorted, floats are written with ``repr`` precision.
"""

from __future__ import annotations

import dataclasses
import io
import json
import math
import zipfile
from pathlib import Path

import numpy as np

ZIP_EPOCH = (1980, 1, 1, 0, 0, 0)


def toolchain() -> dict:
    """Versions of everything that shapes the numbers."""
    import numba

    import semifoot_gen
    from semifoot_gen._kernels import MANIFEST

    return {
        "semifoot_gen": semifoot_gen.__version__,
        "kernel_api": MANIFEST.get("kernel_api"),
        "kernels_sympy": MANIFEST.get("sympy"),
        "kernels_derive_sha256": MANIFEST.get("derive_sha256"),
        "numpy": np.__version__,
        "numba": numba.__version__,
    }


def params_record(params) -> dict:
    """``{"model": class name, field: value, ...}`` of a parameter dataclass."""
    rec = {"model": type(params).__name__}
    rec.update({f.name: getattr(params, f.name) for f in dataclasses.fields(params)})
    return rec


def jsonable(x):
    """Convert numpy scalars/arrays and tuples into JSON types (NaN/inf as strings)."""
    if isinstance(x, dict):
        return {str(k): jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [jsonable(v) for v in x]
    if isinstance(x, np.ndarray):
        return [jsonable(v) for v in x.tolist()]
    if isinstance(x, (np.bool_, bool)):
        return bool(x)
    if isinstance(x, (np.integer,)):
        return int(x)
    if isinstance(x, (np.floating, float)):
        f = float(x)
        return f if math.isfinite(f) else str(f)
    if isinstance(x, (np.complexfloating, complex)):
        return {"re": jsonable(x.real), "im": jsonable(x.imag)}
    return x


def dumps(obj) -> str:
    return json.dumps(jsonable(obj), indent=2, sort_keys=True, ensure_ascii=False) + "\n"


def save_npz(path, arrays: dict, meta: dict) -> Path:
    """Write ``arrays`` plus ``meta`` (as a JSON string array ``provenance``), deterministically.

    Read back with ``np.load(path)``; ``json.loads(str(f["provenance"]))`` gives the record.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    members = dict(arrays)
    members["provenance"] = np.array(dumps(meta))
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as zf:
        for name in sorted(members):
            buf = io.BytesIO()
            np.lib.format.write_array(buf, np.asanyarray(members[name]), allow_pickle=False)
            info = zipfile.ZipInfo(name + ".npy", date_time=ZIP_EPOCH)
            info.compress_type = zipfile.ZIP_DEFLATED
            info.external_attr = 0o644 << 16
            zf.writestr(info, buf.getvalue())
    return path


def load_provenance(path) -> dict:
    with np.load(path, allow_pickle=False) as f:
        return json.loads(str(f["provenance"]))


def save_csv(path, columns: dict, meta: dict) -> Path:
    """Columns of equal length; ``# key: json`` header lines carry ``meta``."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    names = list(columns)
    cols = [np.asarray(columns[n]).reshape(-1) for n in names]
    lines = [f"# {k}: {json.dumps(jsonable(v), sort_keys=True)}" for k, v in sorted(meta.items())]
    lines.append(",".join(names))
    for row in zip(*cols):
        lines.append(",".join(repr(float(v)) for v in row))
    path.write_text("\n".join(lines) + "\n")
    return path


def load_csv_meta(path) -> dict:
    meta = {}
    for line in Path(path).read_text().splitlines():
        if not line.startswith("# "):
            break
        key, _, val = line[2:].partition(": ")
        meta[key] = json.loads(val)
    return meta
