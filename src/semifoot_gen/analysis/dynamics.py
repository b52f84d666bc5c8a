"""Stance dynamics of eq. (1): M(theta) ddtheta + C dtheta + g = S u_H, energy and CoM.

Each function takes the parameters and angles theta (rad) and rates dtheta
(rad/s) of shape (n,) or (N, n), n the model's number of angles, and returns
one value per row (or a single value for 1-D input).
"""

from __future__ import annotations

import numpy as np

from semifoot_gen import _checks
from semifoot_gen.models.registry import model_of


def _apply(params, kernel_name, shape, *vectors):
    model = model_of(params)
    p = model.vector(params)
    n = model.n_dof
    args, single = [], True
    for name, v in zip(("theta", "dtheta", "ddtheta"), vectors):
        arr, single = _checks.rows(v, n, name)
        args.append(arr)
    if any(a.shape != args[0].shape for a in args):
        raise _checks.InputError(f"theta, dtheta, ddtheta differ in shape: {[a.shape for a in args]}")
    kernel = getattr(model.kernels, kernel_name)
    count = args[0].shape[0]
    if shape is None:
        out = np.array([kernel(*(a[i] for a in args), p) for i in range(count)])
    else:
        out = np.empty((count, *(n if s == "n" else s for s in shape)))
        for i in range(count):
            kernel(*(a[i] for a in args), p, out[i])
    return out[0] if single else out


def mass_matrix(params, theta):
    """M(theta) of eq. (1) [kg m^2], shape (n, n) per row."""
    return _apply(params, "mass_matrix", ("n", "n"), theta)


def bias(params, theta, dtheta):
    """C(theta, dtheta) dtheta + g(theta) of eq. (1) [N m]."""
    return _apply(params, "bias", ("n",), theta, dtheta)


def gravity(params, theta):
    """g(theta) of eq. (1) [N m]."""
    return _apply(params, "gravity", ("n",), theta)


def energy(params, theta, dtheta):
    """Total mechanical energy E [J]; dE/dt = dtheta_H u_H (Sec. II-A)."""
    return _apply(params, "energy", None, theta, dtheta)


def com_x(params, theta):
    """X-position of the centre of mass X_g [m], eq. (5)."""
    return _apply(params, "com_x", None, theta)


def com_x_dot(params, theta, dtheta):
    """dX_g/dt [m/s], eq. (6)."""
    return _apply(params, "com_x_dot", None, theta, dtheta)


def acceleration(params, theta, dtheta, u_H=0.0):
    """ddtheta [rad/s^2] from eq. (1): M ddtheta = S u_H - C dtheta - g; u_H [N m] a float or one per row."""
    M = np.asarray(mass_matrix(params, theta))
    rhs = -np.asarray(bias(params, theta, dtheta))
    rhs = rhs + np.multiply.outer(_torques(u_H, rhs.shape[:-1]), input_map(params))
    return np.linalg.solve(M, rhs[..., None])[..., 0]


def _torques(u_H, rows: tuple) -> np.ndarray:
    """u_H [N m] as a finite float (a 0-d array) or one value per row (shape ``rows``); InputError naming u_H otherwise."""
    arr = _checks.real_array(u_H, "u_H", f" with shape () or {rows}")
    if arr.ndim != 0 and arr.shape != rows:
        want = "a float (theta is one state)" if rows == () else f"a float or have shape {rows} (one torque per row of theta)"
        raise _checks.InputError(f"u_H must be {want}; got shape {arr.shape}")
    _checks.finite(arr, "u_H")
    return arr


def contact_force(params, theta, dtheta, ddtheta):
    """Ground reaction on the stance foot [N]: [along the slope (downhill), normal to it].

    Newton for the whole robot (derive/models/compass/: contact_force).  The stance
    foot stays on the ground only while the normal part is > 0, and rolls
    without slip only while |tangential| / normal stays below the friction
    coefficient.
    """
    return _apply(params, "contact_force", (2,), theta, dtheta, ddtheta)


def points(params, theta):
    """Positions [m] of the model's landmarks (see the kernel's docstring), per row."""
    model = model_of(params)
    return _apply(params, "points", (model.kernels.N_POINTS, 2), theta)


def input_map(params) -> np.ndarray:
    """S of eq. (1) / (7): the hip torque acts on the stance leg and, reversed, the swing leg.

    A model with one degree of freedom (a wheel) has no hip: S = 0.
    """
    s = np.zeros(model_of(params).n_dof)
    if s.size >= 2:
        s[0], s[1] = 1.0, -1.0
    return s
