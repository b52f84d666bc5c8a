import math

import pytest

from semifoot_gen import CompassParams, ParameterError


def test_defaults_are_table1():
    p = CompassParams()
    assert (p.m_H, p.m, p.l, p.a, p.b, p.g) == (10.0, 5.0, 1.0, 0.5, 0.5, 9.81)
    assert (p.R, p.gamma, p.I) == (0.0, 0.0, 0.0)
    assert p.M == 20.0


def test_every_problem_is_listed_in_one_error():
    with pytest.raises(ParameterError) as e:
        CompassParams(m_H=0.0, m=-1.0, a=1.5, R=2.0, g=-9.81, I=-0.1)
    msg = str(e.value)
    for field in ("m_H=0.0", "m=-1.0", "a=1.5", "R=2.0", "g=-9.81", "I=-0.1"):
        assert field in msg


@pytest.mark.parametrize("bad", [math.nan, math.inf, "x", None, True])
def test_non_finite_or_non_numeric(bad):
    with pytest.raises(ParameterError, match="R="):
        CompassParams(R=bad)


def test_synthetic_wheel_is_allowed():
    p = CompassParams(m=0.0, R=1.0)
    assert p.m == 0.0 and p.R == p.l


def test_frozen_and_replace_validates():
    p = CompassParams()
    with pytest.raises(Exception):
        p.R = 0.2
    assert p.replace(R=0.3).R == 0.3
    with pytest.raises(ParameterError, match="R=1.5"):
        p.replace(R=1.5)


def test_parameter_error_is_a_value_error():
    assert issubclass(ParameterError, ValueError)
