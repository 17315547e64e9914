"""Adaptive receiver sampling: which grid receivers an emission step evaluates.

A receiver far from the aircraft sees its emission angle, distance and source level change
slowly; evaluating it in every emission step repeats nearly the same number.  The bound
(:mod:`enoise.noise.compiled`, section "adaptive receiver sampling"): between two evaluations
of a receiver its emission angle changes by at most ``angle_step`` [rad], its direct distance
by at most a factor ``exp(angle_step)``, the body axes turn by at most ``angle_step`` and the
source's A-weighted level at 1 m by at most ``level_step`` [dB] at any emission angle, summed
as a sweep that must stay <= 1.  The steps in between are filled by linear interpolation in
emission time of the receiver's Doppler-weighted energies (total and per source), so a level
that changes linearly in energy is integrated exactly, like the rectangle rule of every-step
sampling; LA,max is the largest evaluated sample.

:class:`ReceiverSchedule` holds the per-receiver state (last evaluated step, its energies, the
sweep) and the running sums over the steps that the interpolation weights need;
:class:`StepSweep` the increments of the sweep per step.
"""

from __future__ import annotations

import numpy as np

from .kernel import P_REF


def axes_turn(previous, current) -> float:
    """Largest angle [rad] between corresponding unit axes of two body frames.

    Parameters
    ----------
    previous, current : sequence of ndarray (3,)
        The same unit axes (e.g. body x and z) at the previous and the present step.
    """
    angle = 0.0
    for a, b in zip(previous, current):
        c = float(np.clip(np.dot(a, b), -1.0, 1.0))
        angle = max(angle, float(np.arccos(c)))
    return angle


def source_level_at_1m(power: np.ndarray, weighting_db: np.ndarray) -> np.ndarray:
    """A-weighted level at 1 m of the summed source terms per emission-angle node [dB].

    Parameters
    ----------
    power : ndarray (n_terms, n_theta, n_bands)
        Band mean-square pressure at 1 m of every term [Pa^2] (azimuth nodes summed as
        terms: a bound of the change, not a level at an azimuth).
    weighting_db : ndarray (n_bands,)
        A-weighting [dB] (IEC 61672-1).
    """
    w = 10.0 ** (np.asarray(weighting_db, dtype=float) / 10.0)
    total = np.einsum("tab,b->a", np.asarray(power, dtype=float), w) / P_REF**2
    return 10.0 * np.log10(np.maximum(total, 1e-30))


class StepSweep:
    """The sweep increments of successive steps (the body axes and the source level of the
    previous step kept).

    Parameters
    ----------
    angle_step : float
        Largest emission-angle change between evaluations [rad].
    level_step : float
        Largest source-level change between evaluations [dB].
    """

    def __init__(self, angle_step: float, level_step: float):
        self.angle_step = float(angle_step)
        self.level_step = float(level_step)
        self._axes = None
        self._level = None

    def step(self, speed: float, dt: float, axes, power: np.ndarray,
             weighting_db: np.ndarray) -> tuple[float, float]:
        """(sweep_distance [m], sweep_common [-]) of this step (compiled.adaptive_step):
        ``V dt / angle_step`` and ``beta / angle_step + dL / level_step``, with ``beta`` the
        turn of the body axes and ``dL`` the largest change of the source level at 1 m over
        the emission angles since the previous step."""
        level = source_level_at_1m(power, weighting_db)
        beta = axes_turn(self._axes, axes) if self._axes is not None else 0.0
        d_level = (float(np.max(np.abs(level - self._level)))
                   if self._level is not None and self._level.shape == level.shape else 0.0)
        self._axes = tuple(np.array(a, dtype=float) for a in axes)
        self._level = level
        return (speed * dt / self.angle_step,
                beta / self.angle_step + d_level / self.level_step)


class ReceiverSchedule:
    """Per-receiver sampling state of a set of receivers (mutable).

    Parameters
    ----------
    n : int
        Receivers.
    n_sources : int
        Sources whose energies are interpolated beside the total.
    """

    def __init__(self, n: int, n_sources: int):
        self.last_step = np.full(n, -1, dtype=np.int64)
        self.last_g = np.zeros((1 + n_sources, n))
        self.sweep = np.zeros(n)
        self._capacity = 1024
        self.step_time = np.zeros(self._capacity)
        self.prefix_dt = np.zeros(self._capacity)
        self.prefix_tdt = np.zeros(self._capacity)
        self.steps = 0

    def add_step(self, t: float, dt: float) -> int:
        """Record emission step (t, dt) [s]; returns its index."""
        b = self.steps
        if b == self._capacity:
            self._capacity *= 2
            for name in ("step_time", "prefix_dt", "prefix_tdt"):
                old = getattr(self, name)
                new = np.zeros(self._capacity)
                new[:b] = old[:b]
                setattr(self, name, new)
        self.step_time[b] = t
        self.prefix_dt[b] = (self.prefix_dt[b - 1] if b else 0.0) + dt
        self.prefix_tdt[b] = (self.prefix_tdt[b - 1] if b else 0.0) + t * dt
        self.steps = b + 1
        return b

    def pending(self) -> bool:
        """Some receiver has steps not yet accounted for (not evaluated in the last step)."""
        return self.steps > 0 and bool(np.any(self.last_step != self.steps - 1))
