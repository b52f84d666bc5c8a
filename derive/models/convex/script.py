"""The convex-foot model script: TITLE, layout() and kernels() of generated/convex.py (mechanics.py derives, kernels.py and jac.py emit)."""

from __future__ import annotations

from derive.models.convex.mechanics import Q

# ---------------------------------------------------------------- kernels
TITLE = "Compass biped with general convex feet (offset arcs, variable curvature, finite soles): stance and heel-strike kernels."
POINT_NAMES = (
    "stance_foot",  # the stance contact point, on the ground
    "hip",
    "stance_mass",
    "swing_mass",
    "swing_foot",  # the swing sole's lowest point s(clamp(theta2 - gamma, psi_heel, psi_toe))
    "stance_centre",  # centres of curvature of the soles at those two points
    "swing_centre",
    "stance_ref",  # the extended-coordinate reference points (l - rho0) d + e f
    "swing_ref",
)


def layout() -> dict:
    """Parameter, state and landmark layouts of generated/convex.py (field names of ConvexFootParams)."""
    from derive.codegen import layout as make

    fields = ("m_H", "m", "l", "a", "e", "rho0", "rho1", "rho2", "psi_heel", "psi_toe", "g", "gamma", "I")
    units = ("kg", "kg", "m", "m", "m", "m", "m/rad", "m/rad^2", "rad", "rad", "m/s^2", "rad", "kg m^2")
    state = [("theta1", "rad"), ("theta2", "rad"), ("dtheta1", "rad/s"), ("dtheta2", "rad/s")]
    out = make(list(zip(fields, units)), state, POINT_NAMES)
    # the extended coordinates q of the heel-strike (as eq. 9): each leg's reference point and angle
    out["EXT_NAMES"] = tuple(str(q) for q in Q)
    out.update({f"Q_{str(q).upper()}": i for i, q in enumerate(Q)})
    return out


def kernels():
    """Every kernel of generated/convex.py, in file order (kernels.py of this package)."""
    from derive.models.convex.kernels import build

    return build()
