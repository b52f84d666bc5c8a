"""The claims report: each numerically checkable statement of the paper, checked.

Every claim is a function ``check_<id>(...)`` that takes the parameters and
grid it needs, computes the numbers and returns a :func:`claim` record whose
verdict follows from those numbers alone (``holds``, ``qualified`` or
``fails``; ``unavailable`` when the search found no gait to check on,
``error`` when the check itself crashed).  Change an input and
the verdict moves: the tests do exactly that.

:func:`run_all` runs every check on the report's default inputs;
:func:`write_report` writes ``claims.json`` (``{"data": [...], "provenance":
{...}}``, read with ``outputs.load_json``; each claim an object with ``id``,
``statement``, ``verdict``, ``check``, ``evidence``, ``inputs`` and, in a
``--quick`` run, ``quick_grid`` True) and ``claims.md``, both atomically.  A
quick run's verdicts come from coarse grids and can differ from the full
run's (e.g. uvpdw_needs_R): the report, every claim and the summary line say so.
"""

from __future__ import annotations

import functools
import time
import traceback
from pathlib import Path

import numpy as np

from semifoot_gen.reporting.claims.base import VERDICTS, claim, parameter_family
from semifoot_gen.reporting.claims.cascade_claims import check_round_feet_flip
from semifoot_gen.reporting.claims.robust_claims import check_robust_foot, check_robust_vs_R
from semifoot_gen.reporting.claims.beyond import check_length_vs_radius, check_optimal_foot, check_sigma1_offset, check_speed_vs_e
from semifoot_gen.reporting.claims.gait_claims import (
    check_rterm_small, check_speed_rises_with_R, check_uvpdw_needs_R, find_gait_robust, gait_family,
    smallest_stable_R, speed_split,
)
from semifoot_gen.reporting.claims.impact_claims import (
    check_closed_forms, check_mcgeer_wheel, check_N_psd, check_optimal_R_eq_l, check_sigma1_monotone,
    check_sigma1_twice_N, check_sigma2_zero, check_zero_dissipation, sigma1_minimisers,
)
from semifoot_gen.reporting.outputs import dumps
from semifoot_gen import CompassParams

CHECKS = {
    "sigma1_monotone_in_R": check_sigma1_monotone,
    "optimal_R_eq_l": check_optimal_R_eq_l,
    "sigma2_zero_on_lines": check_sigma2_zero,
    "sigma1_equals_2N": check_sigma1_twice_N,
    "zero_dissipation_condition": check_zero_dissipation,
    "mcgeer_wheel": check_mcgeer_wheel,
    "closed_forms_match_printed": check_closed_forms,
    "N_positive_semidefinite": check_N_psd,
    "rterm_of_dXg_small": check_rterm_small,
    "speed_rises_with_R": check_speed_rises_with_R,
    "uvpdw_needs_R": check_uvpdw_needs_R,
    # beyond the paper, claims/beyond.py
    "beyond_sigma1_offset": check_sigma1_offset,
    "beyond_speed_vs_e": check_speed_vs_e,
    "beyond_length_vs_radius": check_length_vs_radius,
    "beyond_optimal_foot": check_optimal_foot,
    "beyond_round_feet_flip": check_round_feet_flip,  # claims/cascade_claims.py
    # claims/robust_claims.py
    "beyond_robust_vs_R_passive": functools.partial(check_robust_vs_R, case="passive"),
    "beyond_robust_vs_R_uvpdw": functools.partial(check_robust_vs_R, case="uvpdw"),
    "beyond_robust_foot": check_robust_foot,
}


def quick_inputs() -> dict:
    """Coarse inputs for a first look and for the tests."""
    p = CompassParams()
    R, al = np.linspace(0, 1, 21), np.linspace(0, 0.6, 13)
    return {
        "sigma1_monotone_in_R": dict(R=R, alpha=al, family=parameter_family(2)),
        "optimal_R_eq_l": dict(R=R, alpha=al),
        "sigma2_zero_on_lines": dict(R=R, alpha=al),
        "sigma1_equals_2N": dict(alpha=al),
        "zero_dissipation_condition": dict(family=parameter_family(2), alpha=np.linspace(0.1, 0.5, 3)),
        "mcgeer_wheel": dict(alpha=al),
        "closed_forms_match_printed": dict(family=parameter_family(2), alpha=al),
        "N_positive_semidefinite": dict(R=R, alpha=al),
        "rterm_of_dXg_small": dict(params=p, R_values=np.array([0.2, 0.4])),
        "speed_rises_with_R": dict(params=p, R_values=np.array([0.2, 0.3])),
        "uvpdw_needs_R": dict(params=p, phis=(0.015,), R_values=np.array([0.0, 0.1, 0.2])),
        "beyond_sigma1_offset": dict(e=np.linspace(-0.1, 0.1, 9), alpha=np.linspace(0.1, 0.5, 5)),
        "beyond_speed_vs_e": dict(e=np.array([-0.01, 0.0, 0.02])),
        "beyond_optimal_foot": dict(quick=True),
        "beyond_round_feet_flip": dict(R_values=np.array([0.0, 0.3]), fall_R=(0.0,), quick=True),
        "beyond_robust_vs_R_passive": dict(R=np.array([0.3])),
        "beyond_robust_vs_R_uvpdw": dict(R=np.array([0.3])),
        "beyond_robust_foot": dict(quick=True),
    }


# the claims that take longest, started first (measured seconds of a full run on 2 cores, README)
SLOW_FIRST = ("uvpdw_needs_R", "beyond_robust_vs_R_uvpdw", "beyond_robust_vs_R_passive", "beyond_robust_foot",
              "beyond_round_feet_flip", "speed_rises_with_R", "rterm_of_dXg_small", "beyond_optimal_foot", "beyond_speed_vs_e")


def run_one(cid: str, quick: bool = False) -> dict:
    """One claim (a crashed check becomes an "error" claim with its traceback); ``seconds`` its wall time."""
    inputs = quick_inputs().get(cid, {}) if quick else {}
    t0 = time.perf_counter()
    try:
        c = CHECKS[cid](**inputs)
    except Exception as exc:  # noqa: BLE001  (a crashed check is reported, never hidden)
        c = claim(cid, "", "error", "", {"summary": f"{type(exc).__name__}: {exc}",
                                         "traceback": traceback.format_exc(limit=4)}, {})
    c["seconds"] = round(time.perf_counter() - t0, 2)
    if inputs:
        c["quick_grid"] = True  # this verdict comes from the coarse grid of quick_inputs()
    return c


def claim_tasks(quick=False, only=None) -> list:
    """The report tasks (reporting/tasks.py) of the claims, the slow ones first."""
    ids = [i for i in CHECKS if only is None or i in only]
    ids.sort(key=lambda i: SLOW_FIRST.index(i) if i in SLOW_FIRST else len(SLOW_FIRST))
    return [(f"claim:{i}", run_one, {"cid": i, "quick": bool(quick)}) for i in ids]


def collect(results: dict, quick=False, only=None) -> dict:
    """The report from the task results, in the order of CHECKS."""
    return {"claims": [results[f"claim:{i}"] for i in CHECKS if only is None or i in only], "quick": bool(quick)}


def run_all(quick=False, progress=True, only=None, workers=None) -> dict:
    """Every claim (or ``only`` those), in ``workers`` processes (default one per core; 1: in this process)."""
    from semifoot_gen.reporting.tasks import run_tasks

    results = run_tasks(claim_tasks(quick, only), workers=workers, progress=progress, desc="claims")
    return collect(results, quick, only)


def summary_line(report) -> str:
    counts = {}
    for c in report["claims"]:
        counts[c["verdict"]] = counts.get(c["verdict"], 0) + 1
    n_quick = sum(bool(c.get("quick_grid")) for c in report["claims"])
    where = f" ({n_quick} verdicts from the --quick grids; a full run may differ)" if n_quick else ""
    return f"{len(report['claims'])} claims: " + ", ".join(f"{n} {v}" for v, n in sorted(counts.items())) + where


def write_report(report, out) -> list[Path]:
    """claims.md and claims.json in ``out``, atomically; the JSON carries the provenance (outputs.save_json)."""
    from semifoot_gen.reporting import outputs

    out = Path(out)
    clean = list(report["claims"])  # each with its wall time ``seconds``
    meta = outputs.provenance(kind="claims", options={"quick": bool(report.get("quick"))},
                              quick_grids=[c["id"] for c in clean if c.get("quick_grid")])
    js = outputs.save_json(out / "claims.json", clean, meta)
    md = outputs.save_text(out / "claims.md", markdown(report, outputs.toolchain()))
    return [md, js]


def _verdict(c) -> str:
    return f"**{c['verdict']}**" + (" (quick grid)" if c.get("quick_grid") else "")


def markdown(report, tc) -> str:
    lines = ["# Claims report: Asano & Luo, semicircular feet and heel-strike dissipation", "",
             "Each statement of the paper that can be checked numerically, the check that was run, the numbers, and a verdict "
             "computed from them (`holds`, `qualified` = holds with the stated qualification, `fails` = counterexample given). "
             "Machine-readable: `claims.json`. Rerun: `semifoot claims --out DIR`" + (
                 " (this is a `--quick` run: every verdict marked *quick grid* comes from coarse grids and can differ from "
                 "the full run's)" if report.get("quick") else "") + ".",
             "", f"Toolchain: semifoot_gen {tc['semifoot_gen']}, kernels derived with SymPy {tc['kernels_sympy']} "
             f"(derive sha256 {str(tc['kernels_derive_sha256'])[:12]}), numpy {tc['numpy']}, numba {tc['numba']}.", "",
             "| claim | verdict | summary |", "|---|---|---|"]
    for c in report["claims"]:
        lines.append(f"| [{c['id']}](#{c['id'].lower()}) | {_verdict(c)} | {c['evidence'].get('summary', '')} |")
    for c in report["claims"]:
        quick = " (from the --quick grid; the full run may differ)" if c.get("quick_grid") else ""
        lines += ["", f"## {c['id']}", "", f"**Verdict: {c['verdict']}**{quick}", "", f"> {c['statement']}", "",
                  f"*Check.* {c['check']}", "", f"*Result.* {c['evidence'].get('summary', '')}", "",
                  "<details><summary>evidence and inputs (JSON)</summary>", "", "```json",
                  dumps({"evidence": {k: v for k, v in c["evidence"].items() if k != "summary"}, "inputs": c["inputs"]}).rstrip(),
                  "```", "", "</details>"]
    return "\n".join(lines) + "\n"
