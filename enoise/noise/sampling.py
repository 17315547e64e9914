"""Adaptive receiver sampling: which grid receivers an emission step evaluates.

A receiver far from the aircraft sees its emission angle, distance and source level change
slowly; evaluating it in every emission step repeats nearly the same number.  The bound
(:mod:`enoise.noise.compiled`, section "adaptive receiver sampling"): between two evaluations
of a receiver its emission angle changes by at most its angle step [rad], its direct distance
by at most a factor exp(angle step), the body axes turn by at most the angle step and the
source's A-weighted level at 1 m by at most ``level_step`` [dB] at the emission angles the
receiver sees (the largest change within a window of angle nodes around its own), summed as
a sweep that must stay <= 1.  The angle step is the smaller of ``sampling_angle`` and the
step over which the directivity around the receiver's emission angle, interpolated
linearly, errs by at most ``sampling_error`` [dB] (:func:`angle_steps`; the directivity
without the parts whose band levels jump with angle, :meth:`StepSweep.step`).  The steps in
between are filled by linear interpolation in emission time of the receiver's
Doppler-weighted energies (total and per source), so a level
that changes linearly in energy is integrated exactly, like the rectangle rule of every-step
sampling; LA,max is the largest evaluated sample.

:class:`ReceiverSchedule` holds the per-receiver state (last evaluated step, its energies, the
sweep) and the running sums over the steps that the interpolation weights need;
:class:`StepSweep` the increments of the sweep per step.
"""

from __future__ import annotations

import math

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


def angle_steps(level_db: np.ndarray, dtheta: float, largest: float, error_db: float,
                smallest: float = np.radians(0.1)) -> np.ndarray:
    """Largest emission-angle step [rad] at each node of a directivity L(theta) [dB] for which
    linear interpolation between two samples errs by at most ``error_db``.

    For a level with curvature L'' the error of linear interpolation over an interval h is
    at most |L''| h^2 / 8 (the remainder of linear interpolation, e.g. Burden & Faires,
    Numerical Analysis, theorem 3.3 with n = 1), so h = sqrt(8 error_db / |L''|), with
    |L''| the largest second difference of L within ``largest`` of the node (the angle can
    move that far before the next evaluation), clipped to [smallest, largest].

    Parameters
    ----------
    level_db : ndarray (n_theta,)
        Source level at the uniform angle nodes [dB].
    dtheta : float
        Node spacing [rad].
    largest, smallest : float
        Bounds of the step [rad].
    error_db : float
        Interpolation error budget [dB].
    """
    level = np.asarray(level_db, dtype=float)
    curvature = np.zeros_like(level)
    if level.size >= 3:
        curvature[1:-1] = np.abs(level[2:] - 2.0 * level[1:-1] + level[:-2]) / dtheta**2
        curvature[0], curvature[-1] = curvature[1], curvature[-2]
    half = int(np.ceil(largest / dtheta))
    padded = np.pad(curvature, half, mode="edge")
    window = np.lib.stride_tricks.sliding_window_view(padded, 2 * half + 1).max(axis=1)
    with np.errstate(divide="ignore"):
        step = np.sqrt(8.0 * error_db / window)
    return np.clip(step, smallest, largest)


class StepSweep:
    """The sweep data of successive steps (the body axes and the source level of the previous
    step kept).

    Parameters
    ----------
    angle_step : float
        Largest emission-angle change between evaluations [rad].
    level_step : float
        Largest source-level change between evaluations [dB].
    error_db : float
        Budget of the directivity's interpolation error between evaluations [dB]
        (:func:`angle_steps`).
    """

    def __init__(self, angle_step: float, level_step: float, error_db: float):
        self.angle_step = float(angle_step)
        self.level_step = float(level_step)
        self.error_db = float(error_db)
        self._axes = None
        self._level = None
        self._power = None
        self._inverse = None

    def step(self, speed: float, dt: float, axes, power: np.ndarray, dtheta: float,
             weighting_db: np.ndarray, smooth_power: np.ndarray | None = None
             ) -> tuple[float, float, float, np.ndarray, np.ndarray]:
        """(V dt [m], beta [rad], dL / level_step [-], 1/angle step at the emission-angle
        nodes [1/rad], dL(theta) / level_step at the nodes [-]) of this step
        (compiled.adaptive_step): ``beta`` the turn of the body axes, ``dL`` the largest
        change of the source level at 1 m over the emission angles since the previous step
        and dL(theta) the largest within :meth:`node_window` nodes of each node.

        dL(theta) bounds the level change a receiver sees whose emission angle at its last
        evaluation was at that node: between evaluations its emission angle moves by at most
        its angle step (<= ``angle_step``), and the level at an angle between two nodes is
        interpolated between theirs (a convex combination of the nodes' changes).  A change
        confined to a few angles (a fan tone crossing a band edge near the inlet axis as the
        shaft speed changes) then re-evaluates only the receivers that see those angles.

        The angle steps follow the curvature of the level of ``smooth_power`` (default
        ``power``): the terms without their parts whose band levels jump with emission angle
        (:attr:`enoise.noise.kernel.SourceTerms.smooth_power`).  A jump is no curvature: its
        second difference, the jump over the node spacing squared, would set steps of a few
        tenths of a degree around every band-edge crossing of a tone, while the error of
        interpolating across a jump is a share of the jump whatever the step (a shorter step
        shortens the interval it spans, not the error).  ``dL`` is taken from ``power``, every
        part included.  Measured on the take-off's complete footprint, 200 m grid, against
        every-step sampling at half the emission step (the accuracy guard of
        tests/physics/noise/test_adaptive_sampling.py): with the fan's rotor-stator tones
        left out of the curvature, 19 % fewer evaluations (2.93 M against 3.63 M), the
        largest differences unchanged (LA,max 0.144 dB, SEL 0.043 dB; 99th percentiles 0.046
        and 0.022 dB against 0.046 and 0.021 dB; contour areas within 0.15 % and 0.06 %)."""
        if self._power is not power:   # a new source table
            level = source_level_at_1m(power, weighting_db)
            shape = level if smooth_power is None else source_level_at_1m(smooth_power,
                                                                         weighting_db)
            self._inverse = 1.0 / angle_steps(shape, dtheta, self.angle_step, self.error_db)
        else:
            level = self._level
        beta = axes_turn(self._axes, axes) if self._axes is not None else 0.0
        if self._level is not None and self._level.shape == level.shape:
            change = np.abs(level - self._level)
        else:
            change = np.zeros(level.shape)
        window = self.node_window(dtheta)
        padded = np.pad(change, window, mode="edge")
        node_change = np.lib.stride_tricks.sliding_window_view(padded, 2 * window + 1).max(axis=1)
        self._axes = tuple(np.array(a, dtype=float) for a in axes)
        self._level, self._power = level, power
        node_sweep = node_change / self.level_step
        # the largest over the nodes: the tiles' bound of every receiver's (compiled.py)
        return speed * dt, beta, float(node_sweep.max()), self._inverse, node_sweep

    def node_window(self, dtheta: float) -> int:
        """Nodes each side of a node over which dL(theta) takes the largest change
        (:meth:`step`): the largest angle step, one node for the interpolation between two
        nodes and one for rounding a receiver's angle to its nearest node and for the
        prediction's one step of slack."""
        return int(math.ceil(self.angle_step / dtheta - 1e-9)) + 2


class ReceiverSchedule:
    """Per-receiver sampling state of a set of receivers and the running sums over the steps
    (mutable; :func:`enoise.noise.compiled.adaptive_step`).

    Parameters
    ----------
    n : int
        Receivers.
    n_sources : int
        Sources whose energies are interpolated beside the total.
    n_theta : int
        Emission-angle nodes of the tables (the nodes of the source-level changes).
    """

    _RUNNING = ("step_time", "prefix_dt", "prefix_tdt", "path", "turn", "level")

    def __init__(self, n: int, n_sources: int, n_theta: int):
        from .compiled import TILE

        self.last_step = np.full(n, -1, dtype=np.int64)
        self.last_g = np.zeros((n, 1 + n_sources)).T   # receiver-major, as the accumulators
        self.r_eval = np.zeros(n)
        self.inverse_step = np.zeros(n)
        self.level_node = np.zeros(n, dtype=np.int64)
        n_tiles = (n + TILE - 1) // TILE
        self.tile_s = np.zeros(n_tiles)
        self.tile_r = np.zeros(n_tiles)
        self.tile_inverse = np.zeros(n_tiles)
        self.tile_step = np.full(n_tiles, -1, dtype=np.int64)
        self._capacity = 1024
        for name in self._RUNNING:
            setattr(self, name, np.zeros(self._capacity))
        self.level_nodes = np.zeros((self._capacity, n_theta))
        self.steps = 0

    def add_step(self, t: float, dt: float, v_dt: float, beta: float, level_sweep: float,
                 node_sweep: np.ndarray) -> int:
        """Record emission step (t, dt) [s] with its path V dt [m], body-axes turn [rad],
        largest source-level change / level_step [-] and the changes at the emission-angle
        nodes (StepSweep.step); returns its index."""
        b = self.steps
        if b == self._capacity:
            self._capacity *= 2
            for name in self._RUNNING + ("level_nodes",):
                old = getattr(self, name)
                new = np.zeros((self._capacity,) + old.shape[1:])
                new[:b] = old[:b]
                setattr(self, name, new)
        for name, value in (("step_time", None), ("prefix_dt", dt), ("prefix_tdt", t * dt),
                            ("path", v_dt), ("turn", beta), ("level", level_sweep),
                            ("level_nodes", node_sweep)):
            a = getattr(self, name)
            a[b] = t if value is None else (a[b - 1] if b else 0.0) + value
        self.steps = b + 1
        return b

    def pending(self) -> bool:
        """Some receiver has steps not yet accounted for (not evaluated in the last step)."""
        return self.steps > 0 and bool(np.any(self.last_step != self.steps - 1))
