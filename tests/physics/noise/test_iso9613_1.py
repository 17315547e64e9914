"""ISO 9613-1:1993 atmospheric absorption against the standard's own tables.

References (values typed in below, with their table citation):
- ISO 9613-1:1993 Table 1 (pure-tone attenuation coefficient, dB/km, at
  101.325 kPa, computed by the standard at the exact mid-band frequencies,
  6.4 Note 5). Transcription read from the public repository jmrplens/phonometry,
  tests/environment/propagation/reference_data.py (ISO9613_1_TABLE1).
- ISO 9613-2:1996 Table 2 (octave-band attenuation coefficient, dB/km, six
  atmospheres), same repository and file (ISO9613_2_TABLE2).

Tolerance: half a unit of the last printed digit (the computed value must round
to the printed one), the strictest test a 3-significant-figure table allows.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from enoise.errors import ModelRangeError
from enoise.noise import bands, iso9613_1

P_REF = 101325.0

# (temperature degC, relative humidity %, nominal frequency Hz, alpha dB/km) -- ISO 9613-1 Table 1
ISO9613_1_TABLE_1 = [
    (-20.0, 10.0, 50.0, 0.589),
    (-20.0, 50.0, 1000.0, 9.14),
    (-20.0, 70.0, 8000.0, 27.8),
    (-20.0, 100.0, 10000.0, 47.0),
    (0.0, 10.0, 50.0, 0.302),
    (0.0, 50.0, 1000.0, 6.83),
    (0.0, 20.0, 2000.0, 34.6),
    (0.0, 100.0, 6300.0, 88.0),
    (5.0, 50.0, 1000.0, 5.08),
    (10.0, 70.0, 1000.0, 3.66),
    (10.0, 50.0, 4000.0, 46.7),
    (15.0, 50.0, 1000.0, 4.16),
    (15.0, 100.0, 10000.0, 105.0),
    (20.0, 50.0, 1000.0, 4.66),
    (20.0, 50.0, 2000.0, 9.86),
    (25.0, 50.0, 1000.0, 5.68),
    (25.0, 100.0, 2000.0, 11.4),
    (30.0, 50.0, 1000.0, 7.03),
    (30.0, 50.0, 4000.0, 24.5),
    (35.0, 50.0, 1000.0, 8.43),
    (40.0, 50.0, 1000.0, 9.52),
    (45.0, 50.0, 800.0, 7.16),
    (50.0, 50.0, 2000.0, 24.8),
]

# ISO 9613-2:1996 Table 2, alpha in dB/km for the octave bands 63 Hz .. 8 kHz
ISO9613_2_BANDS = (63.0, 125.0, 250.0, 500.0, 1000.0, 2000.0, 4000.0, 8000.0)
ISO9613_2_TABLE_2 = {
    (10.0, 70.0): (0.1, 0.4, 1.0, 1.9, 3.7, 9.7, 32.8, 117.0),
    (20.0, 70.0): (0.1, 0.3, 1.1, 2.8, 5.0, 9.0, 22.9, 76.6),
    (30.0, 70.0): (0.1, 0.3, 1.0, 3.1, 7.4, 12.7, 23.1, 59.3),
    (15.0, 20.0): (0.3, 0.6, 1.2, 2.7, 8.2, 28.2, 88.8, 202.0),
    (15.0, 50.0): (0.1, 0.5, 1.2, 2.2, 4.2, 10.8, 36.2, 129.0),
    (15.0, 80.0): (0.1, 0.3, 1.1, 2.4, 4.1, 8.3, 23.7, 82.8),
}


def _exact(f_nominal):
    return bands.exact_midband_frequency(bands.band_number(f_nominal))


def test_table_1_rounds_to_printed_value():
    """ISO 9613-1 Table 1, 23 cells from -20 to +50 degC, 10-100 % RH, 50 Hz-10 kHz:
    |computed - printed| <= 0.5 unit of the last printed digit (worst seen 0.48)."""
    worst = 0.0
    report = []
    for t_c, rh, f, printed in ISO9613_1_TABLE_1:
        with np.errstate(all="raise"):
            alpha_km = 1e3 * float(iso9613_1.absorption_coefficient(_exact(f), t_c + 273.15, P_REF, rh))
        ulp = 10.0 ** (math.floor(math.log10(printed)) - 2)
        err = abs(alpha_km - printed) / ulp
        worst = max(worst, err)
        report.append(f"{t_c:+.0f} C {rh:.0f} % {f:.0f} Hz: {alpha_km:.4f} vs {printed} ({err:.2f} ulp)")
    assert worst <= 0.5 + 1e-9, "\n".join(report)


def test_iso9613_2_table_2_octave_bands():
    """ISO 9613-2 Table 2 (values computed from ISO 9613-1 at exact mid-band
    frequencies): each cell within 0.05 dB/km (0.5 dB/km for values >= 100), i.e.
    half the last printed digit; the 15 degC / 80 % / 1 kHz cell is printed 4.1 where
    eq. (5) gives 4.15 (a print rounding), allowed 0.06 dB/km."""
    f = _exact(np.array(ISO9613_2_BANDS))
    for (t_c, rh), printed in ISO9613_2_TABLE_2.items():
        alpha_km = 1e3 * iso9613_1.absorption_coefficient(f, t_c + 273.15, P_REF, rh)
        for a, p, band in zip(alpha_km, printed, ISO9613_2_BANDS):
            tol = 0.5 if p >= 100.0 else 0.05
            if (t_c, rh, band) == (15.0, 80.0, 1000.0):
                tol = 0.06
            assert abs(a - p) <= tol + 1e-9, (t_c, rh, band, a, p)


def test_annex_b_saturation_pressure_at_triple_point():
    """Annex B eq. (B.3): at T = T_01 = 273.16 K, C = -6.8346 + 4.6151, so
    p_sat/p_r = 10^-2.2195 = 6.0325e-3 (611.25 Pa), to 1e-12 relative."""
    ratio = iso9613_1.saturation_vapour_pressure_ratio(273.16)
    assert ratio == pytest.approx(10.0 ** (-6.8346 + 4.6151), rel=1e-12)
    # within 0.3 % of the accepted triple-point vapour pressure 611.657 Pa
    assert ratio * P_REF == pytest.approx(611.657, rel=3e-3)


def test_relaxation_frequencies_equations_3_and_4():
    """Eqs. (3) and (4) at the reference state (T = T_0, p = p_r): dry air gives
    f_rO = 24 Hz and f_rN = 9 Hz exactly; h = 1 % gives
    f_rO = 24 + 4.04e4 * 1.02/1.391 and f_rN = 9 + 280 (exponent term 1 at T_0)."""
    assert iso9613_1.relaxation_frequency_oxygen(P_REF, 0.0) == pytest.approx(24.0, rel=1e-14)
    assert iso9613_1.relaxation_frequency_nitrogen(293.15, P_REF, 0.0) == pytest.approx(9.0, rel=1e-14)
    assert iso9613_1.relaxation_frequency_oxygen(P_REF, 1.0) == pytest.approx(24.0 + 4.04e4 * 1.02 / 1.391, rel=1e-14)
    assert iso9613_1.relaxation_frequency_nitrogen(293.15, P_REF, 1.0) == pytest.approx(289.0, rel=1e-14)


def test_broadcasting_receivers_by_bands():
    """Vectorised: f (n_band,) against T (n, 1) gives (n, n_band) equal to the
    scalar evaluations (to 1e-14 relative)."""
    f, _ = bands.third_octave_bands(50.0, 10000.0)
    T = np.array([[263.15], [288.15], [308.15]])
    alpha = iso9613_1.absorption_coefficient(f, T, P_REF, 60.0)
    assert alpha.shape == (3, f.size)
    for i in range(3):
        for j in (0, 11, 23):
            one = iso9613_1.absorption_coefficient(f[j], float(T[i, 0]), P_REF, 60.0)
            assert alpha[i, j] == pytest.approx(float(one), rel=1e-14)


@pytest.mark.parametrize(
    "f, T, p, rh",
    [
        (1000.0, 253.0, P_REF, 50.0),  # below -20 degC
        (1000.0, 323.3, P_REF, 50.0),  # above +50 degC
        (1000.0, 293.15, 250e3, 50.0),  # above 200 kPa
        (1000.0, 293.15, 0.0, 50.0),  # no pressure
        (1000.0, 293.15, P_REF, 101.0),  # RH > 100 %
        (1000.0, 293.15, P_REF, -1.0),  # RH < 0
        (20.0, 293.15, P_REF, 50.0),  # f/p = 2e-4 Hz/Pa < 4e-4
        (2e6, 293.15, P_REF, 50.0),  # f/p > 10 Hz/Pa
        (float("nan"), 293.15, P_REF, 50.0),
        (1000.0, float("inf"), P_REF, 50.0),
    ],
)
def test_outside_validity_raises(f, T, p, rh):
    """ISO 9613-1 clause 7 limits (T -20..+50 degC, p <= 200 kPa, 4e-4 <= f/p <= 10 Hz/Pa)
    and non-finite input raise ModelRangeError, never a silent extrapolation/NaN."""
    with pytest.raises(ModelRangeError):
        iso9613_1.absorption_coefficient(f, T, p, rh)


def test_humidity_accuracy_warnings():
    """Clause 7 accuracy classes: h >= 0.05 % gives no warning at 20 degC / 50 %;
    10 % RH at -20 degC (h = 0.012 %) reports +-20 %; dry air reports +-50 %."""
    assert iso9613_1.absorption_warnings(293.15, P_REF, 50.0) == []
    w = iso9613_1.absorption_warnings(253.15, P_REF, 10.0)
    assert len(w) == 1 and "20 %" in w[0]
    w = iso9613_1.absorption_warnings(293.15, P_REF, 0.0)
    assert len(w) == 1 and "50 %" in w[0]
