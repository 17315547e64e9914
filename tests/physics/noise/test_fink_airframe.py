"""Airframe noise, Fink's method (enoise.noise.fink_airframe).

References named per test: Zorumski 1982 (NASA TM-83199 part 2 sec. 8.8) normalisation of
eq. 1 (unit-mean directivities, unit-sum spectra); Fink's velocity laws (trailing edge M^5 with
the boundary-layer thickness ~ Re^-0.2, flaps and gear M^6); spherical spreading 1/r^2 (the
1 m level times 1/r^2 is the far-field law); the F-16 geometry file's published values.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from enoise.errors import ModelRangeError
from enoise.noise import fink_airframe as fa
from enoise.noise.bands import third_octave_bands

F_BANDS, _ = third_octave_bands(50.0, 10000.0)
T0, P0 = 288.15, 101325.0
GEOM = fa.f16_geometry()


def test_f16_geometry_published_values():
    """Wing 300 ft^2 and 30 ft (Stevens & Lewis Table 3.5-1), tails 63.7 and 54.75 ft^2 (JSBSim
    f16.xml), main tire 27.75 in; exact unit conversions (1e-6 relative)."""
    ft = 0.3048
    assert GEOM.wing_area == pytest.approx(300 * ft**2, rel=1e-6)
    assert GEOM.wing_span == pytest.approx(30 * ft, rel=1e-6)
    assert GEOM.horizontal_tail_area == pytest.approx(63.7 * ft**2, rel=1e-6)
    assert GEOM.vertical_tail_area == pytest.approx(54.75 * ft**2, rel=1e-6)
    assert GEOM.main_gear_tire_diameter == pytest.approx(27.75 * 0.0254, rel=1e-6)


def test_spectra_sum_to_one():
    """Each Fink spectrum sums to 1 over 1/3-octave bands (0.1-decade Strouhal steps), the
    normalisation of eq. 1: tolerance 0.012."""
    S = 10 ** (np.arange(-60, 61) / 10)
    trailing_edge, flap, gear = (np.vectorize(fn) for fn in
                                 (fa._trailing_edge, fa.flap_spectrum, fa.gear_spectra))
    sums = [trailing_edge(S, False).sum(), trailing_edge(S, True).sum(),
            flap(S, 1).sum(), flap(S, 3).sum(),
            *[g.sum() for g in gear(S, 2) + gear(S, 4)]]
    np.testing.assert_allclose(sums, 1.0, atol=0.012)


def _sphere_mean(fun):
    th = np.linspace(0, np.pi, 721)
    ph = np.linspace(0, 2 * np.pi, 721)
    T, P = np.meshgrid(th, ph, indexing="ij")
    return np.trapezoid(np.trapezoid(fun(T, P) * np.sin(T), ph, axis=1), th) / (4 * np.pi)


@pytest.mark.parametrize("flap", [0.2, 0.7])
def test_directivities_have_unit_mean(flap):
    """4 cos^2 phi cos^2(theta/2), 1.5 sin^2 theta, 3 sin^2 theta sin^2 phi and the flap dipole have
    unit mean over the sphere (analytical; quadrature tolerance 1e-4)."""
    fns = [lambda t, p: 4 * np.cos(p) ** 2 * np.cos(t / 2) ** 2,
           lambda t, p: 1.5 * np.sin(t) ** 2,
           lambda t, p: 3 * np.sin(t) ** 2 * np.sin(p) ** 2,
           lambda t, p: 3 * (np.sin(flap) * np.cos(t) + np.cos(flap) * np.sin(t) * np.cos(p)) ** 2]
    for fn in fns:
        assert _sphere_mean(fn) == pytest.approx(1.0, abs=1e-4)


def oaspl_power(p2):
    return p2.sum()


def test_velocity_laws():
    """At fixed emitted Strouhal content (OASPL over a wide band set), overall power scales as
    M^5 delta* ~ M^4.8 for the clean wing (delta* ~ Re^-0.2) and M^6 for flaps and gear;
    at theta = 90 deg (no convective factor). Tolerance 0.05 dB over a Mach doubling."""
    f = 10 ** (np.arange(-10, 50) / 10)  # 0.1 Hz .. 79 kHz: the whole spectra
    theta = [math.pi / 2]
    for comps, exponent, kw in ((("wing",), 4.8, {}), (("flaps",), 6.0, {"flap_deflection": 0.35}),
                                (("main_gear", "nose_gear"), 6.0, {"gear": 1.0})):
        a = fa.fink_airframe_spectrum(f, theta, GEOM, 0.15, T0, P0, components=comps, **kw).sum()
        b = fa.fink_airframe_spectrum(f, theta, GEOM, 0.30, T0, P0, components=comps, **kw).sum()
        assert 10 * np.log10(b / a) == pytest.approx(10 * exponent * np.log10(2), abs=0.05)


def test_gear_spectrum_shape():
    """Two-wheel gear wheel spectrum F = 13.59 S^2 (12.5 + S^2)^-2.25 peaks where dF/dS = 0:
    2 (12.5 + S^2) = 4.5 S^2, S^2 = 10 (analytical; tolerance 1e-3)."""
    S = np.linspace(0.5, 10, 20001)
    w, _ = np.vectorize(fa.gear_spectra)(S, 2)
    assert S[np.argmax(w)] == pytest.approx(math.sqrt(10.0), abs=1e-3)


def test_spectrum_matches_hand_evaluation_of_eq_1():
    """Every component at three (theta, phi) pairs and two bands against eq. 1 written out
    here term by term (Zorumski 1982 sec. 8.8 eqs. 1, 5, 7, 8, 10-29 as in the module
    docstring; rounding tolerance 1e-12 relative)."""
    m0, flap, gear = 0.3, 0.35, 0.6
    c0 = math.sqrt(1.4 * 287.05287 * T0)
    rho0 = P0 / (287.05287 * T0)
    bw = GEOM.wing_span
    mu = 1.458e-6 * T0**1.5 / (T0 + 110.4)

    def te(area, span, azimuth, fe, th):
        d = 0.37 * area / span**2 * (rho0 * m0 * c0 * area / (mu * span)) ** -0.2
        x = 10 * fe * d * span / (m0 * c0)
        return (4.464e-5 * m0**5 * d * (span / bw) ** 2 * 4 * azimuth * math.cos(th / 2) ** 2
                * 0.613 * x**4 * (x**1.5 + 0.5) ** -4)

    for th, ph in ((0.4, 0.0), (1.7, 0.9), (2.9, math.pi / 2)):
        for f in (100.0, 2000.0):
            fe = f * (1 - m0 * math.cos(th))
            total = (te(GEOM.wing_area, bw, math.cos(ph) ** 2, fe, th)
                     + te(GEOM.horizontal_tail_area, GEOM.horizontal_tail_span,
                          math.cos(ph) ** 2, fe, th)
                     + te(GEOM.vertical_tail_area, GEOM.vertical_tail_span,
                          math.sin(ph) ** 2, fe, th))
            S = fe * GEOM.flap_area / (m0 * GEOM.flap_span * c0)
            F = 0.0480 * S if S < 2 else (0.1406 * S**-0.55 if S <= 20 else 216.49 * S**-3)
            assert GEOM.flap_slots < 3
            total += (2.787e-4 * m0**6 * GEOM.flap_area / bw**2 * math.sin(flap) ** 2 * F * 3
                      * (math.sin(flap) * math.cos(th)
                         + math.cos(flap) * math.sin(th) * math.cos(ph)) ** 2)
            for n, wheels, d, length in (
                    (GEOM.main_gear_count, GEOM.main_gear_wheels, GEOM.main_gear_tire_diameter,
                     GEOM.main_gear_strut_length),
                    (GEOM.nose_gear_count, GEOM.nose_gear_wheels, GEOM.nose_gear_tire_diameter,
                     GEOM.nose_gear_strut_length)):
                assert wheels <= 2
                S = fe * d / (m0 * c0)
                total += gear * n * (
                    4.349e-4 * m0**6 * wheels * (d / bw) ** 2 * 1.5 * math.sin(th) ** 2
                    * 13.59 * S**2 * (12.5 + S**2) ** -2.25
                    + 2.753e-4 * m0**6 * (d / bw) ** 2 * (length / d) * 3 * math.sin(th) ** 2
                    * math.sin(ph) ** 2 * 5.325 * S**2 / (30 + S**8))
            expected = ((rho0 * c0**2) ** 2 * bw**2 * total
                        / (4 * math.pi * (1 - m0 * math.cos(th)) ** 4))
            got = fa.fink_airframe_spectrum([f], [th], GEOM, m0, T0, P0, flap, gear, ph)
            assert got[0, 0] == pytest.approx(expected, rel=1e-12)


def test_gear_and_flap_switch_off():
    """Gear up and flaps at 0 give only trailing-edge noise; static aircraft is silent (exact)."""
    clean = fa.fink_airframe_spectrum(F_BANDS, [1.0], GEOM, 0.3, T0, P0)
    te = fa.fink_airframe_spectrum(F_BANDS, [1.0], GEOM, 0.3, T0, P0,
                                   components=("wing", "horizontal_tail", "vertical_tail"))
    np.testing.assert_allclose(clean, te, rtol=1e-12)
    assert np.all(fa.fink_airframe_spectrum(F_BANDS, [1.0], GEOM, 0.0, T0, P0, 0.35, 1.0) == 0.0)
    dirty = fa.fink_airframe_spectrum(F_BANDS, [1.0], GEOM, 0.3, T0, P0, 0.35, 1.0)
    assert np.all(dirty > clean)


def test_limits():
    with pytest.raises(ModelRangeError, match="gear"):
        fa.fink_airframe_spectrum(F_BANDS, [1.0], GEOM, 0.3, T0, P0, gear=1.5)
    with pytest.raises(ModelRangeError, match="flight_mach"):
        fa.fink_airframe_spectrum(F_BANDS, [1.0], GEOM, 1.2, T0, P0)
    assert fa.fink_airframe_warnings(F_BANDS, [1.0], GEOM, 0.6, T0, P0)
