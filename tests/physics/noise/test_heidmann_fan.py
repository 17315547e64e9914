"""Fan noise, Heidmann's method (enoise.noise.heidmann_fan).

References named per test: NASA STCA 55t departure verification levels (Berton et al. 2019,
ANOPP with the GE broadband revision) carried in MIT-LAE/pyna's tests/test_source_noise.py;
Heidmann NASA TM X-71763 (1979) figures (tone frequencies at blade-passing multiples, harmonic
fall-off, combination-tone peaks at f_b/2^k); the method's temperature-rise and flow scaling.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from enoise.atmosphere import R_AIR
from enoise.errors import ModelRangeError
from enoise.noise import heidmann_fan as hf
from enoise.noise.bands import third_octave_bands

F_PYNA = np.array([50.11872336, 63.09573445, 79.43282347, 100., 125.89254118, 158.48931925,
                   199.5262315, 251.18864315, 316.22776602, 398.10717055, 501.18723363,
                   630.95734448, 794.32823472, 1000., 1258.92541179, 1584.89319246,
                   1995.26231497, 2511.88643151, 3162.27766017, 3981.07170553, 5011.87233627,
                   6309.5734448, 7943.28234724, 10000.])
STCA_INLET_BROADBAND = {
    10.0: [35.0, 43.6, 52.1, 59.7, 66.9, 74.5, 81.0, 87.2, 93.2, 99.0, 104.1, 109.0, 113.6, 117.6,
           121.2, 124.9, 127.8, 130.3, 132.6, 134.6, 136.1, 137.2, 138.0, 138.4],
    90.0: [28.1, 36.2, 44.0, 51.0, 57.7, 64.7, 70.6, 76.2, 81.6, 86.8, 91.3, 95.6, 99.6, 103.0,
           106.1, 109.1, 111.4, 113.4, 115.1, 116.5, 117.4, 117.9, 118.1, 118.0],
    170.0: [-10.3, -2.7, 4.8, 11.3, 17.6, 24.1, 29.6, 34.7, 39.7, 44.5, 48.6, 52.4, 56.0, 59.0,
            61.7, 64.2, 66.1, 67.7, 68.9, 69.9, 70.3, 70.5, 70.2, 69.6],
}
F_BANDS, _ = third_octave_bands(50.0, 10000.0)


def stca():
    """pyna's normalised STCA fan inputs (dT* 0.17985 re 298.15 K, mdot* 0.42269 re rho0 c0 A_e,
    N* 0.41198 re c0/d, d* 1.12827, A* 0.91001 re A_e = 10.334 ft^2, B = 25, V = 48, M_d = 1.68,
    RSS 300 %) made dimensional; M_t = pi N*, M_tr = (M_t^2 + (mdot*/A*)^2)^0.5 as pyna."""
    c0, rho0 = 343.75344, 1.1156405329761
    t0 = c0**2 / (1.4 * R_AIR)
    p0 = rho0 * R_AIR * t0
    a_e = 10.334 * 0.3048**2
    mt = math.pi * 0.41198041
    mtr = math.hypot(mt, 0.42268729 / 0.91000581)
    shaft = 0.41198041 * c0 / (1.1282707 * math.sqrt(a_e))
    state = hf.FanState(0.42268729 * rho0 * c0 * a_e, 0.17984723 * 298.15, shaft, mtr, mt, 1.68,
                        25, 48, 300.0, False)
    return state, t0, p0


@pytest.mark.parametrize("theta_deg", [10.0, 90.0, 170.0])
def test_stca_inlet_broadband(theta_deg):
    """Three engines at 1 ft, M0 = 0.3113, GE broadband revision: the STCA levels within 0.5 dB
    (pyna's tolerance; the STCA bands are sub-band averaged, ours are band-centre values)."""
    state, t0, p0 = stca()
    p2 = hf.heidmann_fan_spectrum(F_PYNA, [math.radians(theta_deg)], state, 0.3113, t0, p0,
                                  components=("inlet_broadband",), broadband_revision="geae")
    spl = 10 * np.log10(3 * p2[0] / 20e-6**2) + 20 * np.log10(1 / 0.3048)
    assert np.max(np.abs(spl - np.array(STCA_INLET_BROADBAND[theta_deg]))) < 0.5


def subsonic_fan(**kw):
    s = dict(mass_flow=100.0, temperature_rise=40.0, shaft_frequency=100.0, tip_relative_mach=0.8,
             tip_tangential_mach=0.7, design_tip_relative_mach=0.9, blade_count=20, vane_count=45,
             rotor_stator_spacing=100.0, inlet_guide_vanes=False)
    s.update(kw)
    return hf.FanState(**s)


def test_tones_at_blade_passing_multiples():
    """Static, tones only: energy only in the bands holding h f_b = 2, 4, 6, 8, 10 kHz
    (B = 20, N = 100 rev/s, V = 25: cut on), with harmonic fall-off 0, 3, 6, 9, 12 dB (Heidmann
    Fig. 8; exact)."""
    p2 = hf.heidmann_fan_spectrum(F_BANDS, [math.radians(60)], subsonic_fan(vane_count=25), 0.0,
                                  288.15, 101325.0,
                                  components=("inlet_tones",))[0]
    bands = np.nonzero(p2)[0]
    np.testing.assert_allclose(F_BANDS[bands], [1995.3, 3981.1, 6309.6, 7943.3, 10000.0], rtol=1e-3)
    lv = 10 * np.log10(p2[bands])
    np.testing.assert_allclose(lv[0] - lv[1:], [3.0, 6.0, 9.0, 12.0], atol=1e-9)


def test_tone_frequency_doppler_shift():
    """In flight at M0 = 0.3 the fundamental observed at theta = 0 is f_b/(1 - M0) = 2857 Hz:
    the 3150 Hz band (exact 3162 Hz, edges 2818-3548 Hz), not the static 2000 Hz band."""
    p2 = hf.heidmann_fan_spectrum(F_BANDS, [0.0], subsonic_fan(), 0.3, 288.15, 101325.0,
                                  components=("inlet_tones",), n_harmonics=1)[0]
    assert F_BANDS[np.argmax(p2)] == pytest.approx(3162.3, rel=1e-3)


def test_tone_bands_are_the_first_band_holding_each_tone():
    """The band of each tone (searched in the ordered bands) is the first band whose edges
    f 10^(-1/20) .. f 10^(1/20) hold it, -1 for none: the same as testing every band, for
    tones spread over and beyond the bands (exact)."""
    from enoise.noise.bands import band_edges

    tones = np.geomspace(30.0, 15000.0, 4001)
    for bands in (F_BANDS, F_BANDS[::-1]):   # ordered, and unordered (every band tested)
        lo, hi = band_edges(bands)
        inside = (tones[:, None] >= lo[None, :]) & (tones[:, None] < hi[None, :])
        np.testing.assert_array_equal(hf._tone_bands(bands, tones),
                                      np.where(inside.any(axis=1), inside.argmax(axis=1), -1))


def test_continuous_components_have_no_jumps_in_angle():
    """In flight (M0 = 0.4) a rotor-stator tone changes band where its Doppler-shifted
    frequency crosses a band edge: the A-weighted level of all components jumps there (by
    more than 0.05 dB between emission angles 0.01 deg apart, whatever the spacing), that of
    CONTINUOUS_COMPONENTS changes by its slope times the spacing (below 0.01 dB; 0.026 dB at
    0.05 deg)."""
    from enoise.noise.iec61672_1 import a_weighting

    theta = np.radians(np.linspace(0.0, 180.0, 18001))
    weight = 10.0 ** (a_weighting(F_BANDS) / 10.0)
    steps = {}
    for name, components in (("all", hf.COMPONENTS), ("continuous", hf.CONTINUOUS_COMPONENTS)):
        p2 = hf.heidmann_fan_spectrum(F_BANDS, theta, subsonic_fan(vane_count=25), 0.4,
                                      288.15, 101325.0, components=components)
        steps[name] = np.max(np.abs(np.diff(10.0 * np.log10(p2 @ weight))))
    assert steps["all"] > 0.05
    assert steps["continuous"] < 0.01


def test_spectra_are_the_spectrum_and_its_continuous_part():
    """heidmann_fan_spectra: the spectrum and its CONTINUOUS_COMPONENTS part from one
    evaluation, the values of the two separate calls to the bit (supersonic tip: combination
    tones included)."""
    theta = np.radians(np.linspace(0.0, 180.0, 37))
    state = subsonic_fan(vane_count=25, tip_relative_mach=1.2)
    total, continuous = hf.heidmann_fan_spectra(F_BANDS, theta, state, 0.3, 288.15, 101325.0)
    np.testing.assert_array_equal(total, hf.heidmann_fan_spectrum(F_BANDS, theta, state, 0.3,
                                                                  288.15, 101325.0))
    np.testing.assert_array_equal(continuous, hf.heidmann_fan_spectrum(
        F_BANDS, theta, state, 0.3, 288.15, 101325.0, components=hf.CONTINUOUS_COMPONENTS))
    assert np.all(total >= continuous) and np.any(total > continuous)


def test_cut_off_fundamental():
    """V = 45 > 2 B with M_t = 0.7 < 1.05 |1 - V/B| is cut off: fundamental 8 dB lower than with
    V = 25 (not cut off), second harmonic unchanged (Heidmann Fig. 8, ANOPP eq. 8; exact)."""
    cut = hf.heidmann_fan_spectrum(F_BANDS, [1.0], subsonic_fan(), 0.0, 288.15, 101325.0,
                                   components=("inlet_tones",))[0]
    on = hf.heidmann_fan_spectrum(F_BANDS, [1.0], subsonic_fan(vane_count=25), 0.0, 288.15,
                                  101325.0, components=("inlet_tones",))[0]
    i1, i2 = np.argmin(abs(F_BANDS - 2000)), np.argmin(abs(F_BANDS - 4000))
    assert 10 * np.log10(on[i1] / cut[i1]) == pytest.approx(8.0, abs=1e-9)
    assert on[i2] == pytest.approx(cut[i2], rel=1e-12)


def test_broadband_scaling_with_temperature_rise_and_flow():
    """L ~ 20 lg dT + 10 lg W (eq. H1): doubling dT adds 6.02 dB, doubling W 3.01 dB (1e-9 dB)."""
    ref = hf.heidmann_fan_spectrum(F_BANDS, [1.0], subsonic_fan(), 0.0, 288.15, 101325.0)
    a = hf.heidmann_fan_spectrum(F_BANDS, [1.0], subsonic_fan(temperature_rise=80.0), 0.0, 288.15, 101325.0)
    b = hf.heidmann_fan_spectrum(F_BANDS, [1.0], subsonic_fan(mass_flow=200.0), 0.0, 288.15, 101325.0)
    np.testing.assert_allclose(10 * np.log10(a / ref), 20 * np.log10(2), atol=1e-9)
    np.testing.assert_allclose(10 * np.log10(b / ref), 10 * np.log10(2), atol=1e-9)


def test_broadband_peak_at_two_and_a_half_bpf():
    """Broadband spectrum (Fig. 5) peaks at 2.5 f_b: band 5000 Hz for f_b = 2000 Hz, and is
    10 lg exp(-0.5) = -2.17 dB at 2.5 f_b 2.2^(+-1) (tolerance 1e-9 dB)."""
    bpf = 2000.0
    assert hf.broadband_spectrum_db(2.5 * bpf, bpf) == pytest.approx(0.0)
    np.testing.assert_allclose(hf.broadband_spectrum_db([2.5 * bpf * 2.2, 2.5 * bpf / 2.2], bpf),
                               10 * np.log10(np.exp(-0.5)), atol=1e-9)


def test_combination_tones_peak_at_subharmonics():
    """Each combination-tone component peaks (F3 = 0 dB) at f_b/2^k (Heidmann Fig. 14) and the
    tones appear only for M_tr >= 1 (ANOPP's criterion)."""
    _, c = hf.read_table("fan_noise", "heidmann_combination_tone_coefficients.csv")
    for k, _, _, _, _, _, s3, o3, s4, o4 in c:
        x = 1.0 / 2.0**k
        assert s4 * np.log10(x) + o4 == pytest.approx(0.0, abs=1e-3)
        assert s3 * np.log10(x) + o3 == pytest.approx(0.0, abs=1e-3)
    sub = hf.heidmann_fan_spectrum(F_BANDS, [1.0], subsonic_fan(), 0.0, 288.15, 101325.0,
                                   components=("combination_tones",))
    assert np.all(sub == 0.0)
    sup = hf.heidmann_fan_spectrum(F_BANDS, [1.0], subsonic_fan(tip_relative_mach=1.3), 0.0,
                                   288.15, 101325.0, components=("combination_tones",))
    assert np.all(sup > 0.0)


def test_limits():
    with pytest.raises(ModelRangeError, match="tip_relative_mach"):
        hf.heidmann_fan_spectrum(F_BANDS, [1.0], subsonic_fan(tip_relative_mach=2.5), 0.0, 288.15, 101325.0)
    with pytest.raises(ModelRangeError, match="components"):
        hf.heidmann_fan_spectrum(F_BANDS, [1.0], subsonic_fan(), 0.0, 288.15, 101325.0, components=("x",))
    msgs = hf.heidmann_fan_warnings(F_BANDS, [1.0], subsonic_fan(tip_relative_mach=1.8), 0.0, 288.15, 101325.0)
    assert any("1.61" in m for m in msgs)
