"""Receiver grid and observer points on the ground.

The grid is a rectangular, evenly spaced set of receivers at a common height above
the runway plane, in the earth frame of enoise.flight.equations_of_motion (x along the take-off
direction,
y to the right of it, h up, origin at brake release).  Grid arrays are laid out
``(ny, nx)``: row ``j`` is ``y[j]``, column ``i`` is ``x[i]``; flattened receiver
index ``k = j * nx + i``.

Limits enforced (``ModelRangeError``, never a silent empty or NaN grid):

- every bound, the spacing and the height finite;
- ``grid_spacing > 0``;
- ``x_max > x_min`` and ``y_max > y_min`` (an equal pair is an empty grid, a
  smaller max an inverted grid);
- at most :data:`MAX_RECEIVERS` (250 000) receivers;
- ``0 <= height <= MAX_RECEIVER_HEIGHT``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ModelRangeError

#: Largest grid accepted [-]: 250 000 receivers (500 x 500), about 0.1 s per emission step.
MAX_RECEIVERS = 250_000
#: Largest number of named observers [-] (the FMU has obs1 .. obs8).
MAX_OBSERVERS = 8
#: Highest receiver accepted [m]; ground-noise receivers stand at 1.2 m.
MAX_RECEIVER_HEIGHT = 100.0
#: Tolerance on the last grid line [m / spacing]: x_max is kept when within 1e-9 spacings.
_GRID_TOL = 1e-9


def _check_finite(name: str, value: float) -> float:
    value = float(value)
    if not np.isfinite(value):
        raise ModelRangeError(f"{name} = {value} is not finite")
    return value


def _check_height(name: str, height: float) -> float:
    height = _check_finite(name, height)
    if not (0.0 <= height <= MAX_RECEIVER_HEIGHT):
        raise ModelRangeError(f"{name} = {height} m outside 0..{MAX_RECEIVER_HEIGHT} m")
    return height


@dataclass(frozen=True)
class ReceiverGrid:
    """Evenly spaced rectangular receiver grid.

    Parameters
    ----------
    x_min, x_max : float
        Along-track extent [m], ``x_max > x_min``.
    y_min, y_max : float
        Lateral extent [m], ``y_max > y_min``.
    spacing : float
        Grid spacing [m], > 0; the last line is at or below the max bound.
    height : float
        Receiver height above the runway plane [m], 0..100 (1.2 by default).
    """

    x_min: float
    x_max: float
    y_min: float
    y_max: float
    spacing: float
    height: float = 1.2

    def __post_init__(self):
        for name in ("x_min", "x_max", "y_min", "y_max", "spacing"):
            _check_finite(f"grid {name}", getattr(self, name))
        _check_height("receiver_height", self.height)
        if self.spacing <= 0.0:
            raise ModelRangeError(f"grid_spacing = {self.spacing} m must be > 0")
        for axis in ("x", "y"):
            lo, hi = getattr(self, f"{axis}_min"), getattr(self, f"{axis}_max")
            if hi == lo:
                raise ModelRangeError(
                    f"empty grid: grid_{axis}_max = grid_{axis}_min = {lo} m (need max > min)")
            if hi < lo:
                raise ModelRangeError(
                    f"inverted grid: grid_{axis}_max = {hi} m < grid_{axis}_min = {lo} m")
        n = self.nx * self.ny
        if n > MAX_RECEIVERS:
            raise ModelRangeError(
                f"grid has {self.nx} x {self.ny} = {n} receivers, more than the maximum "
                f"{MAX_RECEIVERS}; increase grid_spacing or shrink the grid")

    @staticmethod
    def _count(lo: float, hi: float, spacing: float) -> int:
        steps = (hi - lo) / spacing
        if steps > 10 * MAX_RECEIVERS:  # guard before int() on absurd sizes
            return 10 * MAX_RECEIVERS
        return int(np.floor(steps + _GRID_TOL)) + 1

    @property
    def nx(self) -> int:
        """Number of grid columns (along x) [-]."""
        return self._count(self.x_min, self.x_max, self.spacing)

    @property
    def ny(self) -> int:
        """Number of grid rows (along y) [-]."""
        return self._count(self.y_min, self.y_max, self.spacing)

    @property
    def shape(self) -> tuple[int, int]:
        """Grid shape ``(ny, nx)``."""
        return (self.ny, self.nx)

    @property
    def count(self) -> int:
        """Number of receivers ``nx * ny``."""
        return self.nx * self.ny

    @property
    def x(self) -> np.ndarray:
        """Column coordinates x [m], shape (nx,)."""
        return self.x_min + self.spacing * np.arange(self.nx, dtype=float)

    @property
    def y(self) -> np.ndarray:
        """Row coordinates y [m], shape (ny,)."""
        return self.y_min + self.spacing * np.arange(self.ny, dtype=float)

    def points(self) -> tuple[np.ndarray, np.ndarray]:
        """Flattened receiver coordinates ``(x, y)`` [m], each shape (nx*ny,), row-major (ny, nx)."""
        xx, yy = np.meshgrid(self.x, self.y)
        return xx.ravel(), yy.ravel()


@dataclass(frozen=True)
class Observers:
    """Named observer points (up to :data:`MAX_OBSERVERS`) at a common height.

    Parameters
    ----------
    x, y : tuple of float
        Observer positions [m] in the earth frame, equal lengths, 0..8 entries.
    height : float
        Microphone height above the runway plane [m], 0..100.
    """

    x: tuple[float, ...] = ()
    y: tuple[float, ...] = ()
    height: float = 1.2

    def __post_init__(self):
        object.__setattr__(self, "x", tuple(float(v) for v in np.atleast_1d(self.x)))
        object.__setattr__(self, "y", tuple(float(v) for v in np.atleast_1d(self.y)))
        if len(self.x) != len(self.y):
            raise ModelRangeError(
                f"observers: {len(self.x)} x values but {len(self.y)} y values")
        if len(self.x) > MAX_OBSERVERS:
            raise ModelRangeError(
                f"{len(self.x)} observers, more than the maximum {MAX_OBSERVERS}")
        for k, (xo, yo) in enumerate(zip(self.x, self.y), start=1):
            _check_finite(f"obs{k}_x", xo)
            _check_finite(f"obs{k}_y", yo)
        _check_height("observer height", self.height)

    @property
    def count(self) -> int:
        """Number of observers."""
        return len(self.x)

    def points(self) -> tuple[np.ndarray, np.ndarray]:
        """Observer coordinates ``(x, y)`` [m], each shape (n,)."""
        return np.array(self.x, dtype=float), np.array(self.y, dtype=float)
