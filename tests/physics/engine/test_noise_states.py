"""Noise-source states of the F100 cycle (enoise.engine.noise_states).

References: the isentropic nozzle relations (Anderson, Modern Compressible Flow), the
engine's own station values (identity checks), the F100 published fan diameter (Fenrich 2015).
"""

from __future__ import annotations

import math

import pytest

from enoise.engine import F100Engine
from enoise.engine import noise_states as ns
from enoise.errors import ModelRangeError


@pytest.fixture(scope="module")
def sls_military():
    eng = F100Engine()
    return eng, eng.steady(0.77, 0.0, 0.0, 101325.0, 288.15)


def test_ideal_nozzle_is_ideally_expanded(sls_military):
    """Below the A9/A8 limit of 1.4 the model's nozzle is at its ideal area ratio: the isentropic
    M_j from NPR equals the design Mach number of A9/A8 (1e-6), so the shock noise is zero."""
    _, out = sls_military
    assert out.nozzle_exit_area / out.nozzle_throat_area < 1.4
    assert ns.fully_expanded_mach(out) == pytest.approx(ns.nozzle_design_mach(out), abs=1e-6)


def test_fan_state_from_stations(sls_military):
    """Fan airflow W2, stage rise (Tt13 - Tt2)/3, shaft speed N1 x 10400 rpm, BPF = B N; tip
    tangential Mach pi D N / c with D = 0.928 m (Fenrich) and c at the fan-face static
    temperature (bounded by c at Tt2): identities to 1e-12, the Mach number bracket exact."""
    eng, out = sls_military
    st = out.stations
    fan = ns.fan_state(out, eng.design)
    assert fan.mass_flow == pytest.approx(st["W2"], rel=1e-12)
    assert fan.temperature_rise == pytest.approx((st["Tt13"] - st["Tt2"]) / 3, rel=1e-12)
    assert fan.blade_passing_frequency == pytest.approx(40 * 10400 / 60, rel=1e-9)
    u_tip = math.pi * 0.928 * 10400 / 60
    assert u_tip / math.sqrt(1.4 * 287.05 * st["Tt2"]) < fan.tip_tangential_mach
    assert fan.tip_relative_mach > fan.tip_tangential_mach > 1.0


def test_combustor_state_from_stations(sls_military):
    eng, out = sls_military
    st = out.stations
    cs = ns.combustor_state(out, eng.design)
    assert (cs.mass_flow, cs.Tt_in, cs.Tt_out, cs.Pt_in) == (st["W3"], st["Tt3"], st["T4"], st["Pt3"])
    assert cs.turbine_temperature_drop_design == pytest.approx(eng.design.state["T4"] - eng.design.state["Tt5"])


def test_failed_point_is_refused():
    from enoise.engine.engine import EngineOutput
    bad = EngineOutput(*([0.0] * 18), converged=False, residual=1.0, throttle=0.5, airflow=0.0, sfc=0.0)
    with pytest.raises(ModelRangeError, match="did not converge"):
        ns.combustor_state(bad, F100Engine().design)


def test_shock_noise_only_beyond_the_nozzle_area_limit():
    """Shock-associated noise in the F100 model (enoise.noise.sources): at take-off power the
    variable nozzle sets A9 to the ideal exit area (A9/A8 < 1.4), so M_j = M_d (1e-6; the
    residue beta ~ 3e-7 of the nozzle iteration) and the shock spectrum is below the noise
    kernel's -100 dB level floor already at 1 m, i.e. silent; at Mach 1.2, 9 km, full afterburner the nozzle is at
    its A9/A8 = 1.4 limit, the jet is under-expanded (M_j > M_d + 0.1) and the spectrum is
    positive (forward arc above 60 dB re 20 uPa at 1 m in the loudest band)."""
    import numpy as np

    from enoise.atmosphere import pressure, temperature
    from enoise.noise.bands import third_octave_bands
    from enoise.noise.kernel import LEVEL_FLOOR_DB
    from enoise.noise.shock_associated_noise import shock_associated_spectrum

    f, _ = third_octave_bands(50.0, 10000.0)
    theta = np.radians(np.arange(0.0, 181.0, 10.0))
    eng = F100Engine()
    for thr, mach, h, limited in ((0.74, 0.0, 0.0, False), (0.74, 0.3, 300.0, False),
                                  (1.0, 1.2, 9000.0, True)):
        p, t = float(pressure(h)), float(temperature(h))
        out = eng.steady(thr, mach, h, p, t)
        n = ns.noise_outputs(out, eng.design)
        ratio = out.nozzle_exit_area / out.nozzle_throat_area
        p2 = shock_associated_spectrum(f, theta, out.jet_velocity, out.jet_T_total,
                                       n["jet_fully_expanded_Mach"], out.jet_area,
                                       n["nozzle_design_Mach"], min(mach, 0.95), t, p)
        if limited:
            assert ratio == pytest.approx(1.4, abs=1e-9)
            assert n["jet_fully_expanded_Mach"] > n["nozzle_design_Mach"] + 0.1
            assert 10 * np.log10(p2[:9].max() / 4e-10) > 60.0
        else:
            assert ratio < 1.4
            assert n["jet_fully_expanded_Mach"] == pytest.approx(n["nozzle_design_Mach"], abs=1e-6)
            assert np.all(10 * np.log10(np.maximum(p2, 1e-300) / 4e-10) < LEVEL_FLOOR_DB)
