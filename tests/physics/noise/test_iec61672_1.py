"""IEC 61672-1:2013 A-weighting against the standard's Table 3 design goals.

Reference: IEC 61672-1:2013 Table 3, A-weighting at the nominal frequencies
10 Hz - 20 kHz (design goals printed to 0.1 dB, computed by the standard from
eq. (E.6) at the exact base-10 mid-band frequencies). Transcription read from the
public repository jmrplens/phonometry, tests/environment/propagation/reference_data.py
(IEC61672_TABLE3, column A). Tolerance: 0.051 dB (half the printed 0.1 dB step,
plus the 0.00034 dB by which the printed A_1000 = -2.000 dB differs from exact
normalisation; see the test docstring).
"""

from __future__ import annotations

import numpy as np
import pytest

from enoise.errors import ModelRangeError
from enoise.noise import bands, iec61672_1

# (nominal frequency Hz, A dB) -- IEC 61672-1:2013 Table 3
IEC61672_1_TABLE_3_A = [
    (10, -70.4), (12.5, -63.4), (16, -56.7), (20, -50.5), (25, -44.7), (31.5, -39.4),
    (40, -34.6), (50, -30.2), (63, -26.2), (80, -22.5), (100, -19.1), (125, -16.1),
    (160, -13.4), (200, -10.9), (250, -8.6), (315, -6.6), (400, -4.8), (500, -3.2),
    (630, -1.9), (800, -0.8), (1000, 0.0), (1250, 0.6), (1600, 1.0), (2000, 1.2),
    (2500, 1.3), (3150, 1.2), (4000, 1.0), (5000, 0.5), (6300, -0.1), (8000, -1.1),
    (10000, -2.5), (12500, -4.3), (16000, -6.6), (20000, -9.3),
]  # fmt: skip


def test_table_3_design_goals():
    """A(f_m) at the exact mid-band frequencies against Table 3, all 34 bands
    10 Hz - 20 kHz: |delta| <= 0.051 dB (worst 160 Hz: -13.34996 vs -13.4, because
    eq. (E.6) with the printed A_1000 = -2.000 dB is 0.00034 dB above the exactly
    normalised curve); and the exactly normalised curve A(f) - A(1 kHz) rounds to every
    printed value. The nominal labels of bands.third_octave_bands match the table."""
    f_exact, f_nominal = bands.third_octave_bands(10.0, 20000.0)
    np.testing.assert_allclose(f_nominal, [row[0] for row in IEC61672_1_TABLE_3_A], rtol=0, atol=1e-9)
    with np.errstate(all="raise"):
        a = iec61672_1.a_weighting(f_exact)
        a_exactly_normalised = a - iec61672_1.a_weighting(1000.0)
    printed = np.array([row[1] for row in IEC61672_1_TABLE_3_A])
    delta = a - printed
    worst = int(np.argmax(np.abs(delta)))
    msg = f"worst {f_nominal[worst]} Hz: {a[worst]:.5f} vs {printed[worst]}"
    assert np.max(np.abs(delta)) <= 0.051, msg
    np.testing.assert_array_equal(np.round(a_exactly_normalised, 1), printed)


def test_pole_frequencies_and_normalisation():
    """Annex E: f_1 = 20.60 Hz, f_2 = 107.7 Hz, f_3 = 737.9 Hz, f_4 = 12194 Hz as
    printed (to their printed digits), and A(1 kHz) = 0 to 0.001 dB (A_1000 = -2.000)."""
    assert iec61672_1.F1 == pytest.approx(20.60, abs=0.005)
    assert iec61672_1.F2 == pytest.approx(107.7, abs=0.05)
    assert iec61672_1.F3 == pytest.approx(737.9, abs=0.05)
    assert iec61672_1.F4 == pytest.approx(12194.0, abs=0.5)
    assert float(iec61672_1.a_weighting(1000.0)) == pytest.approx(0.0, abs=1e-3)


def test_high_and_low_frequency_asymptotes():
    """Eq. (E.6) limits: +80 dB/decade (f^4) far below f_1 and -40 dB/decade far above f_4,
    each within 0.1 dB over one decade."""
    low = iec61672_1.a_weighting(np.array([0.1, 1.0]))
    assert low[1] - low[0] == pytest.approx(80.0, abs=0.1)
    high = iec61672_1.a_weighting(np.array([1e6, 1e7]))
    assert high[0] - high[1] == pytest.approx(40.0, abs=0.1)


@pytest.mark.parametrize("f", [0.0, -10.0, float("nan"), float("inf")])
def test_bad_frequency_raises(f):
    """Non-positive or non-finite frequency -> ModelRangeError (no NaN/-inf dB)."""
    with pytest.raises(ModelRangeError):
        iec61672_1.a_weighting(f)
