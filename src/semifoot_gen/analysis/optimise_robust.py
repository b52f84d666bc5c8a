"""Robustness objectives of optimise_foot as deterministic functions of the foot shape: GSN, MFPT, basin area.

Every objective is of the UVPDW gait at the virtual slope ``phi`` on level
ground.  That gait is found the same way for every shape x, so the optimiser
sees a function of x alone (never of the order it evaluates shapes in):
continuation along the straight segment from the start's shape (the
parameters given to optimise_foot) to x, in ``n = ceil(max_i |x_i - x0_i| /
(substep * width_i))`` equal steps (``width_i`` the box width of field i),
each a Newton solve from the previous step's gait, the first from the start's
own gait (found once by find_gait's default search).  A step whose period or
step length changes by more than ``jump`` (relative) has left the family
(Newton fell onto another gait); then, and where the family ends on the
segment, the shape is a failed evaluation (a penalty, recorded with the
reason).

Objectives (options in ``robust``, defaults in ``DEFAULTS``):

``gsn``    gait sensitivity norm (analysis/gsn.py) to a ``disturbance``
           (default slope, the one every foot has; height needs the model's
           ``foothold_height``) of the ``indicator`` (default step_time),
           minimised.  An unstable gait fails (its GSN is infinite).
``mfpt``   mean first-passage time [steps] on stochastic terrain of kind
           ``terrain`` (default slope) with std ``sigma`` (default 0.02 rad),
           maximised; a chain on one mesh of ``mesh`` cells per layer,
           ``nodes`` disturbance nodes, ``box_walks`` x ``box_steps`` walks for
           the reachable set and ``bisections`` (analysis/terrain_chain.py).
           The convex foot of Table I (rho0 = 0.4 m, phi = 0.01): 37.6 steps
           at these defaults (40 cells, 6 nodes), 21.8 at 80 cells and 12
           nodes: this mesh is far from converged (tens of %), a cheap ranking
           of feet, not an MFPT to quote; raise ``mesh`` and ``nodes`` for that.
``basin``  basin area (analysis/basin.py) on the slice ``plane`` (default the
           first two section coordinates) of fixed ``half_widths`` about the
           fixed point (default 0.1 rad x 0.4 rad/s: the same slice size for
           every foot, so areas compare), ``grid`` cells per axis, ``max_steps``
           steps per cell, maximised.

Gradients: none of the three has an exact gradient in the shape here.  The
GSN is built from the exact step-map Jacobians, but its derivative in the
shape needs the shape derivatives of those Jacobians (second derivatives of
the step map), which the variational walk does not provide; the MFPT and the
basin area come from cell mappings, piecewise constant in the shape at a
fixed mesh.  So these objectives use only the derivative-free evolution (no
gradient polish, no finite-difference polish).
"""

from __future__ import annotations

import math

import numpy as np

from semifoot_gen.errors import InputError, WalkingError

ROBUST = ("gsn", "mfpt", "basin")
DEFAULTS = {"disturbance": "slope", "indicator": "step_time", "terrain": "slope", "sigma": 0.02, "mesh": 40,
            "nodes": 6, "box_walks": 40, "box_steps": 15, "bisections": 8, "plane": (0, 1),
            "half_widths": (0.1, 0.4), "grid": 11, "max_steps": 30, "substep": 0.1, "jump": 0.1}


def robust_options(robust) -> dict:
    """DEFAULTS updated by ``robust`` (a dict or None); InputError naming unknown keys."""
    robust = {} if robust is None else dict(robust)
    bad = sorted(set(robust) - set(DEFAULTS))
    if bad:
        raise InputError(f"robust options {', '.join(map(repr, bad))} unknown (known: {', '.join(DEFAULTS)})")
    out = {**DEFAULTS, **robust}
    if not (0 < float(out["substep"]) <= 1 and 0 < float(out["jump"])):
        raise InputError(f"robust substep={out['substep']} must lie in (0, 1] and jump={out['jump']} be > 0")
    return out


class ShapeGaits:
    """The UVPDW gait of each shape by continuation from the start's gait (module docstring)."""

    def __init__(self, params, names, widths, phi, opts, find_kw):
        self.params, self.names, self.widths = params.replace(gamma=0.0), list(names), np.asarray(widths, float)
        self.phi, self.opts, self.find_kw = phi, opts, find_kw
        self.x0 = np.array([float(getattr(self.params, n)) for n in self.names])
        self._start = None

    def controller(self):
        """The UVPDW controller at phi of every gait here."""
        from semifoot_gen import UVPDW

        return UVPDW(phi=self.phi)

    def start(self):
        """The start's gait (find_gait's default search, once)."""
        from semifoot_gen import find_gait

        if self._start is None:
            self._start = find_gait(self.params, self.controller(), **self.find_kw)
        return self._start

    def gait(self, x):
        """(params, gait, None) at shape vector x, or (params, None, reason)."""
        from semifoot_gen import find_gait

        x = np.asarray(x, float)
        q = self.params.replace(**dict(zip(self.names, map(float, x))))
        g = self.start()
        if not g.converged:
            return q, None, f"no gait at the start's shape: {g.reason}"
        n = max(1, math.ceil(np.max(np.abs(x - self.x0) / (self.opts["substep"] * self.widths), initial=0.0)))
        for k in range(1, n + 1):
            xk = self.x0 + (x - self.x0) * k / n
            qk = self.params.replace(**dict(zip(self.names, map(float, xk))))
            h = find_gait(qk, self.controller(), guess=g, **self.find_kw)
            if not h.converged:
                return q, None, f"the gait family from the start ends on the way (step {k}/{n}): {h.reason}"
            jump = max(abs(h.period / g.period - 1), abs(h.step_length / g.step_length - 1))
            if jump > self.opts["jump"]:
                return q, None, (f"left the start's gait family at step {k}/{n} (period {g.period:.4g} -> "
                                 f"{h.period:.4g} s, step length {g.step_length:.4g} -> {h.step_length:.4g} m)")
            g = h
        return q, g, None


def robust_value(objective, q, ctrl, g, opts):
    """(objective value in its own sign, None) or (nan, reason) for the gait g of params q."""
    if objective == "gsn":
        from semifoot_gen.analysis.gsn import gait_sensitivity_norm

        try:
            return gait_sensitivity_norm(q, ctrl, g, opts["disturbance"], opts["indicator"]).gsn, None
        except WalkingError as exc:
            return math.nan, str(exc)
    if objective == "mfpt":
        from semifoot_gen.analysis.mfpt import mfpt
        from semifoot_gen.analysis.terrain import Terrain

        try:
            r = mfpt(q, ctrl, Terrain(opts["terrain"], opts["sigma"], None), mesh=(int(opts["mesh"]),),
                     nodes=int(opts["nodes"]), gait=g, box_walks=int(opts["box_walks"]),
                     box_steps=int(opts["box_steps"]), bisections=int(opts["bisections"]))
        except WalkingError as exc:
            return math.nan, str(exc)
        return r.mfpt, None
    from semifoot_gen.analysis.basin import basin

    grid = int(opts["grid"])
    b = basin(q, ctrl, g, plane=tuple(opts["plane"]), grid=(grid, grid), half_widths=tuple(opts["half_widths"]),
              max_steps=int(opts["max_steps"]))
    return b.area, None
