"""Starting points of the gait search, in the walker's own time unit sqrt(leg / g).

The rows were tuned at leg length 1 m and g = 9.81 m/s^2.  A gait of a
pendulum walker scales exactly with sqrt(g / leg): the angles stay, the rates
scale (and masses do not enter at all), so the rates of a start are scaled
to the walker's leg and gravity.  Without it the same walker written in
other units (g = l = 1, Garcia's simplest walker) found no gait from its
defaults.
"""

from __future__ import annotations

import math

import numpy as np

G_REF, LEG_REF = 9.81, 1.0
# (theta1+ below the reference angle [rad], dtheta1+ [rad/s], dtheta2+ [rad/s]) near the compass gaits of Table I
TABLE_I_STARTS = ((0.27, 1.1, 0.38), (0.2, 1.0, 0.3), (0.35, 1.3, 0.5), (0.15, 0.8, 0.1), (0.3, 1.5, 0.8))


def section_starts(theta_ref: float, rows, g: float, leg: float) -> list:
    """Section points (theta_ref - a, s w1, s w2) of rows (a, w1, w2), s = sqrt((g / leg) / (G_REF / LEG_REF))."""
    s = math.sqrt(g / leg * LEG_REF / G_REF)
    return [np.array([theta_ref - a, s * w1, s * w2]) for a, w1, w2 in rows]
