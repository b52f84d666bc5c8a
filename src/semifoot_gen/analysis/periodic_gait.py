"""Period-n gaits as :class:`Gait` records, and how find_gait looks for one without a guess.

Search (no guess), in this order; the first orbit of least period n ends it:

1. from the flip: for even n, the period-n/2 gait (found the same way, down
   to the period-1 gait of find_gait's own search) and the eigenvectors of
   its D(P^(n/2)) whose multipliers lie nearest -1; Newton on P^n from the
   gait's state moved by +-eps along each (eps = 1e-3 .. 0.1), the period-2n
   orbit born at a flip lies along the critical eigenvector;
2. by walking: ``WALK_STEPS`` steps from the period-1 gait's states (moved
   along the same eigenvectors) and from the model's guesses, then Newton on
   P^n from where each walk ended (a stable period-n orbit attracts).

An orbit whose least period is a proper divisor of n is refused (it is a
period-k gait, not a period-n one).
"""

from __future__ import annotations

import math

import numpy as np

from semifoot_gen.analysis import periodic as PO
from semifoot_gen.analysis.gait_result import Gait, failed_gait
from semifoot_gen.analysis.metrics import step_metrics
from semifoot_gen.analysis.simulate import events_of
from semifoot_gen.hybrid import layout as L

WALK_STEPS = 300  # steps walked before Newton on P^n (route 2)
EPS = (1e-3, 3e-3, 1e-2, 3e-2, 0.1)  # moves along the critical eigenvector (route 1), in the section's units

_MEAN = ("period", "step_length", "energy_loss", "heel_strike_loss", "knee_strike_loss", "com_advance",
         "energy_input", "balance_residual")


def finish_n(slv, x, n, its, found_by, A=None) -> Gait:
    """The period-n gait at the converged section point x (A: D(P^n)(x) if known)."""
    m, e = slv.model, slv.eng
    if A is None:
        st, xs, A, _ = PO.chain(slv, x, n)
    else:
        st, xs, _, _ = PO.chain_states(slv, x, n)
    if st != L.WALKED:
        return failed_gait(m, slv.full(x), "step_failed: " + m.status_name(st), "a probe of the converged orbit failed",
                           math.inf, its, n)
    mets, states = [], []
    for k in range(n):
        st, _, _, EV, _ = slv.step(xs[k], 0)
        y0 = slv.full(xs[k])
        states.append(y0)
        mets.append(step_metrics(m, e.params, e.controller, e.impact_params, y0, events_of(m, EV)))
    mean = {q: float(np.mean([mt[q] for mt in mets])) for q in _MEAN}
    first = mets[0]
    periods = np.array([mt["period"] for mt in mets])
    lengths = np.array([mt["step_length"] for mt in mets])
    return Gait(states[0], mean["period"], mean["step_length"], mean["step_length"] / mean["period"], first["alpha"],
                mean["energy_loss"], PO.sorted_eigvals(A), float(np.max(np.abs(xs[-1] - xs[0]))), True, "converged",
                mean["com_advance"], mean["energy_input"], mean["balance_residual"], A, int(its), "",
                first["pre_impact"], first["loss_fraction"], mean["heel_strike_loss"], mean["knee_strike_loss"],
                m.name, found_by, None, int(n), np.array(states), periods, lengths,
                np.array([mt["energy_loss"] for mt in mets]))


def solve_n(slv, x0, n, found_by="guess") -> Gait:
    """Newton on P^n from x0; a converged orbit of smaller least period is refused."""
    ok, st, x, res, its, A = PO.newton_n(slv, x0, n)
    m = slv.model
    if not ok:
        why = "step_failed: " + m.status_name(st) if st != L.WALKED else "no_progress"
        return failed_gait(m, slv.full(x), why, f"Newton on P^{n} did not converge ({why}) after {its} iterations, "
                           f"residual {res:.3g}", res, its, n)
    k = PO.least_period(slv, x, n)
    if k != n:
        return failed_gait(m, slv.full(x), f"period_{k}", f"Newton on P^{n} converged to an orbit of period {k}",
                           res, its, n)
    return finish_n(slv, x, n, its, found_by, A)


def flip_directions(gait, count=2):
    """Real unit eigenvectors of gait.jacobian for the ``count`` multipliers nearest -1 (nearest first)."""
    w, V = np.linalg.eig(gait.jacobian)
    order = np.argsort(np.abs(w + 1.0))
    out = []
    for i in order[:count]:
        v = np.real(V[:, i]) if abs(w[i].imag) < 1e-12 else np.real(V[:, i]) + np.imag(V[:, i])
        out.append(v / max(np.linalg.norm(v), 1e-300))
    return out


def from_flip(slv, base: Gait, n) -> Gait | None:
    """Route 1: the period-n orbit near base (a period-n/2 gait) along its eigenvectors nearest -1."""
    x0 = slv.section(base.state)
    for v in flip_directions(base):
        for eps in EPS:
            for sgn in (1.0, -1.0):
                g = solve_n(slv, x0 + sgn * eps * v, n, f"newton on P^{n} from the period-{base.n_steps} gait "
                            f"moved by {sgn * eps:g} along its flip eigenvector")
                if g.converged:
                    return g
    return None


def by_walking(slv, starts, n) -> Gait | None:
    """Route 2: Newton on P^n from the end of a WALK_STEPS-step walk from each start."""
    for i, (x0, how) in enumerate(starts):
        x, st, k = slv.walk_from(x0, WALK_STEPS)
        if k < WALK_STEPS:
            continue
        g = solve_n(slv, x, n, f"newton on P^{n} after walking {WALK_STEPS} steps from {how}")
        if g.converged:
            return g
    return None


def search_n(slv, n, period_one) -> Gait:
    """A period-n gait without a guess (the module's routes); ``period_one()`` gives the period-1 gait."""
    base = period_one()
    chain_of = [base]
    k = 1
    while base.converged and 2 * k <= n and n % (2 * k) == 0:
        nxt = from_flip(slv, base, 2 * k)
        if nxt is None:
            break
        base, k = nxt, 2 * k
        chain_of.append(base)
    if base.converged and k == n:
        return base
    g1 = chain_of[0]
    starts = []
    if g1.converged:
        x1 = slv.section(g1.state)
        starts += [(x1 + s * 0.01 * v, f"the period-1 gait moved by {s * 0.01:g} along an eigenvector")
                   for v in flip_directions(g1) for s in (1.0, -1.0)]
    starts += [(x0, f"guess {i}") for i, x0 in enumerate(slv.model.guesses(slv.eng.params, slv.eng.controller))]
    g = by_walking(slv, starts, n)
    if g is not None:
        return g
    why = f"the period-1 search failed ({g1.status})" if not g1.converged else \
        f"period-{k} gait found, no period-{n} orbit along its flip eigenvectors nor after walking"
    return failed_gait(slv.model, np.full(slv.model.n_state, np.nan), "not_found",
                       f"no period-{n} gait: {why}", math.inf, 0, n)
