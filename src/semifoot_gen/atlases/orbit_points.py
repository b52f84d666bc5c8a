"""One orbit-diagram chunk where it runs (a Dask worker or a thread), and the store's layout.

The atlas engine (engine.run) takes this module as its ``worker``: warm,
run_chunk, template, attributes and sizes_of are its interface.
"""

from __future__ import annotations

import json
import time

import numpy as np

from semifoot_gen.analysis.orbit import walk_line, walk_solver
from semifoot_gen.atlases.meta import FALLBACK_UNITS, field_units, versions
from semifoot_gen.atlases.orbit_spec import OrbitSpec
from semifoot_gen.atlases.store import MARKER, STATUS_WIDTH, SUMS
from semifoot_gen.models.registry import model_of

LABEL = "orbit"
START_WIDTH = 32
DESCRIPTIONS = {
    "state": "post-impact state at the start of each kept step (model's state order)",
    "period": "duration of each kept step",
    "lyapunov": "Lyapunov exponents of the step map along the kept steps (QR method), largest first",
    "max_lyapunov": "largest Lyapunov exponent",
    "distinct": "distinct kept section points (max-norm tolerance distinct_tol); 0 if the value failed",
    "steps": "steps walked at this value (transient + keep when it walked)",
    "start_state": "state the recorded walk at this value started from",
    "status": "'walked' or why not (fell, no_heel_strike, ...; '' = chunk not computed yet)",
    "start": "where the recorded walk started: 'given', 'gait', 'gait, kicked', 'ramp from VALUE', "
             "'gait, kicked, ramp fell', 'previous', 'last walked'",
    SUMS: "SHA-256 of the chunk's files in every variable ('' = not done), checked on open and resume",
    MARKER: "completed writes of each chunk (0 = not done; 1 after any interruptions and resumes)",
}
UNITS = {"state": "rad (angles), rad/s (rates)", "period": "s", "lyapunov": "1/step", "max_lyapunov": "1/step",
         "start_state": "rad (angles), rad/s (rates)"}


def sizes_of(group) -> dict:
    return {"state": int(group["state"].shape[-1]), "multiplier": int(group["lyapunov"].shape[-1])}


def warm(spec: OrbitSpec) -> dict:
    """Compile (or load numba's cache) here: one walked step with its Jacobian at the first value; the sizes."""
    t0 = time.perf_counter()
    p, c = spec.value_point(spec.values[0][0])
    model = model_of(p)
    walk_line(model, spec.value_point, spec.values[0][:1], 0, 1, spec.find_kw, spec.start, spec.kick)
    return {"state": model.n_state, "multiplier": model.n_section, "seconds": time.perf_counter() - t0}


def empty(nv: int, spec: OrbitSpec, sizes: dict) -> dict:
    n, d, k = sizes["state"], sizes["multiplier"], spec.keep
    return {
        "state": np.full((nv, k, n), np.nan), "period": np.full((nv, k), np.nan),
        "lyapunov": np.full((nv, d), np.nan), "max_lyapunov": np.full(nv, np.nan),
        "distinct": np.zeros(nv, np.int32), "steps": np.zeros(nv, np.int32),
        "start_state": np.full((nv, n), np.nan),
        "status": np.full(nv, "", dtype=f"<U{STATUS_WIDTH}"), "start": np.full(nv, "", dtype=f"<U{START_WIDTH}"),
    }


def run_chunk(spec: OrbitSpec, index: tuple, sizes: dict) -> dict:
    """The arrays of chunk ``index`` (a contiguous run of values, walked in order), its index and compute time."""
    t0 = time.perf_counter()
    region = spec.slices(index)[0]
    vals = spec.values[0][region]
    p, c = spec.value_point(vals[0])
    model = model_of(p)
    rows = walk_line(model, spec.value_point, vals, spec.transient, spec.keep, spec.find_kw, spec.start, spec.kick,
                     before=spec.values[0][: region.start])
    out = empty(vals.size, spec, sizes)
    sect = None
    for j, r in enumerate(rows):
        out["status"][j] = r.status[:STATUS_WIDTH]
        out["start"][j] = r.start[:START_WIDTH]
        out["steps"][j] = r.steps
        out["start_state"][j] = r.start_state
        if not r.ok:
            continue
        if sect is None:
            sect = walk_solver(*spec.value_point(vals[j]), spec.find_kw).section
        out["state"][j] = r.states
        out["period"][j] = r.periods
        lam = r.lyapunov()
        out["lyapunov"][j] = lam
        out["max_lyapunov"][j] = lam[0]
        out["distinct"][j] = r.distinct(sect, spec.distinct_tol)
    return {"index": tuple(index), "arrays": out, "seconds": time.perf_counter() - t0,
            "points": int(vals.size), "steps": int(out["steps"].sum())}


def attributes(spec: OrbitSpec) -> dict:
    """The Dataset's attrs (plain strings and numbers; structured ones as JSON)."""
    from semifoot_gen.reporting.outputs import provenance

    units = {**FALLBACK_UNITS, **field_units(type(spec.params)), **field_units(type(spec.controller))}
    fp = spec.fingerprint()
    model = model_of(spec.params)
    prov = provenance(spec.params, kind="orbit_diagram", grid={spec.name: [float(v) for v in spec.values[0]]},
                      options={"transient": spec.transient, "keep": spec.keep, "chunk": spec.chunk[0]})
    return {
        "title": f"semifoot_gen orbit diagram: {fp['model']}, {fp['controller']['type']}, {spec.name}",
        "model": fp["model"], "model_name": model.name,
        "params": json.dumps(fp["params"], sort_keys=True),
        "controller": json.dumps(fp["controller"], sort_keys=True),
        "find_options": json.dumps(fp["find"], sort_keys=True),
        "axes": [spec.name], "chunk_shape": list(spec.chunk),
        "transient": spec.transient, "keep": spec.keep, "kick": spec.kick, "distinct_tol": spec.distinct_tol,
        "state_names": list(model.state_names), "section_names": list(model.section_names),
        "orbit_format": fp["format"], "versions": json.dumps(versions(), sort_keys=True),
        "provenance": json.dumps(prov, sort_keys=True, default=str),
        "seeding": "inside a chunk each value starts from the previous value's last state (the last value that "
                   "walked after a failure; the period-1 gait if that walk fails); each chunk's first value starts "
                   "from start= or its period-1 gait when stable, else at the end of a ramp from the nearest "
                   "preceding axis value with a stable period-1 gait (at most 20 intermediate values, transient "
                   "steps each), else (the axis's first value, or the ramp fell) from its period-1 gait kicked "
                   "along its leading eigenvector",
        "axis_units": {spec.name: units.get(spec.name, "")},
    }


def template(spec: OrbitSpec, sizes: dict, attrs: dict, lazy: bool = True):
    """(Dataset, encoding) of the empty store: dask arrays (``lazy``, for store.create) or numpy ones.

    Not ``lazy`` (the in-process result) there are no chunk files, so no digests (SUMS) either.
    """
    import xarray as xr

    name, nv, ch = spec.name, spec.shape[0], spec.chunk[0]
    dims = {"state": (name, "step", "component"), "period": (name, "step"), "lyapunov": (name, "exponent"),
            "start_state": (name, "component")}
    data = {}
    for k, arr in empty(nv, spec, sizes).items():
        if lazy:
            import dask.array as da

            arr = da.from_array(arr, chunks=(ch,) + arr.shape[1:])
        data[k] = (dims.get(k, (name,)), arr)
    marker = np.zeros(spec.grid, np.int32)
    if lazy:  # a store's layout: the markers and the digests of its chunk files
        import dask.array as da

        data[SUMS] = ((f"chunk_{name}",), da.from_array(np.full(spec.grid, "", dtype="<U64"), chunks=(1,)))
        marker = da.from_array(marker, chunks=(1,))
    data[MARKER] = ((f"chunk_{name}",), marker)
    coords = {name: (name, spec.values[0], {"units": attrs["axis_units"].get(name, "")}),
              "step": np.arange(spec.keep), "component": list(attrs["state_names"]),
              "exponent": np.arange(sizes["multiplier"])}
    ds = xr.Dataset(data, coords=coords, attrs={k: v for k, v in attrs.items() if k != "axis_units"})
    for k, var in ds.data_vars.items():
        var.attrs.update({"units": UNITS.get(k, ""), "description": DESCRIPTIONS.get(k, "")})
    encoding = {k: {"_FillValue": None} for k in ("distinct", "steps", "status", "start", MARKER, SUMS) if k in ds}
    return ds, encoding
