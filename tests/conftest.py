import os

import numpy as np
import pytest
from hypothesis import HealthCheck, settings, strategies as st

settings.register_profile(
    "semifoot", deadline=None, max_examples=int(os.environ.get("HYPOTHESIS_EXAMPLES", "40")),
    suppress_health_check=[HealthCheck.too_slow],
)
settings.load_profile("semifoot")

from semifoot_gen import CompassParams  # noqa: E402

# `make test` hands whole files to its workers (pytest-xdist --dist loadfile) in collection order: the longest
# files (measured) go first, so that none of them starts last and keeps one core busy alone at the end.
LONGEST_FIRST = ("test_generated.py", "test_faults.py", "test_readme.py", "test_warm.py", "test_convex_derivation.py",
                 "test_notebooks.py", "test_docs.py", "test_atlas.py", "test_cli.py", "test_robust_engine.py")


def pytest_collection_modifyitems(items):
    rank = {name: i for i, name in enumerate(LONGEST_FIRST)}
    items.sort(key=lambda item: rank.get(item.path.name, len(rank)))  # stable: each file keeps its own order


@pytest.fixture
def table1():
    """Table I of the paper: m_H = 10 kg, m = 5 kg, l = 1 m, a = b = 0.5 m."""
    return CompassParams()


@st.composite
def compass_params(draw, R=None, I=None, gamma=None):
    """Random physical compass parameters (all strictly inside their ranges)."""
    l = draw(st.floats(0.5, 2.0))
    a = l * draw(st.floats(0.1, 0.9))
    return CompassParams(
        m_H=draw(st.floats(0.5, 20.0)),
        m=draw(st.floats(0.2, 10.0)),
        l=l,
        a=a,
        R=l * draw(st.floats(0.0, 1.0)) if R is None else R * l,
        g=draw(st.floats(1.0, 20.0)),
        gamma=draw(st.floats(-0.3, 0.3)) if gamma is None else gamma,
        I=draw(st.floats(0.0, 0.5)) if I is None else I,
    )


def rng_state(seed, n=2, scale_th=0.6, scale_dth=2.0):
    r = np.random.default_rng(seed)
    return r.uniform(-scale_th, scale_th, n), r.uniform(-scale_dth, scale_dth, n)


def step_time_gsn_by_differences(params, controller, state, steps, eps=1e-5):
    """The step-time gait sensitivity norm to a slope step of +-eps at the first foothold, by central differences of
    whole terrain simulations (an independent route to the linearised step map's GSN): sqrt(sum_k (dT_k/d eps)^2)."""
    from semifoot_gen import simulate, slope_terrain

    T = []
    for s in (1, -1):
        d = np.zeros(steps)
        d[0] = s * eps
        tr = simulate(params, controller, state, steps=steps, terrain=slope_terrain(0.0), disturbances=d, rtol=1e-13,
                      atol=1e-14, record=False)
        T.append(np.diff(np.concatenate([[0.0], tr.impacts.t])))
    return float(np.sqrt(np.sum(((T[0] - T[1]) / (2 * eps)) ** 2)))
