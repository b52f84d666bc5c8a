"""`--plot PATH` of the commands that write numbers: the figure a user would make first (reporting/figures/quick.py)."""

from __future__ import annotations

from pathlib import Path

from semifoot_gen.cli import args as A

SUFFIXES = (".png", ".pdf", ".svg")


def add(p, what: str) -> None:
    """Add ``--plot PATH`` to the subparser ``p``; ``what`` says what it draws."""
    p.add_argument("--plot", metavar="PATH", type=Path, help=f"also draw {what} into PATH (.png, .pdf or .svg)")


def check(args) -> None:
    """Fail (exit 2) before any work when --plot cannot be written."""
    if getattr(args, "plot", None) is not None:
        A.fail_if(A.output_file_problems(args.plot, SUFFIXES, "--plot"))


def gait(args, params, ctrl, gait) -> None:
    """Stick diagram and phase portrait of three steps of the gait."""
    if args.plot is None or not gait.converged:
        return
    from semifoot_gen.analysis.simulate import simulate
    from semifoot_gen.reporting.figures.quick import gait_figure

    traj = simulate(params, ctrl, gait.state, steps=3, check=False)
    print(f"gait: wrote {gait_figure(traj, args.plot)}")


def sweep(args, data: dict, x: str, y: str) -> None:
    """sigma1 and sigma2 contours over the swept axes."""
    if args.plot is None:
        return
    from semifoot_gen.reporting.figures.quick import sweep_figure

    path = sweep_figure(data, x, y, args.plot, title=f"singular values of N ({args.model})")
    if not args.quiet:
        print(f"sweep: wrote {path}")


def gait_map(args, data: dict, passive: bool) -> None:
    """The stability map over R x phi (x gamma when passive)."""
    if args.plot is None:
        return
    from semifoot_gen.reporting.figures.quick import stability_figure

    path = stability_figure(data["R"], data["phi"], data["exists"], data["stable"], data["max_multiplier"], args.plot,
                            ylabel="gamma [rad]" if passive else "phi [rad]", title=f"gait map ({args.model})")
    if not args.quiet:
        print(f"gait-map: wrote {path}")


def atlas(args, ds, axes) -> None:
    """The atlas' stability maps over its first two axes (a line over its one axis)."""
    if args.plot is None:
        return
    import numpy as np

    names = list(axes)
    if len(names) >= 2:
        from semifoot_gen import atlas_plot

        atlas_plot(ds, x=names[0], y=names[1], out=args.plot)
    else:
        from semifoot_gen.reporting.figures.quick import stability_figure

        x = np.asarray(ds[names[0]].values, float)
        col = lambda v: np.asarray(v, float).reshape(-1, 1)  # noqa: E731
        stability_figure(x, np.array([0.0]), col(ds.exists.values), col(ds.stable.values),
                         col(ds.max_multiplier.values), args.plot, xlabel=names[0], ylabel="(one axis)")
    if not args.quiet:
        print(f"atlas: wrote {args.plot}")
