"""Reliability in the walking engine: validation before work, one project exception, limits, Ctrl-C, map files."""

from __future__ import annotations

import math
import os
import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from semifoot_gen.reporting import claims
from semifoot_gen.reporting import outputs
from semifoot_gen.analysis.contact import contact_check, contact_forces
from semifoot_gen.analysis.continuation import continuation
from semifoot_gen.analysis.engine import MAX_STEPS_PER_PHASE
from semifoot_gen.analysis.gait import find_gait, floquet_multipliers
from semifoot_gen.analysis.gaitmap import GaitMap, gait_map
from semifoot_gen.analysis.simulate import simulate
from semifoot_gen.analysis.speed import speed_decomposition
from semifoot_gen.controllers import UVPDW, Passive
from semifoot_gen.errors import CapabilityError, InputError, ParameterError
from semifoot_gen.impact import heel_strike, impact_matrix, knee_strike, sv_sweep
from semifoot_gen.models.kneed.params import KneedParams
from semifoot_gen.models.compass.params import CompassParams

PROJECT = (InputError, ParameterError, CapabilityError)
P = CompassParams(R=0.3)
C = UVPDW(phi=0.02)
FAST = dict(search="guesses", settle_steps=0, point_timeout=20.0)


@pytest.fixture(scope="module")
def gait():
    g = find_gait(P, C)
    assert g.converged
    return g


# ------------------------------------------------------------------ gait maps: files
def _tiny_map(**kw):
    return gait_map(P, [0.25, 0.3], [0.02], progress=False, **kw)


def test_gait_map_save_writes_full_provenance_and_load_reads_it_back(tmp_path):
    m = _tiny_map()
    f = tmp_path / "map.npz"
    m.save(f)
    meta = outputs.load_provenance(f)
    assert meta["kind"] == "gait_map" and meta["grid"]["R"] == [0.25, 0.3] and meta["grid"]["phi"] == [0.02]
    assert meta["params"]["R"] is None and meta["swept"] == ["R"]  # R is the axis, not R = 0.3
    assert meta["model"] == "compass" and "UVPDW" in meta["controller"]
    assert meta["options"]["find_gait"]["tol"] > 0 and "numba" in meta["toolchain"]
    back = GaitMap.load(f)
    np.testing.assert_array_equal(back.speed, m.speed)
    np.testing.assert_array_equal(back.status, m.status)
    assert back.provenance["grid"] == meta["grid"]
    assert not list(tmp_path.glob(".*tmp*"))


def test_gait_map_load_tolerates_missing_optional_members(tmp_path):
    m = _tiny_map()
    arrays = {k: v for k, v in m.as_arrays().items() if k not in ("seconds", "balance_residual", "stable", "state")}
    f = tmp_path / "old.npz"
    np.savez(f, **arrays)  # an older or foreign writer: no provenance, fewer members
    back = GaitMap.load(f)
    np.testing.assert_array_equal(back.exists, m.exists)
    assert math.isnan(back.seconds) and np.isnan(back.balance_residual).all() and back.provenance is None
    np.testing.assert_array_equal(back.stable, m.stable)
    np.savez(f, speed=m.speed)
    with pytest.raises(InputError, match="not a gait map"):
        GaitMap.load(f)
    for junk in (b"PK\x03\x04 torn", b"not numpy at all"):
        f.write_bytes(junk)
        with pytest.raises(InputError, match="cannot read"):
            GaitMap.load(f)


CTRL_C = textwrap.dedent("""
    import sys, numpy as np
    from semifoot_gen import CompassParams, UVPDW, find_gait
    from semifoot_gen.analysis.gaitmap import gait_map
    find_gait(CompassParams(R=0.3), UVPDW(phi=0.02))  # compiled before the clock starts
    print("ready", flush=True)
    m = gait_map(CompassParams(), np.linspace(0.2, 0.5, 40), np.linspace(0.01, 0.04, 40), progress=False)
    m.save(sys.argv[1])
""")


def test_ctrl_c_stops_a_gait_map_and_writes_nothing(tmp_path):
    out = tmp_path / "m.npz"
    proc = subprocess.Popen([sys.executable, "-c", CTRL_C, str(out)], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, env={**os.environ, "PYTHONWARNINGS": "ignore"})
    try:
        assert proc.stdout.readline().strip() == "ready"
        time.sleep(1.5)  # the map is running (1600 points take minutes)
        proc.send_signal(signal.SIGINT)
        rc = proc.wait(timeout=60)  # a hang guard only: the map left alone runs for minutes (no speed claim)
    finally:
        proc.kill()
        proc.wait()
    assert rc != 0 and "KeyboardInterrupt" in proc.stderr.read()
    assert not out.exists() and not list(tmp_path.iterdir())


# ------------------------------------------------------------------ limits
def test_point_timeout_marks_the_point_and_the_map_carries_on(gait):
    m = gait_map(P, [0.25, 0.3], [0.02, 0.03], progress=False, point_timeout=1e-9)
    assert m.status.shape == (2, 2) and (m.status == "timeout").all() and not m.exists.any()
    g = find_gait(P, C, point_timeout=1e-9)
    assert g.status == "timeout" and not g.converged and "point_timeout" in g.reason
    assert find_gait(P, C, guess=gait, point_timeout=60.0).converged  # a generous limit changes nothing
    with pytest.raises(InputError, match="point_timeout"):
        find_gait(P, C, point_timeout=-1)


def test_tiny_h_max_or_huge_t_max_stop_fast_with_step_limit(gait):
    # regression check: the rewritten engine bounds every phase by max_steps
    for kw, state in ((dict(t_max=1e7), [0.0, 0.0, 0.0, 0.0]), (dict(h_max=1e-9), gait.state)):
        tr = simulate(CompassParams(), Passive(), state, check=False, **kw)
        # the behaviour, not a clock: the phase stopped at the step bound (the samples are its accepted steps)
        assert tr.status == "step_limit" and tr.steps == 0 and tr.t.size <= MAX_STEPS_PER_PHASE + 2, (kw, tr.t.size)
        assert "step" in tr.message


# ------------------------------------------------------------------ validation before work
def test_unknown_find_options_raise_at_once_in_every_entry_point():
    # regression check: every entry point validates find_kw before work, model options by model
    calls = [lambda **k: gait_map(P, [0.3], [0.02], progress=False, **k),
             lambda **k: continuation(P, C, "R", [0.3, 0.31], **k),
             lambda **k: speed_decomposition(P, C, [0.2, 0.3], R_ref=0.1, **k),
             lambda **k: find_gait(P, C, **k)]
    for call in calls:
        with pytest.raises(InputError, match="bogus"):
            call(bogus=1)
        with pytest.raises(InputError, match="scuff_tol"):
            call(scuff_tol=1e-3)  # a kneed option, not the compass model's
    with pytest.raises(InputError, match="scuff_tol"):
        gait_map(KneedParams(R=0.4), [0.4], [0.015], progress=False, scuff_tol=-1.0)


@pytest.mark.parametrize("params, theta, where", [
    (P, [10.0, -0.2], "(0,)"), (P, [0.2, -10.0], "(1,)"), (P.replace(gamma=0.1), [0.1 + 1.6, 0.0], "(0,)"),
    (KneedParams(R=0.4), [0.2, -10.0, -10.0], "(1,)"),
])
def test_heel_strike_refuses_leg_angles_below_the_slope(params, theta, where):
    with pytest.raises(InputError, match=r"theta.*index " + where.replace("(", r"\(").replace(")", r"\)")):
        heel_strike(params, theta, np.zeros(len(theta)))


def test_knee_strike_refuses_wound_up_angles():
    with pytest.raises(InputError, match="theta"):
        knee_strike(KneedParams(R=0.4), [0.2, 10.0, 10.0], [0.0, 0.0, 0.0])


@pytest.mark.parametrize("call", [
    lambda: claims.check_sigma2_zero(alpha=[True, False]),
    lambda: claims.check_optimal_R_eq_l(R="0.3"),
    lambda: claims.sigma1_minimisers(P, [0.1, 0.2], [False]),
])
def test_claims_refuse_bools_strings_and_nan_as_grids(call):
    with pytest.raises(InputError):
        call()


@pytest.mark.parametrize("call", [
    lambda g: claims.check_sigma1_twice_N(alpha=[0.1, math.nan]),
    lambda g: claims.check_zero_dissipation(rates=(True, 1.0)),
    lambda g: claims.check_sigma1_monotone(alpha=[[0.1, 0.2]]),
    lambda g: speed_decomposition(P, C, [0.2], R_ref="0.1"),
    lambda g: floquet_multipliers(P, C, g.state, fd_step=0),
    lambda g: find_gait(P, C, settle_steps=-1),
    lambda g: find_gait(P, C, tol=math.nan),
    lambda g: simulate(P, C, g.state, steps=10**11),
])
def test_regression_bad_values_already_refused_by_the_rewrite(gait, call):
    # regression check: bad inputs the rewritten engine already refuses with a project exception
    with pytest.raises(PROJECT):
        call(gait)


@pytest.mark.parametrize("name, call", [
    ("search", lambda g: find_gait(P, C, search="fast")),
    ("search", lambda g: find_gait(P, C, search=np.array([1, 2]))),
    ("impact_params", lambda g: find_gait(P, C, impact_params=KneedParams())),
    ("impact_params", lambda g: simulate(P, C, g.state, impact_params="R=0.3")),
    ("controller", lambda g: find_gait(P, object())),
    ("controller", lambda g: gait_map(P, [0.3], [0.02], "UVPDW", progress=False)),
    ("expected the parameters", lambda g: simulate({"R": 0.3}, C, g.state)),
    ("continuation parameter", lambda g: continuation(P, C, ["R"], [0.3])),
    ("R_ref", lambda g: speed_decomposition(P, C, [0.2], R_ref=[0.1, 0.2])),
    ("R_ref", lambda g: speed_decomposition(P, C, [0.2], R_ref=-1.0)),
    ("Gait", lambda g: contact_check(P, C, g.state)),
    ("guess", lambda g: find_gait(P, C, guess=[[0.1], [0.2, 0.3]])),
    ("Trajectory", lambda g: contact_forces(P, g)),
])
def test_bad_arguments_raise_one_project_exception_naming_them(gait, name, call):
    with pytest.raises(PROJECT, match=name):
        call(gait)


def test_all_problems_of_one_call_in_one_error(gait):
    with pytest.raises(InputError) as exc:
        simulate(P, C, gait.state, steps=-1, rtol=math.nan)
    assert "steps" in str(exc.value) and "rtol" in str(exc.value)
    with pytest.raises(InputError) as exc:
        find_gait(P, C, tol=-1, h_max=0.0)
    assert "tol" in str(exc.value) and "h_max" in str(exc.value)


# ------------------------------------------------------------------ property: only project exceptions
BAD = st.sampled_from([-1, 0, -0.5, math.nan, math.inf, -math.inf, True, False, "x", "", None, [1.0, 2.0], [[1.0], [2.0, 3.0]],
                       10**11, 1e-9, 1e300, object(), {}, np.array([math.nan]), (0.3,), 3 + 1j, np.float64(2.0)])

FUZZ = {
    "simulate": (lambda g, k, v: simulate(P, C, g.state, **{"steps": 1, "check": False, k: v}),
                 ["steps", "t_max", "rtol", "atol", "h_max", "min_alpha", "max_steps", "state0", "controller",
                  "impact_params", "params", "record", "scuff_tol"]),
    "find_gait": (lambda g, k, v: find_gait(P, C, **{"guess": g, "point_timeout": 20.0, **{k: v}}),
                  ["tol", "max_iter", "fd_step", "settle_steps", "jacobian", "halvings", "search", "guess",
                   "point_timeout", "max_steps", "controller", "params", "impact_params", "rtol", "atol", "min_alpha",
                   "t_max", "h_max", "stop"]),
    "floquet_multipliers": (lambda g, k, v: floquet_multipliers(P, C, **{"state": g.state, k: v}),
                            ["fd_step", "state", "h_max"]),
    "continuation": (lambda g, k, v: continuation(P, C, **{"parameter": "R", "values": [0.3], "guess": g, **FAST, k: v}),
                     ["parameter", "values", "guess", "tol"]),
    "gait_map": (lambda g, k, v: gait_map(P, **{"R": [0.3], "phi": [0.02], "progress": False, **FAST, k: v}),
                 ["R", "phi", "workers", "controller", "tol", "max_iter", "point_timeout", "stop", "progress"]),
    "speed_decomposition": (lambda g, k, v: speed_decomposition(P, C, **{"R_values": [0.3], "R_ref": 0.2, **FAST, k: v}),
                            ["R_values", "R_ref"]),
    "contact_check": (lambda g, k, v: contact_check(P, C, **{"gait": g, k: v}), ["gait", "impact_params"]),
    "heel_strike": (lambda g, k, v: heel_strike(P, **{"theta": [0.2, -0.2], "dtheta": [1.0, 0.5], k: v}), ["theta", "dtheta"]),
    "impact_matrix": (lambda g, k, v: impact_matrix(P, v), ["alpha"]),
    "kneed": (lambda g, k, v: simulate(KneedParams(R=0.4), C, **{"state0": np.zeros(6), "steps": 1, "check": False, k: v}),
              ["scuff_tol", "allow_scuff", "state0", "h_max", "impact_params"]),
    "kneed_heel_strike": (lambda g, k, v: heel_strike(KneedParams(R=0.4), **{"theta": [0.2, -0.2, -0.2],
                                                                             "dtheta": [1.0, 0.5, 0.5], k: v}),
                          ["theta", "dtheta"]),
    "sv_sweep": (lambda g, k, v: sv_sweep(P, **{"R": [0.1], "alpha": [0.2], k: v}), ["R", "alpha"]),
}


def _call(name, gait, key, value):
    fn, _ = FUZZ[name]
    if key in ("params", "controller") and name in ("simulate", "find_gait"):
        args = {"params": P, "controller": C, key: value}
        if name == "simulate":
            return simulate(args["params"], args["controller"], gait.state, steps=1, check=False)
        return find_gait(args["params"], args["controller"], guess=gait, point_timeout=20.0)
    if key == "state0" and name == "simulate":
        return simulate(P, C, value, steps=1, check=False)
    return fn(gait, key, value)


@st.composite
def bad_call(draw):
    name = draw(st.sampled_from(sorted(FUZZ)))
    key = draw(st.sampled_from(FUZZ[name][1]))
    return name, key, draw(BAD)


@settings(max_examples=int(os.environ.get("HYPOTHESIS_EXAMPLES", "60")), deadline=None)
@given(case=bad_call())
def test_random_bad_arguments_give_a_project_exception_or_a_result(gait, case):
    name, key, value = case
    try:
        _call(name, gait, key, value)
    except PROJECT:
        pass
    except Exception as exc:  # noqa: BLE001
        pytest.fail(f"{name}({key}={value!r}) raised {type(exc).__module__}.{type(exc).__name__}: {exc}")
