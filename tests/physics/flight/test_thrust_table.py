"""Stevens & Lewis F-16 engine model (enoise.flight.thrust_table)."""

import numpy as np
import pytest

from enoise.constants import FT, LBF
from enoise.errors import ModelRangeError
from enoise.flight import thrust_table as tt


def test_sea_level_static_thrust():
    """Sea-level static installed thrust of Stevens & Lewis (2003) THRUST tables: idle
    1060 lbf, military 12680 lbf, maximum 20000 lbf (exact, converted to N)."""
    assert tt.thrust(0.0, 0.0, 0.0) == pytest.approx(1060 * LBF, rel=1e-12)
    assert tt.thrust(50.0, 0.0, 0.0) == pytest.approx(12680 * LBF, rel=1e-12)
    assert tt.thrust(100.0, 0.0, 0.0) == pytest.approx(20000 * LBF, rel=1e-12)


def test_gearing_military_and_maximum():
    """TGEAR (S&L 2003): throttle 0.77 -> 50 % (military), 1.0 -> 100 %, 0 -> 0 (to 0.01 %,
    the book's coefficients 64.94 / 217.38 / 117.38 give 50.0038 and 50.0026 at 0.77)."""
    assert tt.throttle_gearing(0.77) == pytest.approx(50.0, abs=0.01)
    assert tt.throttle_gearing(0.7700001) == pytest.approx(50.0, abs=0.01)
    assert tt.throttle_gearing(1.0) == pytest.approx(100.0, abs=1e-9)
    assert tt.throttle_gearing(0.0) == 0.0
    assert tt.steady_thrust(0.77, 0.0, 0.0) == pytest.approx(12680 * LBF, rel=1e-4)
    with pytest.raises(ModelRangeError):
        tt.throttle_gearing(1.01)


def test_table_cells_and_documented_choices():
    """Cells equal the book (S&L 2003 THRUST DATA, copies AlexS12 f16_engine.f and
    olwyk/FYP2019 f16_engine.m); the two disputed cells hold the documented choice:
    idle (M 0.6, 10000 ft) = -710 lbf, maximum (M 0.8, sea level) = 26070 lbf."""
    d = tt.stevens_lewis_thrust_tables()
    assert d["idle"].shape == (6, 6) and d["mach"].tolist() == [0, 0.2, 0.4, 0.6, 0.8, 1.0]
    assert np.allclose(d["altitude"], np.arange(6) * 10000 * FT)
    assert d["idle"][3, 1] == pytest.approx(-710 * LBF)
    assert d["maximum"][4, 0] == pytest.approx(26070 * LBF)
    assert d["military"][4, 1] == pytest.approx(10176 * LBF)
    assert d["maximum"][5, 5] == pytest.approx(5057 * LBF)
    assert d["idle"][5, 4] == pytest.approx(-200 * LBF)
    assert d["military"][2, 2] == pytest.approx(6610 * LBF)


def test_bilinear_midpoint_and_power_blend():
    """Book's interpolation: at the centre of a cell the value is the mean of its 4 corners;
    power 75 % is half-way between military and maximum (exact to 1e-9 N)."""
    d = tt.stevens_lewis_thrust_tables()
    alt = 15000 * FT
    t_mil = tt.thrust(50.0, alt, 0.5)
    assert t_mil == pytest.approx(d["military"][2:4, 1:3].mean(), abs=1e-9)
    t_max = tt.thrust(100.0, alt, 0.5)
    assert tt.thrust(75.0, alt, 0.5) == pytest.approx(0.5 * (t_mil + t_max), abs=1e-9)
    v = tt.thrust(np.array([25.0, 75.0]), alt, 0.5)
    assert v[1] == pytest.approx(0.5 * (t_mil + t_max), abs=1e-9)


def test_power_lag():
    """PDOT/RTAU (S&L 2003): both above 50 %: 5 (Pc - P); command above 50 from P below 50:
    target 60 with RTAU(60 - P); RTAU = 1 for dP <= 25, 0.1 for dP >= 50, 1.9 - 0.036 dP."""
    assert tt.power_rate(60.0, 80.0) == pytest.approx(100.0)
    assert tt.power_rate(40.0, 90.0) == pytest.approx(1.0 * 20.0)
    assert tt.power_rate(0.0, 90.0) == pytest.approx(0.1 * 60.0)
    assert tt.power_rate(20.0, 90.0) == pytest.approx((1.9 - 0.036 * 40.0) * 40.0)
    assert tt.power_rate(80.0, 10.0) == pytest.approx(5.0 * (40.0 - 80.0))
    assert tt.power_rate(30.0, 10.0) == pytest.approx(-20.0)
    # S&L Table 3.5-2 check case: power 90 %, throttle 0.9 -> d(power)/dt = -58.68999 %/s
    assert tt.power_rate(90.0, tt.throttle_gearing(0.9)) == pytest.approx(-58.68999, abs=1e-4)


def test_inverse_functions():
    """power_for_thrust and throttle_for_power invert thrust and TGEAR (to 1e-9)."""
    for pw in (5.0, 49.0, 50.0, 70.0, 100.0):
        T = tt.thrust(pw, 3000.0, 0.45)
        assert tt.power_for_thrust(T, 3000.0, 0.45) == pytest.approx(pw, abs=1e-9)
    for th in (0.0, 0.3, 0.77, 0.9, 1.0):
        assert tt.throttle_for_power(tt.throttle_gearing(th)) == pytest.approx(th, abs=1e-9)


def test_out_of_range():
    """ModelRangeError outside 0..50000 ft, Mach 0..1, power 0..100 %."""
    for args in ((50.0, -1.0, 0.3), (50.0, 15300.0, 0.3), (50.0, 0.0, 1.01), (101.0, 0.0, 0.3)):
        with pytest.raises(ModelRangeError):
            tt.thrust(*args)


def test_scalar_stacked_limits_equal_separate_tables():
    """thrust_limits on Python floats (one stacked bilinear look-up of idle/military/maximum)
    equals the array path (three separate Table look-ups) exactly (same arithmetic), at
    and between the breakpoints, 0..15 240 m and Mach 0..1."""
    alts = np.linspace(0.0, 15240.0, 49)
    machs = np.linspace(0.0, 1.0, 21)
    A, M = np.meshgrid(alts, machs)
    ref = tt.thrust_limits(A, M)
    for k in range(A.size):
        got = tt.thrust_limits(float(A.flat[k]), float(M.flat[k]))
        assert got == tuple(float(r.flat[k]) for r in ref)
