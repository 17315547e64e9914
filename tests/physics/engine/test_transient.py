"""F100 transient: spool dynamics and actuators; steady state is the limit of the transient.

References: the model's own steady-state solution (enoise.engine.engine.F100Engine.steady) —
a transient held at constant inputs must converge to it — and the power-balance form of the
spool dynamics (Walsh & Fletcher 2004, Chapter 8)."""

import numpy as np
import pytest

from enoise.engine.engine import F100Engine

SLS = dict(mach=0.0, altitude=0.0, p_amb=101325.0, T_amb=288.15)


def test_thrust_lags_throttle_and_settles_on_the_steady_state():
    """Idle -> military step at SLS: thrust after 0.2 s below 60 % of the step (it lags by
    about a second), monotone rise, and after 10 s equal to the steady military thrust to
    1e-6 relative (N1, N2, fuel flow too)."""
    eng = F100Engine()
    F0 = eng.start_transient(0.0, **SLS).thrust
    target = F100Engine().steady(0.77, **SLS)
    F = []
    t = np.arange(1, 201) * 0.05
    for _ in t:
        o = eng.advance(0.05, 0.77, **SLS)
        assert o.converged, o.message
        F.append(o.thrust)
    F = np.array(F)
    t90 = t[np.argmax(F > F0 + 0.9 * (target.thrust - F0))]
    print(f"\nidle -> military: F0 {F0:.0f} N, F(0.2 s) {F[3]:.0f} N, t90 {t90:.2f} s, "
          f"final {F[-1]:.1f} N vs steady {target.thrust:.1f} N")
    assert F[3] < F0 + 0.6 * (target.thrust - F0)
    assert 0.5 < t90 < 10.0
    assert np.all(np.diff(F) > -1e-3 * target.thrust)
    assert F[-1] == pytest.approx(target.thrust, rel=1e-6)
    assert o.N1 == pytest.approx(target.N1, rel=1e-6)
    assert o.N2 == pytest.approx(target.N2, rel=1e-6)
    assert o.fuel_flow == pytest.approx(target.fuel_flow, rel=1e-6)


def test_afterburner_and_deceleration_transients_settle():
    """Military -> maximum -> 30 % throttle at 3 km Mach 0.6: afterburner lit fraction follows
    its actuator, and each end state equals the steady state (1e-6 relative)."""
    c = dict(mach=0.6, altitude=3000.0, p_amb=70121.14, T_amb=268.66)
    eng = F100Engine()
    eng.start_transient(0.77, **c)
    o = eng.advance(0.1, 1.0, **c)
    assert 0.0 < o.afterburner < 0.5
    for _ in range(40):
        o = eng.advance(0.2, 1.0, **c)
    assert o.thrust == pytest.approx(F100Engine().steady(1.0, **c).thrust, rel=1e-6)
    for _ in range(60):
        o = eng.advance(0.25, 0.3, **c)
        assert o.converged, o.message
    assert o.thrust == pytest.approx(F100Engine().steady(0.3, **c).thrust, rel=1e-6)


def test_uninstalled_thrust_is_the_steady_reference_during_a_transient():
    """Only the installed engine has dynamics: during an idle -> military step the output
    thrust_uninstalled is the steady test-stand thrust at the demanded throttle (1e-9
    relative; its definition, engine.F100Engine.advance), while the installed thrust lags."""
    eng = F100Engine()
    eng.start_transient(0.0, **SLS)
    o = eng.advance(0.05, 0.77, **SLS)
    steady = F100Engine().steady(0.77, **SLS)
    assert o.thrust_uninstalled == pytest.approx(steady.thrust_uninstalled, rel=1e-9)
    assert o.thrust < 0.5 * steady.thrust
