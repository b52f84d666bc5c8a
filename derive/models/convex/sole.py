"""Geometry of the convex sole, in closed form (used by derive/models/convex/).

Leg body frame: d down the leg axis from the hip, f perpendicular to it,
forward when the leg is vertical.  The sole is parametrised by its tangent
angle psi: s(psi) touches flat ground when the leg is tilted by psi from the
ground normal (positive when the hip is ahead of the contact), and

    s(psi) = l d + e f + int_0^psi rho(u) (cos u f - sin u d) du,
    rho(psi) = rho0 + rho1 psi + rho2 psi^2   (radius of curvature).

Components: s = sole_f(psi) f + sole_d(psi) d.  The integrals of a polynomial
times sin/cos are taken by SymPy and checked here against their defining
derivatives, so a wrong closed form fails `make derive`.
"""

from __future__ import annotations

import sympy as sp

l = sp.Symbol("l", real=True)
e, rho0, rho1, rho2 = sp.symbols("e rho0 rho1 rho2", real=True)
_u, _x = sp.symbols("u x", real=True)


def radius(x):
    """rho(x) [m]."""
    return rho0 + rho1 * x + rho2 * x**2


def _pythagoras(ex):
    return sp.expand(sp.expand(ex).subs(sp.sin(_x) ** 2, 1 - sp.cos(_x) ** 2))


def _closed(integrand):
    return sp.expand(sp.integrate(sp.expand(radius(_u) * integrand), (_u, 0, _x)))


_SF = e + _closed(sp.cos(_u))  # f-component of s(x)
_SD = l - _closed(sp.sin(_u))  # d-component of s(x)
_ARC = _closed(sp.Integer(1))  # arc length int_0^x rho
# Hip height over the ground when the leg stands on s(x) at tilt x:
# h = sole_f sin x + sole_d cos x = l cos x + e sin x + int_0^x rho(u) sin(x - u) du.
_H = _pythagoras(
    l * sp.cos(_x) + e * sp.sin(_x) + sp.integrate(sp.expand(sp.expand_trig(radius(_u) * sp.sin(_x - _u))), (_u, 0, _x))
)
# Hip run along the ground from the contact point: k = arc - sole_f cos x + sole_d sin x, dk/dx = h, k(0) = -e.
_K = _pythagoras(-e + sp.integrate(_H.subs(_x, _u), (_u, 0, _x)))


def _check():
    zero = lambda ex: sp.simplify(sp.expand(ex)) == 0  # noqa: E731
    assert zero(sp.diff(_SF, _x) - radius(_x) * sp.cos(_x)) and zero(_SF.subs(_x, 0) - e)
    assert zero(sp.diff(_SD, _x) + radius(_x) * sp.sin(_x)) and zero(_SD.subs(_x, 0) - l)
    assert zero(sp.diff(_ARC, _x) - radius(_x))
    assert zero(_H - (_SF * sp.sin(_x) + _SD * sp.cos(_x)))
    assert zero(_K - (_ARC - _SF * sp.cos(_x) + _SD * sp.sin(_x)))


_check()


def sole_f(x):
    """f-component of the sole point s(x) [m]."""
    return _SF.subs(_x, x)


def sole_d(x):
    """d-component of the sole point s(x) (depth below the hip along the leg axis) [m]."""
    return _SD.subs(_x, x)


def arc(x):
    """Arc length of the sole from s(0) to s(x) [m] (signed)."""
    return _ARC.subs(_x, x)


def hip_height(x):
    """Height [m] of the hip over the ground line when the leg, tilted by x, stands on s(x)."""
    return _H.subs(_x, x)


def hip_run(x):
    """Hip position along the ground minus the contact point's, leg tilted by x on s(x) [m]."""
    return _K.subs(_x, x)


def offset_arc_height():
    """(L, delta) with hip_height = rho0 + L cos(x - delta) for rho1 = rho2 = 0.

    L = sqrt((l - rho0)^2 + e^2), delta = atan2(e, l - rho0); checked here.
    """
    L = sp.sqrt((l - rho0) ** 2 + e**2)
    delta = sp.atan2(e, l - rho0)
    lhs = _H.subs({rho1: 0, rho2: 0})
    rhs = rho0 + (l - rho0) * sp.cos(_x) + e * sp.sin(_x)  # = rho0 + L cos(x - delta)
    assert sp.expand(lhs - rhs) == 0
    return L, delta
