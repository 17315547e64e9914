"""When a noise footprint is complete: a proven bound on the sound still to come.

A run that follows an aircraft until it has left the receiver grid must stop once nothing it
could still emit changes the footprint.  In the final, steady segment of a procedure (the
level flight after the take-off's re-trim, or straight level flight) the aircraft flies a
straight line at constant height, speed, attitude and source state.  Once every receiver
lies behind it, along its horizontal velocity, the sound still to come is bounded as follows.

Distance.  The horizontal distance to a receiver grows at least as
``d(t) >= sqrt(d0^2 + V^2 t^2)`` (V the horizontal ground speed: the component of the
receiver-to-source vector along the velocity is non-negative once the receiver is behind).

Emission angle.  The unit vector from the source to the receiver moves along a great-circle
arc from its present direction to ``-v/|v|``, shorter than 90 degrees for a receding source;
along such an arc ``cos(theta) = a . u`` (a the inlet axis) has at most one extremum, so every
future emission angle lies in ``[min(theta_now, theta_inf), pi]`` with ``theta_inf`` the
angle between the inlet axis and ``-v``.

Level.  With ``S_b(theta)`` the band mean-square pressure at 1 m of the source table
(:func:`enoise.noise.kernel.tabulate_spectrum`; the largest over the segment's recent steps,
the caller's window: the steady segment is assumed never louder than it has recently been)
and ``P_b(d)`` the kernel's tabulated propagation (spherical spreading, absorption, ground
effect and A-weighting; :func:`enoise.noise.kernel.tabulate_propagation`) for the segment's
source height,

    p2_future <= sum_b S_b_ub(theta_lo) P_b_ub(d0) ,
    S_b_ub(theta) = max_{theta' >= theta} S_b(theta') ,   P_b_ub(d) = max_{d' >= d} P_b(d') ,

both taken at the table node at or below the argument (the tables are piecewise linear in dB
between nodes, so the node maxima bound them).

Exposure.  The exposure still to come (the SEL integrand; the reception-time compression
factor is at most 1 + V/c for a receding source) is bounded by

    E_tail <= (1 + V/c) sum_b S_b_ub(theta_lo) T_b(d0) ,
    T_b(d0) = int_0^inf P_b_ub(sqrt(d0^2 + V^2 t^2)) dt ,

an upper Riemann sum on the distance nodes (P_b_ub is non-increasing in d), plus a closing
term beyond the last node ``d_N``: there ``P_b(d) <= 4 W_b 10^(-alpha_b r_N / 10) / r^2``
(spherical spreading, at least the absorption of the last node's direct path r_N,
A-weighting W_b, a ground factor of at most 4, the coherent doubling of the pressure) and
``int_{t_N}^inf dt / (d0^2 + V^2 t^2) = (pi/2 - atan(V t_N / d0)) / (d0 V)``.

The footprint is complete when, for every receiver, neither its LA,max nor its SEL can still
change by more than the tolerance above the lowest level of interest:

    LA_ub < max(LA_max, L_low)   and   10 lg(E + E_tail) < max(SEL + dSEL, L_low) .

These are bounds, not estimates: the stop they give is conservative (later than an exact
criterion), never early, under the stated assumptions (a straight, steady final segment;
straight rays in still air, as in the kernel).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .kernel import PropagationTable, SpectrumTable

#: Default lowest level of interest [dB(A)]: the lowest contour level of the run summary
#: (LA,max and SEL contours from 65 dB(A)).
LOWEST_LEVEL_OF_INTEREST = 65.0
#: Default tolerance on SEL [dB] for receivers above the lowest level of interest.
SEL_TOLERANCE = 0.1


@dataclass(frozen=True)
class TailBound:
    """Upper bounds of the sound still to come (module docstring).

    ``source`` (n_theta, n_bands): S_b_ub on the angle nodes theta0 + i dtheta [Pa^2/p_ref^2
    at 1 m]; ``propagation`` (n_nodes, n_bands): P_b_ub and ``time`` (n_nodes, n_bands):
    (1 + V/c) T_b [s] on the distance nodes d_i = scale sinh(i du).
    """

    theta0: float
    dtheta: float
    scale: float
    du: float
    source: np.ndarray
    propagation: np.ndarray
    time: np.ndarray

    def at(self, theta_lo: np.ndarray, d: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(LA_ub [dB], E_tail [p_ref^2 s]) for receivers whose future emission angles are
        >= theta_lo [rad] and whose horizontal distance is d [m] now."""
        it = np.floor((np.asarray(theta_lo, dtype=float) - self.theta0) / self.dtheta)
        it = np.clip(it, 0, self.source.shape[0] - 1).astype(np.intp)
        iu = np.floor(np.arcsinh(np.asarray(d, dtype=float) / self.scale) / self.du)
        iu = np.clip(iu, 0, self.propagation.shape[0] - 1).astype(np.intp)
        if it.size * 16 > self.source.shape[0] * self.propagation.shape[0]:
            # many receivers (a whole grid): the sums over bands of every (angle node,
            # distance node) pair once, then looked up (the same sums)
            p2 = (self.source @ self.propagation.T)[it, iu]
            tail = (self.source @ self.time.T)[it, iu]
        else:
            s = self.source[it]
            p2 = np.einsum("kb,kb->k", s, self.propagation[iu])
            tail = np.einsum("kb,kb->k", s, self.time[iu])
        return 10.0 * np.log10(np.maximum(p2, 1e-30)), tail


def source_bound(levels_db: np.ndarray) -> np.ndarray:
    """S_b_ub on the angle nodes from tabulated source levels (n_theta, n_bands) [dB]:
    the reverse cumulative maximum over angle, as mean-square ratio to p_ref^2."""
    rev = np.maximum.accumulate(np.asarray(levels_db, dtype=float)[::-1], axis=0)[::-1]
    return 10.0 ** (rev / 10.0)


def tail_bound(source_levels_db: np.ndarray, spectrum: SpectrumTable, table: PropagationTable,
               ground_speed: float, sound_speed: float, alpha: np.ndarray,
               weighting: np.ndarray, heights: tuple[float, float]) -> TailBound:
    """The bounds of the module docstring for one source and propagation table.

    Parameters
    ----------
    source_levels_db : (n_theta, n_bands)
        Band levels of the source at 1 m on the angle nodes of ``spectrum`` [dB re 20 uPa]
        (the largest over the caller's window of steps).
    spectrum : SpectrumTable
        The node law of the angle table (theta0, dtheta).
    table : PropagationTable
        The kernel's propagation table for the segment's source height.
    ground_speed : float
        Horizontal ground speed V [m/s] (> 0).
    sound_speed : float
        c [m/s].
    alpha, weighting : (n_bands,)
        Absorption [dB/m] and A-weighting [dB] of the bands (the table's).
    heights : (float, float)
        Source and receiver heights [m] of the table.
    """
    n = table.level.shape[0]
    d = table.scale * np.sinh(table.du * np.arange(n))
    level = np.asarray(table.level, dtype=float)
    prop_ub = 10.0 ** (np.maximum.accumulate(level[::-1], axis=0)[::-1] / 10.0)   # (n, b)
    V = float(ground_speed)
    # T_b(d_i) = sum_{j >= i} P_ub[j] (t_{j+1}(d_i) - t_j(d_i)), t_j = sqrt(d_j^2 - d_i^2) / V
    t = np.sqrt(np.maximum(d[None, :] ** 2 - d[:, None] ** 2, 0.0)) / V     # (i, j)
    dt = np.diff(t, axis=1)                                                  # (i, n - 1)
    time = dt @ prop_ub[:-1]                                                 # (i, b)
    # closing term beyond the last node (module docstring)
    r_last = float(np.hypot(d[-1], heights[0] - heights[1]))
    far = 4.0 * 10.0 ** ((np.asarray(weighting, dtype=float)
                          - np.asarray(alpha, dtype=float) * r_last) / 10.0)  # (b,)
    d0 = np.maximum(d, 1.0)
    t_far = np.sqrt(np.maximum(d[-1] ** 2 - d ** 2, 0.0)) / V
    time += ((np.pi / 2.0 - np.arctan(V * t_far / d0)) / (d0 * V))[:, None] * far[None, :]
    time *= 1.0 + V / float(sound_speed)
    return TailBound(theta0=float(spectrum.theta0), dtheta=float(spectrum.dtheta),
                     scale=float(table.scale), du=float(table.du),
                     source=source_bound(source_levels_db), propagation=prop_ub, time=time)


def receding(corner_x: np.ndarray, corner_y: np.ndarray, source_x: float, source_y: float,
             vx: float, vy: float) -> bool:
    """True when every point of the convex hull of the corners lies behind the source:
    (corner - source) . v <= 0 in the horizontal plane (then the horizontal distance to every
    point inside grows as long as the source flies straight on)."""
    if vx == 0.0 and vy == 0.0:
        return False
    along = (np.asarray(corner_x) - source_x) * vx + (np.asarray(corner_y) - source_y) * vy
    return bool(np.all(along <= 0.0))


def future_angle_bound(receiver_x, receiver_y, receiver_height: float, source_position,
                       inlet_axis, velocity) -> np.ndarray:
    """Lower bound [rad] of every future emission angle of receivers behind a straight,
    receding source: min(theta_now, theta_inf) (module docstring)."""
    sx, sy, sh = (float(v) for v in source_position)
    a = np.asarray(inlet_axis, dtype=float)
    v = np.asarray(velocity, dtype=float)
    dx = np.asarray(receiver_x, dtype=float) - sx
    dy = np.asarray(receiver_y, dtype=float) - sy
    dh = float(receiver_height) - sh
    r = np.sqrt(dx * dx + dy * dy + dh * dh)
    cos_now = (a[0] * dx + a[1] * dy + a[2] * dh) / np.maximum(r, 1e-9)
    cos_inf = -float(a @ v) / max(float(np.linalg.norm(v)), 1e-12)
    return np.arccos(np.clip(np.maximum(cos_now, cos_inf), -1.0, 1.0))


def incompleteness(la_ub: np.ndarray, tail: np.ndarray, LA_max: np.ndarray,
                   exposure: np.ndarray, lowest_level: float = LOWEST_LEVEL_OF_INTEREST,
                   sel_tolerance: float = SEL_TOLERANCE) -> np.ndarray:
    """Per receiver, how far the completion test of the module docstring is from passing
    [dB]: the larger of ``la_ub - max(LA_max, lowest_level)`` and ``SEL_with_tail -
    max(SEL + sel_tolerance, lowest_level)``; the receiver's footprint is complete where this
    is < 0."""
    level = la_ub - np.maximum(LA_max, lowest_level)
    total = 10.0 * np.log10(np.maximum(exposure + tail, 1e-30))
    sel = 10.0 * np.log10(np.maximum(exposure, 1e-30))
    return np.maximum(level, total - np.maximum(sel + sel_tolerance, lowest_level))


def footprint_complete(la_ub: np.ndarray, tail: np.ndarray, LA_max: np.ndarray,
                       exposure: np.ndarray, lowest_level: float = LOWEST_LEVEL_OF_INTEREST,
                       sel_tolerance: float = SEL_TOLERANCE) -> bool:
    """The completion test of the module docstring for receivers with bounds ``la_ub`` [dB]
    and ``tail`` [p_ref^2 s] and running ``LA_max`` [dB] and ``exposure`` [p_ref^2 s]."""
    return not bool(np.any(incompleteness(la_ub, tail, LA_max, exposure, lowest_level,
                                          sel_tolerance) >= 0.0))


__all__ = ["TailBound", "tail_bound", "source_bound", "receding", "future_angle_bound",
           "footprint_complete", "incompleteness", "LOWEST_LEVEL_OF_INTEREST", "SEL_TOLERANCE"]
