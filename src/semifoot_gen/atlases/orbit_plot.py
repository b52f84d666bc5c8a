"""The orbit-diagram figure: a state coordinate (or the step period) against the parameter, the largest
Lyapunov exponent beneath."""

from __future__ import annotations

import os

import numpy as np

from semifoot_gen.errors import InputError


def _data(ds, coordinate):
    names = [str(c) for c in ds["component"].values]
    if coordinate is None:
        coordinate = names[0]
    if coordinate == "period":
        return coordinate, np.asarray(ds.period.values, float), ds.period.attrs.get("units", "s")
    if coordinate not in names:
        raise InputError(f"coordinate={coordinate!r}: use a state component ({', '.join(names)}) or 'period'")
    y = np.asarray(ds.state.values, float)[:, :, names.index(coordinate)]
    return coordinate, y, "rad/s" if coordinate.startswith("d") else "rad"


def orbit_plot(ds, coordinate: str | None = None, out=None):
    """The orbit diagram of ``ds`` (an orbit_diagram Dataset or store path): kept points against the parameter.

    Top: the kept post-impact values of ``coordinate`` (a state component, default the first, e.g. the
    stance angle theta1; or "period", the step period [s]) at each parameter value: one dot per kept
    step, so a period-n orbit shows n dots and a chaotic band a smear.  Values where the walker fell are
    marked along the bottom edge.  Bottom: the largest Lyapunov exponent [1/step] (> 0: chaos).
    Returns the matplotlib Figure; ``out`` (.png, .pdf, .svg) saves it.
    """
    from matplotlib.figure import Figure

    if isinstance(ds, (str, os.PathLike)):
        from semifoot_gen.atlases.orbit import open_orbit

        ds = open_orbit(ds)
    name = list(ds.attrs.get("axes", [ds.status.dims[0]]))[0]
    x = np.asarray(ds[name].values, float)
    coordinate, y, unit = _data(ds, coordinate)
    walked = np.asarray(ds.status.values) == "walked"
    fig = Figure(figsize=(9, 7), layout="constrained")
    top, bottom = fig.subplots(2, 1, sharex=True, height_ratios=(2.2, 1))
    xs = np.repeat(x[:, None], y.shape[1], axis=1)
    top.plot(xs[walked].ravel(), y[walked].ravel(), ",", color="k", alpha=0.8, rasterized=True)
    top.plot(xs[walked].ravel(), y[walked].ravel(), "o", ms=0.8, color="k", alpha=0.5, rasterized=True)
    if np.any(~walked):
        lo = top.get_ylim()[0]
        top.plot(x[~walked], np.full(int(np.sum(~walked)), lo), "|", color="tab:red", ms=8, label="no walk (fell ...)")
        top.legend(loc="best", fontsize=8)
    top.set_ylabel(f"{coordinate} [{unit}] (kept steps)")
    lam = np.asarray(ds.max_lyapunov.values, float)
    bottom.axhline(0.0, color="0.6", lw=0.8)
    bottom.plot(x, np.where(np.isfinite(lam), lam, np.nan), ".-", ms=2, lw=0.6, color="tab:blue")
    bottom.set_ylabel("largest Lyapunov\nexponent [1/step]")
    bottom.set_xlabel(f"{name} [{ds[name].attrs.get('units', '')}]")
    fig.suptitle(f"{ds.attrs.get('title', 'orbit diagram')} (transient {ds.attrs.get('transient')}, "
                 f"keep {ds.attrs.get('keep')})", fontsize=10)
    if out is not None:
        from semifoot_gen.reporting.outputs import atomic_path

        if str(out).lower().rsplit(".", 1)[-1] not in ("png", "pdf", "svg"):
            raise InputError(f"output {out}: use a .png, .pdf or .svg file name")
        with atomic_path(out) as tmp:
            fig.savefig(tmp, dpi=130, format=str(out).rsplit(".", 1)[-1].lower())
    return fig
