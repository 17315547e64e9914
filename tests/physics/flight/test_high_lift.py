"""Take-off flap and landing-gear increments (enoise.flight.high_lift)."""

import math

import numpy as np
import pytest

from enoise.errors import ModelRangeError
from enoise.flight import aero_lofi, high_lift

D = math.pi / 180.0


@pytest.mark.parametrize("alpha_deg", [0.0, 8.0, 14.0])
def test_increments_appear_in_stability_axes(alpha_deg):
    """With flap 20 deg and gear down, lift_drag(CX, CZ) changes by exactly the documented
    increments (module docstring: dCL_flap + dCL_gear; dCD_flap + 2 K CL_clean dCL_flap +
    dCD_gear), dCm likewise; lateral coefficients unchanged (to 1e-12)."""
    a = alpha_deg * D
    clean = aero_lofi.coefficients(a, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 80.0, 0.0, 0.0, 0.0, 0.3)
    dirty = aero_lofi.coefficients(a, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 80.0, 0.0, 20 * D, 1.0, 0.3)
    CL0, CD0 = aero_lofi.lift_drag(clean[0], clean[2], a)
    CL1, CD1 = aero_lofi.lift_drag(dirty[0], dirty[2], a)
    p = high_lift.DEFAULT
    assert CL1 - CL0 == pytest.approx(p.dCL_flap + p.dCL_gear, abs=1e-12)
    assert CD1 - CD0 == pytest.approx(
        p.dCD_flap + 2 * p.K_induced * CL0 * p.dCL_flap + p.dCD_gear, abs=1e-12)
    assert dirty[4] - clean[4] == pytest.approx(p.dCm_flap + p.dCm_gear, abs=1e-12)
    for k in (1, 3, 5):
        assert dirty[k] == clean[k]


def test_linear_in_deflection_and_gear():
    """Increments are linear in flap angle and gear position (half flap -> half dCL)."""
    dCL, dCD, dCm = high_lift.increments(10 * D, 0.5)
    p = high_lift.DEFAULT
    assert dCL == pytest.approx(0.5 * p.dCL_flap + 0.5 * p.dCL_gear, rel=1e-12)
    assert dCD == pytest.approx(0.5 * p.dCD_flap + 0.5 * p.dCD_gear, rel=1e-12)
    v = high_lift.increments(np.array([0.0, 20 * D]), np.array([0.0, 1.0]))
    assert v[1][0] == 0.0 and v[1][1] == pytest.approx(p.dCD_flap + p.dCD_gear)


def test_out_of_range():
    """Flap outside 0..20 deg or gear outside 0..1 raises ModelRangeError."""
    for flap, gear in ((21 * D, 0.0), (-1 * D, 0.0), (0.0, 1.1), (0.0, -0.1)):
        with pytest.raises(ModelRangeError):
            high_lift.increments(flap, gear)


def test_glauert_flap_effectiveness():
    """Glauert thin-airfoil flap effectiveness: tau(0.25) = 0.609 (theta = 2 pi/3),
    tau(0.5) = 1 - (pi/2 - 1)/pi = 0.818 (theta = pi/2), tau -> 1 as cf/c -> 1 (1e-12)."""
    assert high_lift.glauert_flap_effectiveness(0.25) == pytest.approx(
        1 - (2 * math.pi / 3 - math.sin(2 * math.pi / 3)) / math.pi, abs=1e-12)
    assert high_lift.glauert_flap_effectiveness(0.5) == pytest.approx(1 - (math.pi / 2 - 1) / math.pi,
                                                                     abs=1e-12)
    assert high_lift.glauert_flap_effectiveness(0.999999) == pytest.approx(1.0, abs=1e-6)


def test_default_increments_are_the_documented_estimate():
    """DEFAULT equals estimate_increments() with the docstring's inputs, and the hand
    calculation dCL = 2 pi tau eta delta (CLa/2pi) (S_f/S) cos(30 deg) (to 1e-12)."""
    tau = high_lift.glauert_flap_effectiveness(0.25)
    dCL = 2 * math.pi * tau * 0.70 * math.radians(20) * (3.6 / (2 * math.pi)) * 0.33 * math.cos(
        math.radians(30))
    assert high_lift.DEFAULT.dCL_flap == pytest.approx(dCL, abs=1e-12)
    dCD = 0.9 * 0.25**1.38 * 0.33 * math.sin(math.radians(20)) ** 2 + (0.15 * dCL) ** 2
    assert high_lift.DEFAULT.dCD_flap == pytest.approx(dCD, abs=1e-12)
    assert high_lift.DEFAULT.dCm_gear == pytest.approx(-0.02 * 1.0 / (11.32 * 0.3048), abs=1e-12)


def test_induced_drag_factor_matches_the_tables():
    """K_induced = 0.115 is the clean polar's dCD/d(CL^2) between alpha 0 and 5 deg in both
    aero models (module docstring); checked to +-10 %."""
    from enoise.flight import aero_hifi

    a = np.array([0.0, 5.0]) * D
    z = np.zeros(2)
    for mod, kw in ((aero_lofi, {}), (aero_hifi, {"lef": z})):
        c = mod.coefficients(a, z, z, z, z, z, z, z, 150.0 + z, **kw)
        CL, CD = aero_lofi.lift_drag(c[0], c[2], a)
        K = (CD[1] - CD[0]) / (CL[1] ** 2 - CL[0] ** 2)
        assert K == pytest.approx(high_lift.DEFAULT.K_induced, rel=0.10), (mod.__name__, K)
