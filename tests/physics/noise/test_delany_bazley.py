"""Delany & Bazley (1970) ground impedance: both published coefficient sets, units,
time convention, validity reporting.

References (APMR "Delany-Bazley model" page, apmr.matelys.com, read through the search
tool; Chessell, JASA 62 (1977) 825, eqs. (15)-(16)):
- eq. (1): Z/(rho0 c0) = 1 + 9.08 (1e3 f/sigma)^-0.75 - j 11.9 (1e3 f/sigma)^-0.73,
  sigma in N m^-4 s = Pa s/m^2, exp(+j omega t);
- eq. (3) (Allard & Champoux): 1 + 0.0571 E^-0.754 - j 0.0870 E^-0.732, E = rho0 f/sigma;
- eqs. (2), (4): fitted for 0.01 < rho0 f/sigma < 1.
The values below are these printed formulas evaluated by hand (tolerance 1e-12
relative); the two forms must agree to 3 % (rounded constants) -- a wrong unit of
sigma (factor 1000) would put them a factor ~180 apart.
"""

from __future__ import annotations

import numpy as np
import pytest

from enoise.errors import ModelRangeError
from enoise.noise import delany_bazley


def test_delany_bazley_form_value_and_units():
    """Eq. (1) with sigma = 200e3 Pa s/m^2, f = 1000 Hz: 1e3 f/sigma = 5,
    Z = 1 + 9.08*5^-0.75 + i 11.9*5^-0.73 = 3.7156 + 3.6754 i (exp(-i omega t): Im Z > 0)."""
    z = complex(delany_bazley.normalized_impedance(1000.0, 200e3))
    expected = 1.0 + 9.08 * 5.0**-0.75 + 1j * 11.9 * 5.0**-0.73
    assert z == pytest.approx(expected, rel=1e-12)
    assert z.real == pytest.approx(3.7155, abs=1e-3) and z.imag == pytest.approx(3.6754, abs=1e-3)


def test_allard_champoux_form_value():
    """Eq. (3) at E = rho0 f/sigma = 0.1 (rho0 = 1.2, f = 1000 Hz,
    sigma = 12 kPa s/m^2): Z = 1 + 0.0571*0.1^-0.754 + i 0.087*0.1^-0.732."""
    z = complex(delany_bazley.normalized_impedance(1000.0, 12e3, form="allard_champoux", air_density=1.2))
    assert z == pytest.approx(1.0 + 0.0571 * 0.1**-0.754 + 1j * 0.087 * 0.1**-0.732, rel=1e-12)


def test_two_published_forms_agree():
    """Over the fitted range 0.01 <= E <= 1 (sigma 10-1000 kPa s/m^2) eq. (1)
    and eq. (3) (rho0 = 1.2) agree within 3 % in Re Z - 1 and Im Z (worst 2.5 % at E = 1)."""
    sigma = np.array([10e3, 50e3, 200e3, 1000e3])[:, None]
    e = np.geomspace(0.01, 1.0, 21)[None, :]
    f = e * sigma / 1.2
    a = delany_bazley.normalized_impedance(f, sigma)
    b = delany_bazley.normalized_impedance(f, sigma, form="allard_champoux")
    np.testing.assert_allclose(a.real - 1.0, b.real - 1.0, rtol=0.03)
    np.testing.assert_allclose(a.imag, b.imag, rtol=0.03)


def test_hard_ground_and_trends():
    """sigma = inf -> Z = inf (hard); larger sigma -> larger |Z|; Re Z > 1, Im Z > 0."""
    z = delany_bazley.normalized_impedance(np.array([100.0, 1000.0]), np.inf)
    assert np.all(np.isinf(z.real))
    f = np.geomspace(50.0, 10000.0, 24)
    z1 = delany_bazley.normalized_impedance(f, 50e3)
    z2 = delany_bazley.normalized_impedance(f, 500e3)
    assert np.all(np.abs(z2) > np.abs(z1))
    assert np.all(z1.real > 1.0) and np.all(z1.imag > 0.0)


def test_validity_warnings():
    """Fit range 0.01 <= rho0 f/sigma <= 1: grass (200 kPa s/m^2) at 2-10 kHz is inside
    (no warning); 50 Hz is outside (warning); hard ground is not reported."""
    assert delany_bazley.impedance_warnings(np.array([2000.0, 10000.0]), 200e3) == []
    w = delany_bazley.impedance_warnings(np.array([50.0, 10000.0]), 200e3)
    assert len(w) == 1 and "fitted range" in w[0]
    assert delany_bazley.impedance_warnings(50.0, np.inf) == []


@pytest.mark.parametrize("f, sigma", [(0.0, 200e3), (100.0, 0.0), (100.0, -1.0), (np.nan, 200e3), (100.0, np.nan)])
def test_bad_input_raises(f, sigma):
    """Non-positive or NaN frequency / flow resistivity -> ModelRangeError."""
    with pytest.raises(ModelRangeError):
        delany_bazley.normalized_impedance(f, sigma)


def test_unknown_form_raises():
    """An unknown coefficient set is an error, not a silent default."""
    with pytest.raises(ModelRangeError):
        delany_bazley.normalized_impedance(100.0, 200e3, form="miki")


def test_noise_model_reports_the_fit_range():
    """NoiseModel.propagation_warnings reports the Delany-Bazley fit range for the default
    grass (sigma = 200e3 Pa s/m^2) over 50 Hz - 10 kHz: E = rho0 f / sigma from 3.0e-4 to
    0.060 (exact mid-band 50.12 Hz and 10 kHz, rho0 = 1.2 kg/m^3), outside 0.01..1; a hard
    ground (sigma = inf) and no ground report nothing."""
    from enoise.noise.model import NoiseModel, NoiseParameters
    from enoise.noise.receivers import ReceiverGrid

    grid = ReceiverGrid(0.0, 100.0, 0.0, 100.0, 50.0)
    (message,) = NoiseModel(NoiseParameters(grid=grid)).propagation_warnings()
    assert "0.000301..0.06" in message
    assert NoiseModel(NoiseParameters(grid=grid, flow_resistivity=float("inf"))).propagation_warnings() == []
    assert NoiseModel(NoiseParameters(grid=grid, ground=False)).propagation_warnings() == []
