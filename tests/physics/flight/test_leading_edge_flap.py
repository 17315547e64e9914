"""Automatic leading-edge-flap schedule and actuator (enoise.flight.leading_edge_flap)."""

import math

import numpy as np
import pytest

from enoise.errors import ModelRangeError
from enoise.flight import leading_edge_flap as lef

D = math.pi / 180.0


def test_steady_state_formula():
    """TP-1538 schedule in steady state: 1.38 alpha - 9.05 qbar/ps + 1.45 deg (exact, 1e-12)."""
    got = lef.lef_steady_state(10 * D, 0.1 * 80000.0, 80000.0)
    assert got / D == pytest.approx(1.38 * 10 - 9.05 * 0.1 + 1.45, abs=1e-12)
    a = np.array([2.0, 6.0]) * D
    v = lef.lef_steady_state(a, np.array([2e4, 3e4]), np.array([1e5, 1e5]))
    assert np.allclose(v / D, 1.38 * np.array([2, 6]) - 9.05 * np.array([0.2, 0.3]) + 1.45)


def test_limits_0_and_25_deg():
    """Limits 0 deg (negative alpha, high qbar) and 25 deg (high alpha)."""
    assert lef.lef_steady_state(-5 * D, 3e4, 1e5) == 0.0
    assert lef.lef_steady_state(30 * D, 1e3, 1e5) == pytest.approx(25 * D, abs=1e-15)
    assert lef.LEF_MAX == pytest.approx(25 * D)


def test_lead_lag_dynamics():
    """Lead-lag (2s + 7.25)/(s + 7.25): an alpha step jumps the command by 2 x 1.38 x step
    initially and settles to 1.38 x step; integrating the filter state (RK4, 1 ms, 4 s)
    reaches the steady value to 1e-5 deg; filter derivative is 7.25 (alpha - lag)."""
    q, ps = 0.0, 1e5
    a0, a1 = 4 * D, 6 * D
    c0 = lef.lef_command(a0, a0, q, ps)
    c_jump = lef.lef_command(a1, a0, q, ps)
    assert (c_jump - c0) / D == pytest.approx(2 * 1.38 * 2.0, abs=1e-12)
    dlag, _ = lef.lef_state_derivatives(a0, c0, a1, q, ps)
    assert dlag == pytest.approx(7.25 * (a1 - a0), rel=1e-12)
    x = np.array([a0, c0])
    h = 1e-3

    def f(s):
        return np.array(lef.lef_state_derivatives(s[0], s[1], a1, q, ps))

    for _ in range(4000):
        k1 = f(x)
        k2 = f(x + h / 2 * k1)
        k3 = f(x + h / 2 * k2)
        k4 = f(x + h * k3)
        x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    assert x[1] / D == pytest.approx(lef.lef_steady_state(a1, q, ps) / D, abs=1e-5)


def test_actuator_rate_and_position_limits():
    """Actuator 1/(0.136 s + 1) limited to 25 deg/s and to 0..25 deg."""
    _, rate = lef.lef_state_derivatives(20 * D, 0.0, 20 * D, 0.0, 1e5)
    assert rate == pytest.approx(25 * D)
    _, rate = lef.lef_state_derivatives(2 * D, 2.0 * D, 2 * D, 0.0, 1e5)
    cmd = lef.lef_steady_state(2 * D, 0.0, 1e5)
    assert rate == pytest.approx((cmd - 2 * D) / 0.136)
    _, rate = lef.lef_state_derivatives(40 * D, 25 * D, 40 * D, 0.0, 1e5)
    assert rate == 0.0
    _, rate = lef.lef_state_derivatives(-10 * D, 0.0, -10 * D, 5e4, 1e5)
    assert rate == 0.0


def test_bad_pressure():
    """Non-positive static pressure raises ModelRangeError."""
    with pytest.raises(ModelRangeError):
        lef.lef_steady_state(0.1, 1e4, 0.0)
