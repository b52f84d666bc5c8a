"""How an animation draws a model: the part of a model description that says what its feet look like.

Geometry helpers here are generic (a leg frame, a semicircular foot, a ring of
spokes); each model's package picks them, or writes its own outline function,
in its ``Drawing`` (models/NAME/model.py).  The animation (reporting/animation.py)
reads only the description.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Callable

import numpy as np

STANCE, SWING, BODY = 0, 1, -1  # which leg a link or outline belongs to (the colours swap with the legs each step)


@dataclasses.dataclass(frozen=True)
class Drawing:
    """What an animation draws beyond the model's ``links`` (the stick figure of landmark pairs).

    sides      one entry per link of ``HybridModel.links``: STANCE, SWING or BODY (colour of the link), or None
               (not drawn: the outlines draw that part)
    outlines   (theta, points, params, names) -> [(side, (k, 2) polyline [m])]: the feet at their true shape and
               any other outline (further spokes), in the frame of ``points`` (the landmarks (N_POINTS, 2) [m] at
               the angles theta [rad]; ``names`` the kernels' POINT_NAMES)
    masses     landmarks drawn as dots (point masses)
    """

    sides: tuple
    outlines: Callable | None = None
    masses: tuple = ()


def leg_frame(angle: float) -> tuple[np.ndarray, np.ndarray]:
    """(d, f) of a leg at ``angle`` [rad] from the vertical: d down the leg from the hip, f forward when upright.

    The kernels' convention: a positive angle leans the leg's far end backwards
    (towards -X), so d = (-sin, -cos), f = (cos, -sin).
    """
    s, c = math.sin(angle), math.cos(angle)
    return np.array([-s, -c]), np.array([c, -s])


def semicircle(centre, angle: float, radius: float, n: int = 41) -> np.ndarray:
    """(n + 1, 2) closed outline of a semicircular foot [m]: the arc below ``centre`` along the leg, and its chord."""
    d, f = leg_frame(angle)
    u = np.linspace(-0.5 * math.pi, 0.5 * math.pi, n)
    arc = np.asarray(centre, float) + radius * (np.sin(u)[:, None] * f + np.cos(u)[:, None] * d)
    return np.vstack([arc, arc[:1]])


def round_feet(size_field: str, feet: tuple) -> Callable:
    """An ``outlines`` function for semicircular feet of radius ``params.<size_field>`` [m].

    feet: (side, centre landmark, state index of the angle of the link the foot is fixed to).
    A zero radius draws nothing (point feet).
    """

    def outlines(theta, points, params, names):
        radius = float(getattr(params, size_field))
        if radius <= 0.0:
            return []
        return [(side, semicircle(points[names.index(c)], float(theta[k]), radius)) for side, c, k in feet]

    return outlines


def spoke_ring(hub: str, count_field: str, length_field: str, radius_field: str) -> Callable:
    """An ``outlines`` function for a wheel of ``params.<count_field>`` spokes on the landmark ``hub``.

    Spoke k points along theta[0] + 2 pi k / n; each ends in an arc of radius
    ``params.<radius_field>`` spanning the angle between neighbouring spokes.
    """

    def outlines(theta, points, params, names):
        n, length, radius = int(getattr(params, count_field)), float(getattr(params, length_field)), float(
            getattr(params, radius_field))
        c = points[names.index(hub)]
        out = []
        half = math.pi / n
        for k in range(n):
            a = float(theta[0]) + 2.0 * math.pi * k / n
            d, f = leg_frame(a)
            centre = c + (length - radius) * d
            if radius > 0.0:
                u = np.linspace(-half, half, 15)
                arc = centre + radius * (np.sin(u)[:, None] * f + np.cos(u)[:, None] * d)
                out.append((BODY, np.vstack([c, arc, c])))
            else:
                out.append((BODY, np.vstack([c, centre])))
        return out

    return outlines
