"""Noise metrics per receiver: LA,max, its time, SEL, LA,den, LA(t) at reception time.

Definitions
-----------
- Reception time of the sound emitted at ``t_e``: ``t_r = t_e + r1(t_e) / c``.
- LA,max: maximum over emission steps of the A-weighted level LA [dB] (the level of each
  step is the energy level of that emission sample, no exponential time weighting); its
  time is the reception time of that step.
- SEL (sound exposure level, IEC 60050-801 IEV 801-22-17, as read at electropedia.org:
  time integral of the squared A-weighted pressure over the event, referred to
  (20 uPa)^2 x 1 s): ``L_AE = 10 lg( int 10^(LA(t_r)/10) dt_r / t0 )``, ``t0 = 1 s``.  The integral
  is over reception time; with the emission step ``dt_e`` a received interval is
  ``dt_r = dt_e (1 - M cos theta_v)`` (Doppler compression of reception time, see
  :func:`enoise.noise.geometry.doppler_compression`).  Rectangle rule: each emission
  sample carries ``dt_e``.
- LA,den (EU Environmental Noise Directive 2002/49/EC, Annex I, 1.1):
  ``Lden = 10 lg[(12 10^(Ld/10) + 4 10^((Le+5)/10) + 8 10^((Ln+10)/10)) / 24]`` with the
  period levels from per-movement SEL and movement counts per period,
  ``L_p = SEL + 10 lg N_p - 10 lg(T_p / 1 s)``, ``T_d = 12 h, T_e = 4 h, T_n = 8 h``
  (the period L_Aeq of N_p events of equal SEL, from the SEL definition).  Equivalently
  ``Lden = SEL + 10 lg(N_d + 10^0.5 N_e + 10 N_n) - 10 lg(86400)``.
- L_night (END Annex I, 1.1 and 1.2: the night period 23-07 h, 8 h, no penalty):
  ``Lnight = SEL + 10 lg N_n - 10 lg(28800)``.
- DNL, L_dn (US day-night average sound level, 14 CFR Part 150, section A150.205 and FAA
  Order 1050.1; ANSI S12.9 part 4): a 24-hour L_Aeq with a 10 dB penalty on the sound of
  22-07 h, ``DNL = 10 lg[(E_07-22 + 10 E_22-07) / 86400 s]``.  Its periods differ from the
  END's: with movement counts of the END periods (day 07-19, evening 19-23, night 23-07), the
  evening's movements are taken as spread evenly over its four hours, three quarters before
  22 h (no penalty) and one quarter after (10 dB): ``DNL = SEL + 10 lg(N_d + (3/4) N_e +
  10 ((1/4) N_e + N_n)) - 10 lg(86400)``.

Levels never become NaN or -inf: no sound at all is reported as LEVEL_FLOOR_DB.
"""

from __future__ import annotations

import numpy as np

from ..errors import ModelRangeError
from .kernel import LEVEL_FLOOR_DB

#: Reference duration of SEL [s].
SEL_REFERENCE_DURATION = 1.0
#: Lengths of the day, evening, night periods [s] (END Annex I: 12 h, 4 h, 8 h).
PERIOD_SECONDS = {"day": 12 * 3600.0, "evening": 4 * 3600.0, "night": 8 * 3600.0}
#: Penalties of the evening and night periods [dB] (END Annex I).
PERIOD_PENALTY_DB = {"day": 0.0, "evening": 5.0, "night": 10.0}
_FLOOR_ENERGY = 10.0 ** (LEVEL_FLOOR_DB / 10.0)


def level_from_energy(energy) -> np.ndarray:
    """``10 lg(energy)`` [dB], floored at LEVEL_FLOOR_DB.

    Parameters
    ----------
    energy : array_like
        Sum of ``10^(L/10)`` weighted by durations [s] (SEL) or a plain sum (levels).
    """
    e = np.asarray(energy, dtype=float)
    return 10.0 * np.log10(np.maximum(e, _FLOOR_ENERGY))


class _RowViews:
    """The rows 1 and 2 of an accumulator's ``rows`` (3, n) by name (views made on access, so
    a copy of the object, e.g. an FMU state, keeps them attached to its own storage)."""

    rows: np.ndarray

    @property
    def t_LA_max(self) -> np.ndarray:
        """Reception time of the maximum [s] (a view of ``rows``)."""
        return self.rows[1]

    @property
    def exposure(self) -> np.ndarray:
        """Sound exposure [s] (int 10^(LA/10) dt_r, or int p^2/p_ref^2 dt_r; a view of
        ``rows``)."""
        return self.rows[2]


class GridMetrics(_RowViews):
    """Running LA,max, time of LA,max and sound exposure per receiver (mutable accumulator).

    Parameters
    ----------
    n : int
        Number of receivers.

    Attributes
    ----------
    rows : ndarray float64, shape (3, n)
        ``LA_max`` [dB], ``t_LA_max`` [s] and ``exposure`` [s] as rows (the properties of
        those names are views of them), for kernels that update all three in place.  The
        storage is receiver-major (the three values of a receiver adjacent in memory), which
        a kernel that updates a scattered subset of the receivers reads in one cache line.
    """

    def __init__(self, n: int):
        self.rows = np.zeros((n, 3), dtype=float).T
        self.rows[0] = LEVEL_FLOOR_DB
        self.steps = 0

    @property
    def LA_max(self) -> np.ndarray:
        """Running LA,max [dB] (a view of ``rows``)."""
        return self.rows[0]

    def update(self, t_emission: float, dt_emission: float, LA, r1, doppler,
               sound_speed: float) -> None:
        """Add one emission step.

        Parameters
        ----------
        t_emission : float
            Emission time [s].
        dt_emission : float
            Emission-time weight of the sample [s], > 0.
        LA, r1, doppler : ndarray (n,)
            A-weighted level [dB], direct distance [m], ``dt_r/dt_e`` [-].
        sound_speed : float
            c [m/s].
        """
        if not (np.isfinite(t_emission) and np.isfinite(dt_emission) and dt_emission > 0.0):
            raise ModelRangeError(f"emission step t = {t_emission} s, dt = {dt_emission} s invalid")
        LA = np.asarray(LA, dtype=float)
        louder = LA > self.LA_max
        self.LA_max[louder] = LA[louder]
        self.t_LA_max[louder] = t_emission + np.asarray(r1, dtype=float)[louder] / sound_speed
        self.rows[2] += 10.0 ** (LA / 10.0) * (dt_emission * np.asarray(doppler, dtype=float))
        self.steps += 1

    @property
    def SEL(self) -> np.ndarray:
        """Sound exposure level [dB re (20 uPa)^2 s]."""
        return level_from_energy(self.exposure / SEL_REFERENCE_DURATION)


class EnergyMetrics(_RowViews):
    """Running LA,max, its time and sound exposure per receiver from A-weighted energies
    (mean-square pressure / p_ref^2), as :class:`GridMetrics` without a level per step: the
    per-source accumulator of a noise run (mutable).

    Parameters
    ----------
    n : int
        Number of receivers.
    rows : ndarray float64, shape (3, n), optional
        Storage of ``energy_max``, ``t_LA_max`` and ``exposure`` (views of its rows; e.g. one
        source's slice ``a[:, k, :]`` of :func:`energy_rows`), initialised here.
    """

    def __init__(self, n: int, rows: np.ndarray | None = None):
        if rows is None:
            rows = np.empty((n, 3), dtype=float).T
        if rows.shape != (3, n) or rows.dtype != np.float64:
            raise ModelRangeError(f"EnergyMetrics: rows must be float64 of shape (3, {n})")
        rows[0] = _FLOOR_ENERGY
        rows[1:] = 0.0
        self.rows = rows

    @classmethod
    def view(cls, rows: np.ndarray) -> "EnergyMetrics":
        """The accumulator on existing ``rows`` (3, n), not initialised."""
        obj = cls.__new__(cls)
        obj.rows = rows
        return obj

    @property
    def energy_max(self) -> np.ndarray:
        """Largest A-weighted energy [-] (a view of ``rows``)."""
        return self.rows[0]

    def update(self, t_emission: float, dt_emission: float, energy, r1, doppler,
               sound_speed: float) -> None:
        """Add one emission step: ``energy`` (n,) [-], ``r1`` [m], ``doppler`` [-] as in
        :meth:`GridMetrics.update`."""
        energy = np.asarray(energy, dtype=float)
        louder = energy > self.energy_max
        self.energy_max[louder] = energy[louder]
        self.t_LA_max[louder] = t_emission + np.asarray(r1, dtype=float)[louder] / sound_speed
        self.rows[2] += energy * (dt_emission * np.asarray(doppler, dtype=float))

    @property
    def LA_max(self) -> np.ndarray:
        """Maximum A-weighted level [dB]."""
        return level_from_energy(self.energy_max)

    @property
    def SEL(self) -> np.ndarray:
        """Sound exposure level [dB re (20 uPa)^2 s]."""
        return level_from_energy(self.exposure / SEL_REFERENCE_DURATION)


def energy_rows(n_sources: int, n: int) -> tuple[np.ndarray, list[EnergyMetrics]]:
    """Per-source accumulators sharing one array: (storage float64 (3, n_sources, n),
    receiver-major in memory, one :class:`EnergyMetrics` per source on ``storage[:, k, :]``)."""
    storage = np.empty((n, n_sources, 3), dtype=float).transpose(2, 1, 0)
    return storage, [EnergyMetrics(n, storage[:, k, :]) for k in range(n_sources)]


def lden(sel, n_day: float, n_evening: float, n_night: float) -> np.ndarray:
    """Day-evening-night level from per-movement SEL and movement counts (END Annex I).

    Parameters
    ----------
    sel : array_like
        SEL of one movement [dB].
    n_day, n_evening, n_night : float
        Movements in the day (12 h), evening (4 h) and night (8 h) periods, >= 0, not all 0.

    Returns
    -------
    ndarray
        ``10 lg[(12 10^(Ld/10) + 4 10^((Le+5)/10) + 8 10^((Ln+10)/10)) / 24]`` [dB].
    """
    counts = {"day": n_day, "evening": n_evening, "night": n_night}
    for name, count in counts.items():
        if not np.isfinite(count) or count < 0.0:
            raise ModelRangeError(f"movement count n_{name} = {count} must be finite and >= 0")
    if sum(counts.values()) <= 0.0:
        raise ModelRangeError("LA,den needs at least one movement (all counts are 0)")
    e_sel = 10.0 ** (np.asarray(sel, dtype=float) / 10.0)
    total = np.zeros_like(e_sel)
    for name, count in counts.items():
        hours = PERIOD_SECONDS[name] / 3600.0
        # hours * 10^((L_p + penalty)/10) with L_p = SEL + 10 lg N - 10 lg T_p
        total = total + hours * e_sel * count / PERIOD_SECONDS[name] * 10.0 ** (
            PERIOD_PENALTY_DB[name] / 10.0)
    return level_from_energy(total / 24.0)


def period_level(sel, count: float, period: str) -> np.ndarray:
    """Equivalent level of one period ``L_p = SEL + 10 lg N - 10 lg(T_p / 1 s)`` [dB].

    Parameters
    ----------
    sel : array_like
        SEL of one movement [dB].
    count : float
        Movements in the period, >= 0.
    period : {"day", "evening", "night"}
    """
    if period not in PERIOD_SECONDS:
        raise ModelRangeError(f"period {period!r} not one of {sorted(PERIOD_SECONDS)}")
    if not np.isfinite(count) or count < 0.0:
        raise ModelRangeError(f"movement count = {count} must be finite and >= 0")
    e = 10.0 ** (np.asarray(sel, dtype=float) / 10.0) * count / PERIOD_SECONDS[period]
    return level_from_energy(e)


def level_at_reception_time(t_reception, levels, t: float) -> float:
    """Level arriving at one observer at time ``t`` from the received samples.

    Parameters
    ----------
    t_reception : ndarray (m,)
        Reception times of the emission samples [s], increasing (subsonic source).
    levels : ndarray (m,)
        Levels of the samples [dB].
    t : float
        Time [s].

    Returns
    -------
    float
        Linear interpolation in dB between the samples that bracket ``t``; before the
        first arrival LEVEL_FLOOR_DB (no sound yet); after the last received sample the
        last level is held (the next one has not arrived yet).
    """
    tr = np.asarray(t_reception, dtype=float)
    if tr.size == 0 or t < tr[0]:
        return LEVEL_FLOOR_DB
    return float(np.interp(t, tr, np.asarray(levels, dtype=float)))


#: Fraction of the END evening period (19-23 h) inside the DNL night (22-07 h): one hour of four.
EVENING_IN_DNL_NIGHT = 0.25
#: DNL night-time penalty [dB] (14 CFR Part 150, A150.205).
DNL_NIGHT_PENALTY_DB = 10.0
DAY_SECONDS = 86400.0


def _counts(n_day: float, n_evening: float, n_night: float) -> None:
    for name, count in (("day", n_day), ("evening", n_evening), ("night", n_night)):
        if not np.isfinite(count) or count < 0.0:
            raise ModelRangeError(f"movement count n_{name} = {count} must be finite and >= 0")


def dnl(sel, n_day: float, n_evening: float, n_night: float) -> np.ndarray:
    """US day-night average sound level from per-movement SEL and END-period movement counts.

    Parameters
    ----------
    sel : array_like
        SEL of one movement [dB].
    n_day, n_evening, n_night : float
        Movements in the END periods day (07-19 h), evening (19-23 h), night (23-07 h), >= 0.

    Returns
    -------
    ndarray
        ``SEL + 10 lg(N_d + 0.75 N_e + 10 (0.25 N_e + N_n)) - 10 lg 86400`` [dB] (module
        docstring: 14 CFR Part 150 A150.205, evening split evenly across 22 h).
    """
    _counts(n_day, n_evening, n_night)
    weight = (n_day + (1.0 - EVENING_IN_DNL_NIGHT) * n_evening
              + 10.0 ** (DNL_NIGHT_PENALTY_DB / 10.0) * (EVENING_IN_DNL_NIGHT * n_evening + n_night))
    return level_from_energy(10.0 ** (np.asarray(sel, dtype=float) / 10.0) * weight / DAY_SECONDS)


def lnight(sel, n_night: float) -> np.ndarray:
    """END night level ``Lnight = SEL + 10 lg N_n - 10 lg 28800`` [dB] (Annex I; the night
    period's L_Aeq, :func:`period_level` with ``period = "night"``)."""
    return period_level(sel, n_night, "night")


def level_sum(levels, axis=0) -> np.ndarray:
    """Energetic sum ``10 lg sum 10^(L/10)`` [dB] of levels along ``axis`` (floored)."""
    return level_from_energy(np.sum(10.0 ** (np.asarray(levels, dtype=float) / 10.0), axis=axis))
