"""Core (combustion) noise, GE / SAE ARP876 method (enoise.noise.core_combustion).

References named per test: NASA STCA 55t departure verification levels (Berton et al. 2019) as
carried in MIT-LAE/pyna's tests/test_source_noise.py (ANOPP's combustion-noise output); the
normalisation of Zorumski 1982 (NASA TM-83199 part 2 sec. 8.2) tables; the method's scaling laws.
"""

from __future__ import annotations

import numpy as np
import pytest

from enoise.atmosphere import R_AIR
from enoise.errors import ModelRangeError
from enoise.noise import core_combustion as cc
from enoise.noise.bands import third_octave_bands

F_PYNA = np.array([50.11872336, 63.09573445, 79.43282347, 100., 125.89254118, 158.48931925,
                   199.5262315, 251.18864315, 316.22776602, 398.10717055, 501.18723363,
                   630.95734448, 794.32823472, 1000., 1258.92541179, 1584.89319246,
                   1995.26231497, 2511.88643151, 3162.27766017, 3981.07170553, 5011.87233627,
                   6309.5734448, 7943.28234724, 10000.])
STCA = {
    10.0: [98.0, 101.9, 105.7, 109.6, 113.2, 116.6, 119.4, 122.0, 124.3, 126.1, 127.4, 127.6,
           126.4, 124.7, 122.7, 119.9, 117.1, 114.1, 110.5, 106.4, 102.7, 99.0, 94.6, 90.5],
    90.0: [103.9, 107.9, 112.1, 115.3, 118.1, 121.2, 123.5, 125.5, 127.0, 128.1, 127.1, 125.6,
           123.5, 121.2, 118.4, 115.3, 112.1, 108.2, 104.2, 100.6, 96.7, 92.2, 88.0, 83.2],
    170.0: [97.9, 101.8, 105.2, 108.0, 110.8, 113.3, 115.1, 116.5, 117.3, 116.2, 114.6, 112.6,
            110.0, 107.2, 104.3, 100.7, 96.8, 93.0, 89.4, 85.2, 80.9, 76.7, 71.5, 66.7],
}
F_BANDS, _ = third_octave_bands(50.0, 10000.0)


def stca_state():
    """The STCA state in pyna's normalised inputs (mdot* 0.075252 re rho0 c0 A_e, A_e = 10.334
    ft^2; Tt* 2.4374 -> 5.0731 and dTt_des* 2.7073 re T0; Pt* 17.654 re p0) made dimensional with
    T0, p0 that give pyna's c0 = 343.75344 m/s and rho0 = 1.11564 kg/m^3."""
    c0, rho0 = 343.75344, 1.1156405329761
    t0 = c0**2 / (1.4 * R_AIR)
    p0 = rho0 * R_AIR * t0
    a_e = 10.334 * 0.3048**2
    state = cc.CombustorState(0.075252 * rho0 * c0 * a_e, 2.4374 * t0, 5.0731 * t0, 17.654 * p0,
                              2.7073 * t0)
    return state, t0, p0


@pytest.mark.parametrize("theta_deg, tol", [(10.0, 0.2), (90.0, 0.2), (170.0, 0.55)])
def test_stca_verification_levels(theta_deg, tol):
    """Three engines at 1 ft, M0 = 0.3113: the STCA (ANOPP) levels within 0.2 dB at 10 and
    90 deg and 0.55 dB at 170 deg (pyna's own tolerance is 0.52 dB; its directivity table
    merges ARP876E and Zorumski, which differ near the jet axis)."""
    state, t0, p0 = stca_state()
    p2 = cc.core_combustion_spectrum(F_PYNA, [np.radians(theta_deg)], state, 0.3113, t0, p0)
    spl = 10 * np.log10(3 * p2[0] / 20e-6**2) + 20 * np.log10(1 / 0.3048)
    assert np.max(np.abs(spl - np.array(STCA[theta_deg]))) < tol


def test_tables_are_normalised():
    """ANOPP convention <p^2> = Pi rho c D S/(4 pi r^2): the mean of D over the sphere and the sum
    of S over 1/3-octave bands are near 1 (0.95 +- 0.06 and 1.00 +- 0.01 from the tables)."""
    theta = np.radians(np.linspace(0.0, 180.0, 3601))
    mean_d = np.trapezoid(cc.directivity(theta) * np.sin(theta), theta) / 2.0
    assert abs(mean_d - 0.95) < 0.06
    n = np.arange(-11, 17)
    assert abs(cc.spectral_function(400.0 * 10 ** (n / 10)).sum() - 1.0) < 0.01


def test_scaling_laws():
    """Pi ~ W_c (dT/T_in)^2 Pt_in^2 dT_des^-4 (eq. 3): doubling each changes the level by
    +3.01, +6.02 (Pt), -12.04 (dT_des) dB; tolerance 1e-9 dB."""
    base = cc.CombustorState(40.0, 800.0, 1700.0, 2.0e6, 700.0)
    ref = cc.core_combustion_spectrum(F_BANDS, [1.0], base, 0.0, 288.15, 101325.0)
    for field, factor, db in (("mass_flow", 2.0, 10 * np.log10(2)), ("Pt_in", 2.0, 20 * np.log10(2)),
                              ("turbine_temperature_drop_design", 2.0, -40 * np.log10(2))):
        s = cc.CombustorState(**{**base.__dict__, field: getattr(base, field) * factor})
        p2 = cc.core_combustion_spectrum(F_BANDS, [1.0], s, 0.0, 288.15, 101325.0)
        np.testing.assert_allclose(10 * np.log10(p2 / ref), db, atol=1e-9)


def test_spectrum_peak_follows_doppler():
    """The peak band is the one holding 400 Hz emitted: 400 Hz static, 400/(1 - 0.3) = 571 Hz
    observed at theta = 0 in flight at M0 = 0.3 (band 630 Hz, the band nearest 571 Hz in log)."""
    state = cc.CombustorState(40.0, 800.0, 1700.0, 2.0e6, 700.0)
    static = cc.core_combustion_spectrum(F_BANDS, [0.0], state, 0.0, 288.15, 101325.0)[0]
    flight = cc.core_combustion_spectrum(F_BANDS, [0.0], state, 0.3, 288.15, 101325.0)[0]
    assert F_BANDS[np.argmax(static)] == pytest.approx(398.1, rel=1e-3)
    assert F_BANDS[np.argmax(flight)] == pytest.approx(631.0, rel=1e-3)


def test_hard_limits():
    with pytest.raises(ModelRangeError, match="Tt_out"):
        cc.core_combustion_spectrum(F_BANDS, [1.0], cc.CombustorState(40, 900, 800, 2e6, 700),
                                    0.0, 288.15, 101325.0)
    with pytest.raises(ModelRangeError, match="mass_flow"):
        cc.core_combustion_spectrum(F_BANDS, [1.0], cc.CombustorState(-1, 800, 1700, 2e6, 700),
                                    0.0, 288.15, 101325.0)
    msgs = cc.core_combustion_warnings(F_BANDS, [1.0], cc.CombustorState(40, 400, 1700, 5e6, 700),
                                       0.0, 288.15, 101325.0)
    assert any("temperature ratio" in m for m in msgs) and any("pressure ratio" in m for m in msgs)


def test_spectrum_range_warning_from_the_extremes_equals_the_full_array():
    """The soft warning on log10(f_e/f_p) beyond Zorumski Table III names the range of every
    (theta, f) pair; taken from the extremes of f and of the Doppler factor it is the range
    of the full (theta, f) array of log10(f (1 - M cos theta) / f_p), to the bit, at Mach 0,
    0.3 and 0.9 and for bands up to 40 kHz (beyond the table). Reference: the full array;
    tolerance: none."""
    from enoise.noise.source_tables import read_table

    state = cc.CombustorState(40, 800, 1700, 2e6, 700)
    theta = np.linspace(0.0, np.pi, 181)
    _, s = read_table("core_noise", "sae_arp876_core_spectrum.csv")
    wide = np.concatenate([F_BANDS, [12500.0, 20000.0, 40000.0]])
    for f in (F_BANDS, wide):
        for mach in (0.0, 0.3, 0.9):
            x = np.log10(f[None, :] * (1.0 - mach * np.cos(theta))[:, None] / cc.PEAK_FREQUENCY)
            msgs = [m for m in cc.core_combustion_warnings(f, theta, state, mach, 288.15, 101325.0)
                    if "log10(f_e/f_p)" in m]
            beyond = x.min() < s[0, 0] or x.max() > s[-1, 0]
            assert bool(msgs) == beyond
            if beyond:
                assert f"[{x.min():.2f}, {x.max():.2f}]" in msgs[0]
