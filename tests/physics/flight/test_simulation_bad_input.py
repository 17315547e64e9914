"""Bad input to the F-16 flight model is rejected at construction.

Reference: the model's documented parameter ranges (F16Parameters docstring); each case must
raise ModelRangeError whose message names the parameter and the allowed range, before any
time step (so no NaN can reach an output).
"""

import math

import pytest

from enoise.errors import ModelRangeError
from enoise.flight.simulation import KT, F16Model, F16Parameters

CASES = [
    (dict(mass=0.0), "mass"),
    (dict(mass=-5.0), "mass"),
    (dict(mass=float("nan")), "mass"),
    (dict(throttle_takeoff=1.2), "throttle_takeoff"),
    (dict(throttle_climb=-0.1), "throttle_climb"),
    (dict(theta_climb=math.radians(31.0)), "theta_climb"),
    (dict(theta_climb=math.radians(-35.0)), "theta_climb"),
    (dict(V_cas_climb=60.0 * KT), "stall speed"),
    (dict(h0=500.0, h_final=400.0), "h_final"),
    (dict(procedure="landing"), "procedure"),
    (dict(aero_model="midfi"), "aero_model"),
    (dict(thrust_source="rocket"), "thrust_source"),
    (dict(procedure="turn", a_c=0.0), "a_c"),
    (dict(t_max=0.0), "t_max"),
]


@pytest.mark.parametrize("kwargs,needle", CASES, ids=[c[1] + "-" + str(i) for i, c in enumerate(CASES)])
def test_rejected_with_clear_message(kwargs, needle):
    """Each bad parameter raises ModelRangeError naming it (or, for KCAS, the stall speed)."""
    with pytest.raises(ModelRangeError) as info:
        F16Model(F16Parameters(aero_model=kwargs.pop("aero_model", "lofi"), **kwargs))
    assert needle in str(info.value)


def test_all_problems_reported_at_once():
    """Several bad parameters are all listed in one message."""
    with pytest.raises(ModelRangeError) as info:
        F16Model(F16Parameters(mass=-1.0, throttle_takeoff=2.0, procedure="x"))
    text = str(info.value)
    assert "mass" in text and "throttle_takeoff" in text and "procedure" in text


def test_level_trim_that_does_not_exist_fails_with_its_reason():
    """A level flight at 40 m/s at 1500 m has no trim (lift limit): TrimError with reason."""
    from enoise.flight.trim import TrimError

    with pytest.raises(TrimError) as info:
        F16Model(F16Parameters(aero_model="lofi", procedure="level", h0=1500.0, V_t0=40.0))
    assert info.value.limit and "no trim" in str(info.value)


@pytest.mark.parametrize("thrust_source", ["table", "engine"])
def test_supersonic_state_raises_instead_of_clamping_the_thrust_table(thrust_source):
    """The Stevens & Lewis thrust table ends at Mach 1 (S&L Table 3.4-1 / thrust_table range):
    a state at Mach ~1.05 (level trim at 1500 m, 250 m/s, velocity scaled to 350 m/s) raises
    ModelRangeError naming the Mach number, with table thrust (the derivative) and with engine
    thrust (the thrust_demand output of a fixed throttle: the auto-thrust of level flight on
    engine thrust demands the required thrust and needs no table), instead of a thrust
    clamped at Mach 1."""
    from dataclasses import replace

    m = F16Model(F16Parameters(procedure="level", h0=1500.0, V_t0=250.0,
                               thrust_source=thrust_source))
    if thrust_source == "engine":
        m.mode = replace(m.mode, throttle_mode="fixed")
    x = m.x.copy()
    x[3:6] *= 1.4
    with pytest.raises(ModelRangeError, match="Mach"):
        if thrust_source == "table":
            m.derivatives(x)
        else:
            m._signals(x)
