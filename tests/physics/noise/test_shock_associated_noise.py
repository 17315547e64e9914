"""Broadband shock-associated noise (enoise.noise.shock_associated_noise).

References named per test: MIT-LAE/pyna's regression case of its SAE ARP876 shock module
(tests/test_source_noise.py, NASA STCA 55t departure state; Zorumski 1982 NASA TM-83199 part 2
sec. 8.5), the method's analytical limits (subsonic / ideally expanded jet, beta^eta scaling),
the isentropic area-Mach relation.
"""

from __future__ import annotations

import numpy as np
import pytest

from enoise.atmosphere import R_AIR
from enoise.errors import ModelRangeError
from enoise.noise import shock_associated_noise as san
from enoise.noise.bands import third_octave_bands

F_PYNA = np.array([50.11872336, 63.09573445, 79.43282347, 100., 125.89254118, 158.48931925,
                   199.5262315, 251.18864315, 316.22776602, 398.10717055, 501.18723363,
                   630.95734448, 794.32823472, 1000., 1258.92541179, 1584.89319246,
                   1995.26231497, 2511.88643151, 3162.27766017, 3981.07170553, 5011.87233627,
                   6309.5734448, 7943.28234724, 10000.])
F_BANDS, _ = third_octave_bands(50.0, 10000.0)
THETA = np.radians(np.arange(0.0, 181.0, 5.0))
T_AMB, P_AMB = 288.15, 101325.0


def f100_like(**kw):
    state = dict(jet_velocity=600.0, jet_T_total=810.0, jet_Mach=1.3, jet_area=0.28,
                 design_mach=1.0, flight_mach=0.0, T_amb=T_AMB, p_amb=P_AMB)
    state.update(kw)
    return state


def test_pyna_regression_case():
    """pyna's shock regression: V*=1.0585, Mj=1.2, A*=0.60222 (A_e = 10.334 ft^2), Tt*=1.5929,
    theta = 90 deg, M0 = 0.3113, c0 = 343.75344 m/s, rho0 = 1.11564 kg/m^3, SPL at 1 ft.
    pyna's test passes its last two arguments in swapped order, so its expected levels are
    for N_s = 3 shock cells and 8 engines. Tolerance 0.01 dB (same equations, float rounding)."""
    expected = np.array([134.09207359, 137.19131432, 139.86477659, 141.91216342, 143.26672494,
                         144.70692682, 147.29713692, 152.83348526, 159.51614615, 161.50316897,
                         157.20886573, 157.31220895, 158.68293201, 156.09670451, 155.37145031,
                         154.41027222, 153.16400365, 151.88766964, 150.52031529, 149.35796059,
                         148.03946627, 146.75725837, 145.55435562, 144.35687282])
    c0, rho0 = 343.75344, 1.1156405329761
    T0 = c0**2 / (1.4 * R_AIR)
    p0 = rho0 * R_AIR * T0
    a_e = 10.334 * 0.3048**2
    p2 = san.shock_associated_spectrum(F_PYNA, [np.pi / 2], 1.0585 * c0, 1.5929 * T0, 1.2,
                                       0.60222 * a_e, 1.0, 0.3113, T0, p0, n_shock_cells=3)
    spl = 10 * np.log10(8 * p2[0] / 20e-6**2) + 20 * np.log10(1 / 0.3048)
    assert np.max(np.abs(spl - expected)) < 0.01, np.round(spl - expected, 3)


@pytest.mark.parametrize("mach", [0.6, 0.95, 1.0])
def test_subsonic_jet_is_silent(mach):
    """No shock cells in a subsonic (or sonic) jet: zero mean-square pressure (exact)."""
    p2 = san.shock_associated_spectrum(F_BANDS, THETA, **f100_like(jet_Mach=mach, jet_velocity=400))
    assert p2.shape == (THETA.size, F_BANDS.size)
    assert np.all(p2 == 0.0)


@pytest.mark.parametrize("mach", [1.05, 1.2, 1.6])
def test_ideally_expanded_jet_is_silent(mach):
    """M_j = M_d (ideally expanded C-D nozzle): zero (exact), Tam & Tanna 1982."""
    p2 = san.shock_associated_spectrum(F_BANDS, THETA, **f100_like(jet_Mach=mach, design_mach=mach))
    assert np.all(p2 == 0.0)


def test_beta_scaling_with_design_mach():
    """Same jet, two design Mach numbers: the spectra differ only by beta^4 (beta <= 1, eta = 4),
    beta^2 = |Mj^2 - Md^2|; sigma holds the cell spacing (Mj^2 - 1)^0.5 and is unchanged.
    Tolerance 1e-9 relative."""
    a = san.shock_associated_spectrum(F_BANDS, THETA, **f100_like(jet_Mach=1.4, design_mach=1.1))
    b = san.shock_associated_spectrum(F_BANDS, THETA, **f100_like(jet_Mach=1.4, design_mach=1.3))
    ratio = ((1.4**2 - 1.1**2) / (1.4**2 - 1.3**2)) ** 2
    np.testing.assert_allclose(a / b, ratio, rtol=1e-9)


def test_over_and_under_expansion_radiate_alike():
    """Over-expanded (Md > Mj) and under-expanded (Md < Mj) jets with equal |Mj^2 - Md^2| give
    the same level (eq. 4'); tolerance 1e-9 relative."""
    mj = 1.3
    md_under = 1.1
    md_over = np.sqrt(2 * mj**2 - md_under**2)
    a = san.shock_associated_spectrum(F_BANDS, THETA, **f100_like(jet_Mach=mj, design_mach=md_under))
    b = san.shock_associated_spectrum(F_BANDS, THETA, **f100_like(jet_Mach=mj, design_mach=md_over))
    np.testing.assert_allclose(a, b, rtol=1e-9)


def test_eta_continuous_at_beta_one():
    """eta jumps from 4 to 2 at beta = 1 where beta^eta = 1: the level is continuous
    (0.05 dB across beta = 1 +- 1e-6)."""
    md = 1.0
    mj_at = np.sqrt(2.0)
    lo = san.shock_associated_spectrum(F_BANDS, THETA, **f100_like(jet_Mach=mj_at - 1e-6, design_mach=md))
    hi = san.shock_associated_spectrum(F_BANDS, THETA, **f100_like(jet_Mach=mj_at + 1e-6, design_mach=md))
    assert np.max(np.abs(10 * np.log10(hi / lo))) < 0.05


def test_forward_flight_amplifies_forward_arc():
    """(1 - M0 cos theta)^-4 at fixed emitted frequency: at theta = 0 and the band where sigma is
    the same, the level rises by -40 lg(1 - M0); checked with a single band scaled by 1/(1-M0)
    (tolerance 1e-6 dB)."""
    m0 = 0.3
    f_static = np.array([1000.0])
    f_flight = f_static / (1 - m0)
    a = san.shock_associated_spectrum(f_static, [0.0], **f100_like())
    b = san.shock_associated_spectrum(f_flight, [0.0], **f100_like(flight_mach=m0))
    assert abs(10 * np.log10(b / a)[0, 0] + 40 * np.log10(1 - m0)) < 1e-6


@pytest.mark.parametrize("area_ratio, gamma, mach", [(1.0, 1.4, 1.0), (1.6875, 1.4, 2.0),
                                                      (1.1762, 1.4, 1.5), (1.0304, 1.4, 1.2)])
def test_design_mach_from_area_ratio(area_ratio, gamma, mach):
    """Isentropic A/A* table values (e.g. Anderson, Modern Compressible Flow, App. A, gamma = 1.4:
    M = 1.2: 1.030, 1.5: 1.176, 2.0: 1.688); tolerance 2e-3 in Mach (table rounding)."""
    assert abs(san.design_mach_number(area_ratio, gamma) - mach) < 2e-3


def test_hard_limits_name_the_input():
    with pytest.raises(ModelRangeError, match="design Mach"):
        san.shock_associated_spectrum(F_BANDS, THETA, **f100_like(design_mach=0.9))
    with pytest.raises(ModelRangeError, match="flight_mach"):
        san.shock_associated_spectrum(F_BANDS, THETA, **f100_like(flight_mach=1.0))
    with pytest.raises(ModelRangeError, match="area ratio"):
        san.design_mach_number(0.8)


def test_warnings_for_strong_shocks():
    """beta = 1.73 (Mj = 2 convergent nozzle) is beyond the method's data: one message, naming beta."""
    msgs = san.shock_associated_warnings(F_BANDS, THETA, **f100_like(jet_Mach=2.0, jet_velocity=900.0))
    assert any("beta" in m for m in msgs)
    assert san.shock_associated_warnings(F_BANDS, THETA, **f100_like(jet_Mach=0.9)) == []
