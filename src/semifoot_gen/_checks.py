"""Input checks shared by the public wrappers (clear errors before any kernel runs)."""

from __future__ import annotations

import os

import numpy as np

from semifoot_gen.errors import InputError


def _has_bool(x) -> bool:
    if isinstance(x, (bool, np.bool_)):
        return True
    return isinstance(x, (list, tuple)) and any(_has_bool(v) for v in x)


def real_array(x, name: str, shape_hint: str = "") -> np.ndarray:
    """``x`` as a float64 array, refusing what numpy would silently convert: bools, strings, None, objects.

    ``[True, False]`` or ``"0.3"`` are not angles or lengths; complex values
    and ragged lists are refused too.  ``shape_hint`` is added to the message.
    """
    what = f"{name} must be numeric (real numbers){shape_hint}"
    try:
        raw = np.asarray(x)
    except (TypeError, ValueError):
        raise InputError(f"{what} in a regular (not ragged) array; got {_short(x)}") from None
    if raw.dtype.kind not in "iuf" or _has_bool(x):
        kinds = {"c": "complex numbers", "U": "strings", "S": "bytes", "O": "Python objects"}
        kind = "booleans" if raw.dtype.kind == "b" or _has_bool(x) else kinds.get(raw.dtype.kind, str(raw.dtype))
        raise InputError(f"{what}; got {kind}: {_short(x)}")
    return raw.astype(np.float64, copy=False)


def _short(x) -> str:
    text = repr(x)
    return text if len(text) <= 80 else text[:77] + "..."


def rows(x, n: int, name: str):
    """``x`` as a C-contiguous float64 array of shape (N, n); also whether it was 1-D."""
    arr = real_array(x, name, f" with shape ({n},) or (N, {n})")
    single = arr.ndim == 1
    if arr.ndim not in (1, 2) or arr.shape[-1] != n:
        raise InputError(f"{name} must have shape ({n},) or (N, {n}); got shape {arr.shape}")
    arr = np.ascontiguousarray(arr.reshape(-1, n))
    finite(arr, name)
    return arr, single


def finite(arr: np.ndarray, name: str) -> None:
    bad = ~np.isfinite(arr)
    if bad.any():
        idx = tuple(int(i) for i in np.argwhere(bad)[0])
        raise InputError(f"{name} is not finite at index {idx}: {arr[idx]}")


def option_problems(positive=(), nonnegative=()) -> list[str]:
    """Messages for every (name, value) that is not a finite number > 0 (``positive``) or >= 0 (``nonnegative``)."""
    out = []
    for pairs, ok, what in ((positive, lambda v: v > 0, "> 0"), (nonnegative, lambda v: v >= 0, ">= 0")):
        for name, v in pairs:
            if isinstance(v, bool) or not (isinstance(v, (int, float, np.floating)) and np.isfinite(v) and ok(v)):
                out.append(f"{name}={v!r} must be a finite number {what}")
    return out


def angles(x, name: str, lo: float, hi: float, lo_open=False, hi_open=True):
    """A finite float array of any shape with every entry in the given interval (bools, strings refused)."""
    arr = real_array(x, name)
    finite(arr, name)
    below = arr <= lo if lo_open else arr < lo
    above = arr >= hi if hi_open else arr > hi
    bad = below | above
    if bad.any():
        idx = tuple(int(i) for i in np.argwhere(bad)[0]) if arr.ndim else ()
        lb, rb = "(" if lo_open else "[", ")" if hi_open else "]"
        raise InputError(f"{name}={arr[idx]} at index {idx} is outside {lb}{lo}, {hi}{rb}")
    return arr


def leg_angles(theta, gamma: float, name: str = "theta"):
    """Leg angles [rad] of one state, each inside (gamma - pi/2, gamma + pi/2): a leg above the slope line.

    InputError naming ``name``, the index and the interval otherwise (e.g. theta = 10 rad, a wound-up angle).
    """
    half = 0.5 * np.pi
    return angles(theta, name, float(gamma) - half, float(gamma) + half, lo_open=True, hi_open=True)


GiB = 2.0**30
MEMORY_FRACTION = 0.5  # a grid may use at most this share of the memory available now


def available_memory() -> int | None:
    """Bytes of memory available to a new allocation: MemAvailable of /proc/meminfo, else sysconf; None if unknown."""
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return int(os.sysconf("SC_AVPHYS_PAGES")) * int(os.sysconf("SC_PAGE_SIZE"))
    except (AttributeError, ValueError, OSError):
        return None


def grid_points(*axes) -> int:
    """The number of points of the grid axes[0] x axes[1] x ..., read from the axes' sizes (nothing is converted)."""
    n = 1
    for a in axes:
        if isinstance(a, (str, bytes)):
            continue
        try:
            n *= int(np.size(a))
        except (ValueError, TypeError):  # ragged or odd input: its own check names it after this estimate
            n *= len(a) if hasattr(a, "__len__") else 1
    return n


def check_grid_memory(n_points, bytes_per_point, what: str, available=None) -> None:
    """Raise InputError if ``n_points`` x ``bytes_per_point`` exceeds MEMORY_FRACTION of the available memory.

    ``what`` names the grid in the message (e.g. "--R x --alpha grid of 10^10 points");
    ``available`` [bytes] overrides the machine's figure (tests).  The message
    gives the estimate and the limit in GiB.  No check where the available
    memory cannot be read.
    """
    for name, v in (("n_points", n_points), ("bytes_per_point", bytes_per_point)):
        if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)) or not v >= 0 or not np.isfinite(v):
            raise InputError(f"check_grid_memory: {name}={v!r} must be a finite number >= 0")
    avail = available_memory() if available is None else available
    if avail is None:
        return
    need = float(n_points) * float(bytes_per_point)
    limit = MEMORY_FRACTION * avail
    if need > limit:
        raise InputError(
            f"{what}: {int(n_points):,} points need about {need / GiB:.3g} GiB of memory, more than the limit of "
            f"{limit / GiB:.3g} GiB ({MEMORY_FRACTION:.0%} of the {avail / GiB:.3g} GiB available); use fewer points"
        )


def count(value, name: str, what: str = "") -> int:
    """``value`` as an int if it is a whole number >= 1 (int or numpy integer, not bool); InputError naming it."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)) or value < 1:
        raise InputError(f"{name}={value!r} must be an integer >= 1" + (f" ({what})" if what else ""))
    return int(value)
