"""Shared pieces of the noise-source methods: argument checks and their tables.

The tables (enoise/data/<source>/*.csv: '#' lines naming the report and table, one header row
of column names, then numbers) are read by :func:`enoise.data.read_table`, re-exported here.
"""

from __future__ import annotations

import math

import numpy as np

from ..data import read_table  # noqa: F401  (the package's one table reader, re-exported)
from ..errors import ModelRangeError


def check_spectrum_arguments(source: str, f, theta) -> tuple[np.ndarray, np.ndarray]:
    """f and theta as 1-D float arrays, checked: f finite > 0 [Hz], theta in [0, pi] [rad].

    Raises :class:`enoise.errors.ModelRangeError` naming ``source`` and the limit.
    """
    f = np.atleast_1d(np.asarray(f, dtype=float))
    theta = np.atleast_1d(np.asarray(theta, dtype=float))
    if f.ndim != 1 or theta.ndim != 1 or f.size == 0 or theta.size == 0:
        raise ModelRangeError(f"{source}: f and theta must be non-empty 1-D arrays")
    if not (np.all(np.isfinite(f)) and np.all(f > 0.0)):
        raise ModelRangeError(f"{source}: band frequencies must be finite and > 0 Hz")
    if not np.all(np.isfinite(theta)):
        raise ModelRangeError(f"{source}: emission angle theta is not finite")
    tol = 1e-9
    if theta.min() < -tol or theta.max() > np.pi + tol:
        raise ModelRangeError(f"{source}: emission angle theta in [{theta.min():.6f}, "
                              f"{theta.max():.6f}] rad outside [0, pi] (from the inlet axis)")
    return f, np.clip(theta, 0.0, np.pi)


def finite_number(source: str, name: str, value, lower=None, upper=None,
                  lower_inclusive=True) -> float:
    """``value`` as a finite float within [lower, upper]; else ModelRangeError naming it."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ModelRangeError(f"{source}: {name} = {value!r} is not a number") from None
    if not math.isfinite(v):
        raise ModelRangeError(f"{source}: {name} = {v} is not finite")
    if lower is not None and (v < lower or (v == lower and not lower_inclusive)):
        rel = ">=" if lower_inclusive else ">"
        raise ModelRangeError(f"{source}: {name} = {v:g} must be {rel} {lower:g}")
    if upper is not None and v > upper:
        raise ModelRangeError(f"{source}: {name} = {v:g} must be <= {upper:g}")
    return v
