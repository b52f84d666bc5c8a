"""Maps of an atlas over two of its axes: existence and stability, max |multiplier|, speed, loss."""

from __future__ import annotations

import os

import numpy as np

from semifoot_gen import InputError


def _slice(ds, x: str, y: str, sel: dict):
    axes = list(ds.attrs.get("axes", [d for d in ds.exists.dims]))
    for name, what in ((x, "x"), (y, "y")):
        if name not in axes:
            raise InputError(f"{what}={name!r} is not an axis of this atlas (axes: {', '.join(axes)})")
    if x == y:
        raise InputError(f"x and y must be two different axes; got {x!r} twice")
    sel = dict(sel or {})
    unknown = sorted(set(sel) - set(axes))
    if unknown:
        raise InputError(f"sel: {', '.join(unknown)} not an axis of this atlas (axes: {', '.join(axes)})")
    for name in (x, y):
        if name in sel:
            raise InputError(f"sel: {name} is plotted (x or y), it cannot also be sliced")
    picks = {}
    for name in axes:
        if name in (x, y):
            continue
        coord = ds[name].values
        target = float(sel[name]) if name in sel else float(coord[0])
        picks[name] = float(coord[int(np.argmin(np.abs(coord - target)))])
    return ds.sel(picks) if picks else ds, picks


def atlas_plot(ds, x: str, y: str, sel: dict | None = None, out=None):
    """Four maps over axes ``x`` (horizontal) and ``y`` of an atlas (Dataset or store path).

    The other axes are sliced at ``sel`` ({name: value}, nearest grid value; default their first
    value).  Panels: existence and stability (none / unstable / stable), max |multiplier|,
    speed [m/s] and energy loss per step [J].  Returns the matplotlib Figure; ``out`` (a file
    name, .png or .pdf) saves it.
    """
    from matplotlib.colors import ListedColormap
    from matplotlib.figure import Figure

    if isinstance(ds, (str, os.PathLike)):
        from semifoot_gen.atlases.store import open_atlas

        ds = open_atlas(ds)
    cut, picks = _slice(ds, x, y, sel)
    cut = cut.transpose(y, x, ...)
    xs, ys = cut[x].values, cut[y].values
    kind = np.where(cut.stable.values, 2, np.where(cut.exists.values, 1, 0))
    fig = Figure(figsize=(11, 8.5), layout="constrained")
    axs = fig.subplots(2, 2)
    panels = (
        ("gait exists / stable", kind, dict(cmap=ListedColormap(["#dddddd", "#f4a261", "#2a9d8f"]), vmin=-0.5, vmax=2.5)),
        ("max |multiplier|", cut.max_multiplier.values, dict(cmap="viridis")),
        ("speed [m/s]", cut.speed.values, dict(cmap="magma")),
        ("energy loss per step [J]", cut.energy_loss.values, dict(cmap="cividis")),
    )
    for ax, (title, data, kw) in zip(axs.flat, panels):
        im = ax.pcolormesh(xs, ys, np.ma.masked_invalid(np.asarray(data, float)), shading="nearest", **kw)
        cb = fig.colorbar(im, ax=ax)
        if title.startswith("gait"):
            cb.set_ticks([0, 1, 2], labels=["none", "unstable", "stable"])
        ax.set_title(title)
        ax.set_xlabel(f"{x} [{ds[x].attrs.get('units', '')}]")
        ax.set_ylabel(f"{y} [{ds[y].attrs.get('units', '')}]")
    where = ", ".join(f"{k} = {v:.6g}" for k, v in picks.items())
    fig.suptitle(ds.attrs.get("title", "gait atlas") + (f" (slice {where})" if where else ""))
    if out is not None:
        from semifoot_gen.reporting.outputs import atomic_path

        with atomic_path(out) as tmp:  # a reader sees the old complete image or the new one
            fig.savefig(tmp, dpi=120)
    return fig
