"""Branch switching at a flip and the period-doubling cascade 1 -> 2 -> 4 -> 8 ...

At a flip of the period-n branch at theta* the multiplier -1 of D(P^n) has
the eigenvector v; the period-2n orbit born there passes near x*(theta) +-
eps v for theta just past theta* (eps ~ sqrt(|theta - theta*|) for a
generic flip).  :func:`switch_at_flip` re-solves the period-n gait at
theta* + delta (on the side the cascade goes, then the other: a subcritical
flip's period-2n orbit lies on the side the period-n gait is stable) and runs
Newton on P^{2n} from x* +- eps v for growing eps; find_gait refuses an
orbit whose least period is n.  :func:`cascade` follows the new branch to
its own first flip, switches again, and so on, and reports the flip values
theta_1, theta_2, ... and the ratios of successive intervals
(theta_k - theta_{k-1}) / (theta_{k+1} - theta_k), which approach
Feigenbaum's delta = 4.6692... in a generic cascade.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from semifoot_gen.analysis.bifurcation import bifurcations
from semifoot_gen.analysis.gait import find_gait, section_point, solver, _split
from semifoot_gen.analysis.parameters import set_parameter
from semifoot_gen.errors import InputError

FEIGENBAUM = 4.669201609102990
EPS = (1e-4, 3e-4, 1e-3, 3e-3, 1e-2, 3e-2, 0.1)  # moves along the flip eigenvector (section units)


@dataclasses.dataclass(frozen=True)
class Cascade:
    """A period-doubling cascade: the first flip of the period-1, 2, 4, ... branches.

    flips      the flip Events (flips[k] on the period-2^k branch)
    branches   the followed BifurcationBranches (branches[k] of period 2^k)
    values     (K,) flip parameter values theta_1, theta_2, ...
    intervals  (K - 1,) theta_{k+1} - theta_k
    ratios     (K - 2,) intervals[k] / intervals[k + 1] (-> Feigenbaum's 4.669)
    ended      why the cascade stopped (a sentence)
    """

    parameter: str
    flips: tuple
    branches: tuple
    ended: str

    @property
    def values(self) -> np.ndarray:
        return np.array([e.value for e in self.flips])

    @property
    def intervals(self) -> np.ndarray:
        return np.diff(self.values)

    @property
    def ratios(self) -> np.ndarray:
        iv = self.intervals
        return iv[:-1] / iv[1:]

    @property
    def periods(self) -> tuple:
        return tuple(e.period for e in self.flips)

    def as_dict(self) -> dict:
        return dict(parameter=self.parameter, periods=list(self.periods), values=self.values.tolist(),
                    intervals=self.intervals.tolist(), ratios=self.ratios.tolist(), ended=self.ended,
                    flips=[e.as_dict() for e in self.flips])


def switch_at_flip(event, delta, direction=1.0, **find_kw):
    """(gait, theta, params, controller): the period-2n Gait born at the flip ``event``, at theta = value +- delta.

    Tries value + delta * sign(direction) first, then the other side; the
    gait is the last failed attempt (theta NaN) when neither side has one.
    """
    if event.kind != "flip":
        raise InputError(f"branch switching needs a flip; this event is a {event.kind}")
    n = event.period
    v = np.real(event.eigenvector)
    v = v / max(np.linalg.norm(v), 1e-300)
    g0 = event.gait
    last = None
    for side in (math.copysign(1.0, direction), -math.copysign(1.0, direction)):
        theta = event.value + side * abs(delta)
        P, C = set_parameter(event.params, event.controller, event.parameter, theta)
        gn = find_gait(P, C, g0, period=n, **find_kw)
        if not gn.converged:
            continue
        x = gn.state
        for eps in EPS:
            for sgn in (1.0, -1.0):
                g = find_gait(P, C, _moved(P, C, x, sgn * eps * v, find_kw), period=2 * n, **find_kw)
                if g.converged:
                    return g, theta, P, C
                last = g
    return last, math.nan, None, None


def _moved(P, C, state, dx, find_kw):
    """The full state of (section point of ``state``) + dx."""
    slv = solver(P, C, **_split(find_kw))
    return slv.full(section_point(slv, state) + dx)


def cascade(params, controller, name, values, *, levels: int = 4, guess=None, **find_kw) -> Cascade:
    """Follow the period-doubling cascade in ``name`` from the period-1 gait at values[0] (``levels`` flips at most).

    Each branch is followed by :func:`bifurcations` from just past the last
    flip towards values[-1]; the window of the next search ends where a
    Feigenbaum-like ratio (>= 4/3) would put the next flip, extended to
    values[-1] when it holds none.  ``ended`` says why the cascade stopped
    (no flip on a branch, the branch ended, or branch switching failed).
    """
    if isinstance(levels, bool) or not isinstance(levels, int) or not 1 <= levels <= 12:
        raise InputError(f"levels={levels!r} must be an integer in [1, 12]")
    vals = np.asarray(values, float)
    end, direction = float(vals[-1]), math.copysign(1.0, vals[-1] - vals[0])
    br = bifurcations(params, controller, name, vals, guess=guess, **find_kw)
    flips, branches = [], [br]
    while True:
        fl = br.of_kind("flip")
        if not fl:
            return Cascade(name, tuple(flips), tuple(branches), f"no flip on the period-{br.period} branch "
                           f"({br.end_reason})")
        flips.append(fl[0])
        if len(flips) >= levels:
            return Cascade(name, tuple(flips), tuple(branches), f"reached levels={levels}")
        prev = abs(flips[-1].value - flips[-2].value) if len(flips) > 1 else abs(end - vals[0])
        delta = prev * (0.01 if len(flips) > 1 else 0.002)
        g2, theta, P, C = switch_at_flip(fl[0], delta, direction, **find_kw)
        if g2 is None or not g2.converged:
            return Cascade(name, tuple(flips), tuple(branches), f"no period-{2 * fl[0].period} orbit found next to the "
                           f"flip at {name}={fl[0].value:.12g}")
        br = _next_branch(P, C, g2, theta, name, flips, prev, end, direction, find_kw)
        branches.append(br)


def _next_branch(P, C, g2, theta, name, flips, prev, end, direction, find_kw):
    """The period-2n branch from g2 at theta, in a window sized by the last interval (extended if it holds no flip)."""
    span = 0.75 * prev if len(flips) > 1 else abs(end - theta)
    stop = theta + direction * span
    if direction * (stop - end) > 0:
        stop = end
    h = abs(stop - theta) / 24
    br = bifurcations(P, C, name, np.linspace(theta, stop, max(int(round(abs(stop - theta) / h)) + 1, 3)),
                      period=g2.n_steps, guess=g2, **find_kw)
    if not br.of_kind("flip") and stop != end and br.ended == "end":
        br = bifurcations(P, C, name, np.linspace(theta, end, 49), period=g2.n_steps, guess=g2, **find_kw)
    return br
