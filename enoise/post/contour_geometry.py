"""Noise-contour geometry of a gridded level field: polygons, area, length, width, grid-edge cut.

A noise contour of level L is the region where a level field on the receiver grid (``SEL`` or
``LA_max`` of the JetNoise result, shape (ny, nx), row j = y[j], column i = x[i]) is at or above
L.  Its polygons are contourpy's filled contours between L and +inf (linear interpolation of
the crossing point along each cell edge, the marching-squares construction; contourpy
documentation, "Filled contours"), assembled into a shapely ``MultiPolygon`` with holes where
the field dips below L inside the region.  Airport noise limits are written as contour areas
(ECAC Doc 29, 4th ed. 2016, vol. 1, section 4); a contour's length (x extent, along the runway)
and width (y extent) describe its shape.

A contour that reaches the grid's outer edge (a grid node on the boundary at or above L) is
cut by the grid: its area, length and width are then lower bounds only (``cut_by_grid_edge``).

SI units: coordinates in m, areas in m^2 (the tables give km and km^2 where they say so).
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import asdict, dataclass

import numpy as np

from ..errors import ModelRangeError

__all__ = [
    "TABLE_LEVELS",
    "ContourGeometry",
    "check_grid",
    "contour_polygons",
    "contour_geometry",
    "contour_table",
    "cut_by_grid_edge",
    "data_levels",
]

#: Contour levels of the result tables [dB(A)]: 65 to 100 in 5 dB steps.
TABLE_LEVELS = tuple(float(v) for v in np.arange(65.0, 100.0 + 0.5, 5.0))


def _spacing(v: np.ndarray, name: str) -> float:
    if v.ndim != 1 or v.size < 2:
        raise ModelRangeError(f"{name} must be a 1-D array of at least 2 grid lines, got shape {v.shape}")
    d = np.diff(v)
    step = float(d.mean())
    if not step > 0.0 or not np.allclose(d, step, rtol=1e-9, atol=1e-9 * abs(step)):
        raise ModelRangeError(f"{name} must be increasing with a uniform spacing")
    return step


def check_grid(x, y, level_grid) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(x, y, grid) as float arrays after checking them: x (nx,), y (ny,) increasing and
    uniform [m], grid (ny, nx) finite [dB]; :class:`~enoise.errors.ModelRangeError` otherwise."""
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    g = np.asarray(level_grid, dtype=float)
    _spacing(x, "x")
    _spacing(y, "y")
    if g.shape != (y.size, x.size):
        raise ModelRangeError(f"level grid has shape {g.shape}, expected (ny, nx) = ({y.size}, {x.size})")
    if not np.all(np.isfinite(g)):
        raise ModelRangeError("level grid has non-finite values")
    return x, y, g


def cut_by_grid_edge(level_grid, level: float) -> bool:
    """True when the region ``level_grid >= level`` reaches the grid's outer edge (a boundary
    node at or above the level): the contour is then cut by the grid."""
    g = np.asarray(level_grid, dtype=float)
    edge = np.concatenate([g[0], g[-1], g[:, 0], g[:, -1]])
    return bool(np.any(edge >= level))


def contour_polygons(x, y, level_grid, level: float):
    """The region ``level_grid >= level`` as a shapely ``MultiPolygon`` (grid frame, m).

    Parameters
    ----------
    x : (nx,) uniform grid lines [m];  y : (ny,) uniform grid lines [m]
    level_grid : (ny, nx) level field [dB], finite
    level : contour level [dB]

    Returns
    -------
    shapely.MultiPolygon
        One polygon per connected part, each with its holes; empty when no node reaches the
        level.  Filled contours of contourpy (``fill_type="OuterOffset"``: one outer ring and
        its holes per polygon), so the rings are closed and do not cross.
    """
    import contourpy
    import shapely

    x, y, g = check_grid(x, y, level_grid)
    if not np.any(g >= level):
        return shapely.MultiPolygon()
    gen = contourpy.contour_generator(x, y, g, name="serial", fill_type="OuterOffset")
    points, offsets = gen.filled(float(level), np.inf)
    polygons = []
    for pts, offs in zip(points, offsets):
        rings = [pts[offs[k]:offs[k + 1]] for k in range(len(offs) - 1)]
        poly = shapely.Polygon(rings[0], rings[1:])
        if not poly.is_valid:
            poly = shapely.make_valid(poly)
        if poly.geom_type == "Polygon":
            polygons.append(poly)
        else:
            polygons.extend(p for p in getattr(poly, "geoms", []) if p.geom_type == "Polygon")
    polygons = [p for p in polygons if p.area > 0.0]
    return shapely.MultiPolygon(polygons)


@dataclass(frozen=True)
class ContourGeometry:
    """Geometry of one contour: ``metric`` (e.g. "SEL"), ``level`` [dB(A)], ``area_km2``,
    ``length_km`` (x extent), ``width_km`` (y extent), the bounding box ``x_min_km``..``y_max_km``
    (NaN when the contour is empty), ``n_parts`` (separate polygons), ``n_holes`` and
    ``cut_by_grid_edge`` (the region reaches the grid's edge: the figures are lower bounds)."""

    metric: str
    level: float
    area_km2: float
    length_km: float
    width_km: float
    x_min_km: float
    x_max_km: float
    y_min_km: float
    y_max_km: float
    n_parts: int
    n_holes: int
    cut_by_grid_edge: bool

    def as_dict(self) -> dict:
        return asdict(self)


def contour_geometry(x, y, level_grid, level: float, metric: str = "",
                     polygons=None) -> ContourGeometry:
    """:class:`ContourGeometry` of the region ``level_grid >= level`` (see
    :func:`contour_polygons`, or its result ``polygons`` when already at hand); an empty
    region has zero area, length and width."""
    mp = contour_polygons(x, y, level_grid, level) if polygons is None else polygons
    cut = cut_by_grid_edge(level_grid, level)
    if mp.is_empty:
        nan = float("nan")
        return ContourGeometry(metric, float(level), 0.0, 0.0, 0.0, nan, nan, nan, nan, 0, 0, cut)
    x0, y0, x1, y1 = mp.bounds
    holes = sum(len(p.interiors) for p in mp.geoms)
    return ContourGeometry(metric, float(level), mp.area / 1e6, (x1 - x0) / 1e3, (y1 - y0) / 1e3,
                           x0 / 1e3, x1 / 1e3, y0 / 1e3, y1 / 1e3, len(mp.geoms), holes, cut)


def contour_table(x, y, level_grid, levels: Iterable[float] = TABLE_LEVELS, metric: str = "") -> list[ContourGeometry]:
    """:func:`contour_geometry` at each level (default 65..100 dB(A) in 5 dB steps)."""
    return [contour_geometry(x, y, level_grid, L, metric) for L in levels]


def data_levels(level_grid, step: float = 5.0, span: float = 40.0, floor: float = 0.0,
                lowest_wanted: float = TABLE_LEVELS[0]) -> np.ndarray:
    """Contour levels for a map, from the data: multiples of ``step`` [dB] from the highest
    multiple at or below the field's maximum down to ``lowest_wanted`` (the table's lowest
    level) or ``span`` dB below the top, whichever is lower, and not below the field's lowest
    value above ``floor`` (cells at the noise model's -100 dB floor are "no sound received" and
    do not set the range).  At least one level when the field has a value above ``floor``;
    empty otherwise."""
    g = np.asarray(level_grid, dtype=float)
    g = g[np.isfinite(g) & (g > floor)]
    if g.size == 0:
        return np.array([])
    top = np.floor(g.max() / step) * step
    bottom = max(min(top - span, lowest_wanted), np.ceil(g.min() / step) * step)
    return np.arange(bottom, top + step / 2, step) if bottom <= top else np.array([top])
