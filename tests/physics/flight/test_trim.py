"""Trim of the F-16 (enoise.flight.trim) at 1500 m, 11 190 kg, 70-250 m/s.

References: NLR E-NoiSE study (de Bruin & Tuinstra, ICAS 2010 / NLR-TP-2010-495), figures 4-8
for the trends of the straight-level trims (alpha falls with speed, L/D largest near
alpha 4-6 deg, least thrust near 125-150 m/s, LEF at its 25 deg limit at low speed, trim
elevator trailing edge up by a few degrees, most at low speed); analytical relations of the
coordinated level turn (bank of the lift vector mu = atan(a_c/g), radius V^2/a_c).
"""

import math

import numpy as np
import pytest

from enoise.atmosphere import G0, Atmosphere
from enoise.flight.airframe import f16_airframe
from enoise.flight.trim import TrimError, lift_drag_ratio, trim_level, trim_turn
from enoise.flight.vehicle import build_vehicle

SPEEDS = np.arange(70.0, 251.0, 10.0)
AERO_MODELS = ["lofi", "hifi"]


def vehicle(aero_model):
    return build_vehicle(aero_model, f16_airframe(11190.0))


@pytest.fixture(scope="module", params=AERO_MODELS)
def level_trims(request):
    v = vehicle(request.param)
    atm = Atmosphere()
    trims = [trim_level(v, atm, 1500.0, float(V)) for V in SPEEDS]
    ld = np.array([lift_drag_ratio(v, atm, t) for t in trims])
    return request.param, trims, ld


def test_level_trim_residuals_are_small(level_trims):
    """Trim residuals (all six body accelerations, m/s^2 and rad/s^2) below 1e-7 (about
    10x tighter than the solver's RESIDUAL_TOLERANCE of 1e-7 g on the accelerations); zero sideslip, the bank that balances the data's lateral asymmetry below
    1 deg (exactly 0 for the symmetric S&L model)."""
    _, trims, _ = level_trims
    worst = max(max(abs(r) for r in t.residuals) for t in trims)
    assert worst < 1e-7
    assert all(t.beta == 0.0 for t in trims)
    assert all(abs(t.phi) < math.radians(1.0) for t in trims)


def test_alpha_falls_with_speed(level_trims):
    """Study fig. 4: alpha decreases monotonically from 70 to 250 m/s; level flight with zero
    sideslip has tan(theta) = cos(phi) tan(alpha) (analytical, gamma = 0), to 1e-12."""
    _, trims, _ = level_trims
    alpha = np.array([t.alpha for t in trims])
    assert np.all(np.diff(alpha) < 0.0), np.degrees(alpha)
    assert math.degrees(alpha[0]) > 15.0 and math.degrees(alpha[-1]) < 2.0
    assert max(abs(math.tan(t.theta) - math.cos(t.phi) * math.tan(t.alpha)) for t in trims) < 1e-12


def test_best_lift_to_drag_near_4_to_6_deg(level_trims):
    """Study fig. 5: L/D is largest near alpha 4-6 deg; tolerance: the alpha of the largest
    L/D on the 10 m/s grid lies within 3-7 deg (grid spacing ~1 deg of alpha there)."""
    _, trims, ld = level_trims
    best = trims[int(np.argmax(ld))]
    assert 3.0 <= math.degrees(best.alpha) <= 7.0, (math.degrees(best.alpha), ld.max())
    assert 7.0 < ld.max() < 12.0


def test_least_thrust_near_125_to_150_m_s(level_trims):
    """Study fig. 6: required thrust is smallest near 125-150 m/s; tolerance one 10 m/s grid
    step (120-160 m/s), and the thrust at 70 and 250 m/s exceeds the minimum by > 40 %."""
    _, trims, _ = level_trims
    thrust = np.array([t.thrust for t in trims])
    V_min = SPEEDS[int(np.argmin(thrust))]
    assert 120.0 <= V_min <= 160.0, (V_min, thrust)
    assert thrust[0] > 1.4 * thrust.min() and thrust[-1] > 1.4 * thrust.min()


def test_trim_elevator_sign_and_size(level_trims):
    """Study fig. 8: trim elevator trailing edge up (negative, S&L sign) at every speed, a few
    degrees (between -10 and 0 deg), largest in magnitude at the lowest speed."""
    _, trims, _ = level_trims
    de = np.degrees([t.elevator for t in trims])
    assert np.all(de < 0.0) and np.all(de > -10.0), de
    assert abs(de[0]) == pytest.approx(np.max(np.abs(de)))


def test_lef_at_limit_at_low_speed():
    """Study fig. 7 / TP-1538 schedule: the LEF is at its 25 deg limit at 70 m/s and retracts
    toward a few degrees at 250 m/s (tolerance 1e-9 rad on the limit)."""
    v = vehicle("hifi")
    atm = Atmosphere()
    low = trim_level(v, atm, 1500.0, 70.0)
    high = trim_level(v, atm, 1500.0, 250.0)
    assert low.lef == pytest.approx(math.radians(25.0), abs=1e-9)
    assert 0.0 <= high.lef < math.radians(8.0)


@pytest.mark.parametrize("aero_model", AERO_MODELS)
@pytest.mark.parametrize("V", [70.0, 100.0, 150.0, 250.0])
def test_one_g_coordinated_turn(aero_model, V):
    """Analytical coordinated level turn with a_c = g: lift-vector bank mu = 45 deg +- 0.5 deg
    (the Euler bank phi equals it at low alpha: at 250 m/s within 0.5 deg), radius V^2/a_c
    (500 m at 70 m/s, 6373 m at 250 m/s) within 1 %, zero body side force (1e-8); every
    case trims (a TrimError fails the test)."""
    v = vehicle(aero_model)
    tr = trim_turn(v, Atmosphere(), 1500.0, V, G0)
    assert math.degrees(tr.bank_wind) == pytest.approx(45.0, abs=0.5)
    assert tr.radius == pytest.approx(V**2 / G0, rel=0.01)
    assert abs(tr.residuals[-1]) < 1e-8
    if V == 250.0:
        assert math.degrees(tr.phi) == pytest.approx(45.0, abs=0.5)
        assert tr.radius == pytest.approx(6373.0, rel=0.01)
    if V == 70.0:
        assert tr.radius == pytest.approx(500.0, rel=0.01)


@pytest.mark.parametrize("aero_model", AERO_MODELS)
def test_no_trim_names_its_limit(aero_model):
    """A 9 g level turn at 100 m/s cannot be flown (CL required ~ 6): TrimError naming the
    limit (alpha, lift or thrust), never a silent result."""
    v = vehicle(aero_model)
    with pytest.raises(TrimError) as info:
        trim_turn(v, Atmosphere(), 1500.0, 100.0, 9.0 * G0)
    assert info.value.limit in ("alpha", "thrust", "elevator", "bank", "sideslip", "aileron",
                                "rudder", "idle thrust", "lift")
    assert info.value.limit in str(info.value)
    assert "no trim" in str(info.value)


def test_trim_without_table_engine_reports_no_throttle():
    """A vehicle without the S&L table engine trims on thrust alone: throttle is None (the
    documented TrimResult meaning, never NaN) and the thrust and attitude equal those of the
    same trim with the engine (same equations; the throttle is computed after the solve), to
    1e-12 relative."""
    atm = Atmosphere()
    with_engine = trim_level(vehicle("lofi"), atm, 1500.0, 150.0)
    bare = trim_level(build_vehicle("lofi", f16_airframe(11190.0), engine=None), atm, 1500.0,
                      150.0)
    assert bare.throttle is None
    assert 0.0 < with_engine.throttle <= 1.0
    assert bare.thrust == pytest.approx(with_engine.thrust, rel=1e-12)
    assert bare.alpha == pytest.approx(with_engine.alpha, rel=1e-12)
