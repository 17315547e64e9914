"""Atmospheric absorption per one-third-octave band by SAE ARP 866A (1975).

Equations as reprinted in ISO 3891:1978 Annex A, clause A.2 (metric form of ARP 866A),
alpha in dB/100 m, theta the air temperature in degC, RH the relative humidity in %:

- classical + rotational absorption, plus molecular (vibrational) absorption:
  alpha = 10^(2.05 lg(f0/1000) + 1.1394e-3 theta - 1.916984)
          + eta(delta) 10^(lg f0 + 8.42994e-3 theta - 2.755624)
- argument of the molecular term:
  delta = sqrt(1010/f0) 10^(lg RH - 1.328924 + 3.179768e-2 theta - 2.173716e-4 theta^2
                             + 1.7496e-6 theta^3)
- eta(delta): ARP 866A table (ISO 3891 Annex A, Table 1), data file
  enoise/data/propagation/sae_arp866a_eta.csv, read with a three-point ("a form of")
  quadratic interpolation as the note of that table requires: between entries i and
  i+1 the parabola through entries i-1, i, i+1 (entries 0, 1, 2 in the first interval),
  and eta = 0.200 from delta = 6.50 on, where the table holds 0.200. With it the
  formula reproduces every cell of ISO 3891 Table 10 (tests). ``interpolation="linear"``
  is the reading used by ECAC Doc 29.
- f0: the evaluation frequency of each band (ISO 3891 Annex A, Table 2, data file
  sae_arp866a_evaluation_frequencies.csv): the nominal band centre up to 4 kHz, the
  lower band edge (rounded) above -- ARP 866A's band correction.

ARP 866A is a BAND method (nominal bands 50 Hz..10 kHz), unlike the pure-tone ISO 9613-1;
it does not depend on pressure. Range: the formula was fitted for about 2..30 degC and
30..90 % RH; ISO 3891 tabulates it for -10..40 degC and 10..100 %. This module raises
ModelRangeError outside -10..40 degC, 0..100 % and the 24 bands, and reports the fitted
range through :func:`absorption_warnings`.
"""

from __future__ import annotations

from functools import lru_cache
from typing import Literal

import numpy as np

from ..data import read_table
from ..errors import ModelRangeError
from .bands import band_number

#: Tabulated temperature range of ISO 3891 Tables 3-12 [degC] (hard limits here).
THETA_MIN = -10.0
THETA_MAX = 40.0
#: Range the formula was fitted over (ISO 3891 A.2) [degC], [%] (soft limits).
THETA_FIT_MIN = 2.0
THETA_FIT_MAX = 30.0
RH_FIT_MIN = 30.0
RH_FIT_MAX = 90.0
#: eta is held at its last tabulated value 0.200 from this delta on.
ETA_PLATEAU_DELTA = 6.50
_KELVIN = 273.15
_SLACK = 1e-9


def _read_csv(name: str) -> np.ndarray:
    return read_table("propagation", name)[1]


@lru_cache(maxsize=1)
def eta_table() -> tuple[np.ndarray, np.ndarray]:
    """(delta, eta) of ARP 866A / ISO 3891 Annex A Table 1 (read-only arrays)."""
    table = _read_csv("sae_arp866a_eta.csv")
    delta, eta = table[:, 0].copy(), table[:, 1].copy()
    delta.flags.writeable = False
    eta.flags.writeable = False
    return delta, eta


@lru_cache(maxsize=1)
def evaluation_frequency_table() -> tuple[np.ndarray, np.ndarray]:
    """(band number, f0 [Hz]) of ISO 3891 Annex A Table 2 (read-only arrays)."""
    table = _read_csv("sae_arp866a_evaluation_frequencies.csv")
    n, f0 = table[:, 0].astype(int), table[:, 2].copy()
    n.flags.writeable = False
    f0.flags.writeable = False
    return n, f0


def evaluation_frequency(f) -> np.ndarray:
    """Evaluation frequency f0 [Hz] of the band containing f (ISO 3891 Table 2).

    Parameters
    ----------
    f : array_like
        Nominal or exact mid-band frequency of a band from 50 Hz to 10 kHz.
    """
    n_table, f0_table = evaluation_frequency_table()
    n = band_number(f)
    row = n - n_table[0]
    if np.any(row < 0) or np.any(row >= n_table.size):
        raise ModelRangeError(
            "sae_arp866a: frequencies must name one-third-octave bands from 50 Hz to 10 kHz "
            f"(ARP 866A / ISO 3891 Table 2), got {np.asarray(f)!r}"
        )
    return f0_table[row]


def eta(delta, interpolation: Literal["quadratic", "linear"] = "quadratic") -> np.ndarray:
    """Normalised molecular absorption eta(delta) [-] from ARP 866A Table 1 (ISO 3891).

    Parameters
    ----------
    delta : array_like
        Argument delta >= 0 of ISO 3891 A.2.
    interpolation : {"quadratic", "linear"}
        Three-point quadratic (default, see module docstring) or linear.
    """
    delta = np.asarray(delta, dtype=float)
    x, y = eta_table()
    if interpolation == "linear":
        return np.interp(delta, x, y)
    if interpolation != "quadratic":
        raise ModelRangeError(f"sae_arp866a.eta: interpolation must be 'quadratic' or 'linear', got {interpolation!r}")
    i = np.searchsorted(x, delta, side="right") - 1  # entry at or below delta
    j = np.clip(i - 1, 0, x.size - 3)  # first of the three nodes
    x0, x1, x2 = x[j], x[j + 1], x[j + 2]
    y0, y1, y2 = y[j], y[j + 1], y[j + 2]
    lagrange = (
        y0 * (delta - x1) * (delta - x2) / ((x0 - x1) * (x0 - x2))
        + y1 * (delta - x0) * (delta - x2) / ((x1 - x0) * (x1 - x2))
        + y2 * (delta - x0) * (delta - x1) / ((x2 - x0) * (x2 - x1))
    )
    return np.where(delta >= ETA_PLATEAU_DELTA, y[-1], lagrange)


def _check(T, relative_humidity, where):
    if not (np.all(np.isfinite(T)) and np.all(np.isfinite(relative_humidity))):
        raise ModelRangeError(f"{where}: temperature and humidity must be finite")
    theta = T - _KELVIN
    if np.any(theta < THETA_MIN - _SLACK) or np.any(theta > THETA_MAX + _SLACK):
        raise ModelRangeError(
            f"{where}: temperature {np.min(theta):.2f}..{np.max(theta):.2f} degC is outside the range "
            f"{THETA_MIN}..{THETA_MAX} degC tabulated for SAE ARP 866A (ISO 3891 Annex A)"
        )
    if np.any(relative_humidity < 0.0) or np.any(relative_humidity > 100.0):
        raise ModelRangeError(f"{where}: relative humidity must lie in 0..100 %")
    return theta


def absorption_coefficient(
    f, T, relative_humidity, interpolation: Literal["quadratic", "linear"] = "quadratic"
) -> np.ndarray:
    """One-third-octave-band attenuation coefficient by SAE ARP 866A [dB/m].

    alpha = [10^(2.05 lg(f0/1000) + 1.1394e-3 theta - 1.916984)
             + eta(delta) 10^(lg f0 + 8.42994e-3 theta - 2.755624)] / 100
    (ISO 3891:1978 Annex A, A.2, which gives dB/100 m), delta as in the module docstring,
    f0 from ISO 3891 Table 2. Arguments broadcast.

    Parameters
    ----------
    f : array_like
        Nominal or exact mid-band frequency of one-third-octave bands 50 Hz..10 kHz [Hz].
    T : array_like
        Air temperature [K], 263.15..313.15 (-10..+40 degC).
    relative_humidity : array_like
        Relative humidity [%], 0..100.
    interpolation : {"quadratic", "linear"}
        How eta is read between table entries (see module docstring).

    Returns
    -------
    ndarray
        alpha [dB/m].

    References
    ----------
    SAE ARP 866A (1975), "Standard values of atmospheric absorption as a function of
    temperature and humidity"; ISO 3891:1978 Annex A, A.2 and Tables 1, 2.
    """
    f0 = evaluation_frequency(f)
    T = np.asarray(T, dtype=float)
    relative_humidity = np.asarray(relative_humidity, dtype=float)
    theta = _check(T, relative_humidity, "sae_arp866a.absorption_coefficient")
    humid = relative_humidity > 0.0
    with np.errstate(divide="ignore"):
        lg_rh = np.where(humid, np.log10(np.where(humid, relative_humidity, 1.0)), 0.0)
    exponent = lg_rh - 1.328924 + 3.179768e-2 * theta - 2.173716e-4 * theta**2 + 1.7496e-6 * theta**3
    delta = np.where(humid, np.sqrt(1010.0 / f0) * 10.0**exponent, 0.0)
    classical = 10.0 ** (2.05 * np.log10(f0 / 1000.0) + 1.1394e-3 * theta - 1.916984)
    molecular = eta(delta, interpolation) * 10.0 ** (np.log10(f0) + 8.42994e-3 * theta - 2.755624)
    return (classical + molecular) / 100.0


def absorption_warnings(T, relative_humidity) -> list[str]:
    """Soft validity problems of ARP 866A (empty list if none).

    Reports temperature or humidity outside the range the formula was fitted over
    (about 2..30 degC, 30..90 % RH; ISO 3891 A.2).
    """
    T = np.asarray(T, dtype=float)
    relative_humidity = np.asarray(relative_humidity, dtype=float)
    theta = _check(T, relative_humidity, "sae_arp866a.absorption_warnings")
    problems = []
    if np.min(theta) < THETA_FIT_MIN or np.max(theta) > THETA_FIT_MAX:
        problems.append(
            f"SAE ARP 866A: temperature {np.min(theta):.1f}..{np.max(theta):.1f} degC outside the fitted "
            f"range {THETA_FIT_MIN}..{THETA_FIT_MAX} degC"
        )
    if np.min(relative_humidity) < RH_FIT_MIN or np.max(relative_humidity) > RH_FIT_MAX:
        problems.append(
            f"SAE ARP 866A: relative humidity {np.min(relative_humidity):.0f}..{np.max(relative_humidity):.0f} % "
            f"outside the fitted range {RH_FIT_MIN}..{RH_FIT_MAX} %"
        )
    return problems
