"""Noise contours as GeoJSON (RFC 7946) in WGS84.

One Feature per metric and level: a ``MultiPolygon`` (one polygon per connected part of the
region at or above the level, with its holes), longitude/latitude in degrees (RFC 7946, 3.1.1:
longitude first; 3.1.6: exterior rings counter-clockwise, holes clockwise), properties
``metric``, ``level_dBA``, ``area_km2`` (in the runway frame), ``length_km``, ``width_km``,
``cut_by_grid_edge``.  Beside them a ``LineString`` of the ground track and a ``Point`` per
observer.  The runway frame is placed on the earth by :class:`enoise.post.site.RunwayToWGS84`.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..results import write_json_atomic
from .contour_geometry import TABLE_LEVELS, contour_geometry, contour_polygons
from .result import ResultFolder
from .site import RunwayToWGS84, Site

__all__ = ["contour_features", "contours_geojson", "write_contours_geojson"]


def _ring(coords, to_wgs84: RunwayToWGS84, ccw: bool) -> list[list[float]]:
    xy = np.asarray(coords, dtype=float)
    lon, lat = to_wgs84(xy[:, 0], xy[:, 1])
    ring = np.column_stack([lon, lat])
    # signed area in lon/lat (a mirror-free map of the plane keeps the orientation only if
    # the heading frame is left-handed: y is to the right, so orient explicitly here)
    s = 0.5 * np.sum(ring[:-1, 0] * ring[1:, 1] - ring[1:, 0] * ring[:-1, 1])
    if (s > 0) != ccw:
        ring = ring[::-1]
    return [[round(float(a), 9), round(float(b), 9)] for a, b in ring]


def contour_features(x, y, grid, levels, metric: str, to_wgs84: RunwayToWGS84) -> list[dict]:
    """GeoJSON Features (dicts) of the contours of ``grid`` (ny, nx) over ``x``, ``y`` [m]."""
    features = []
    for level in levels:
        mp = contour_polygons(x, y, grid, level)
        if mp.is_empty:
            continue
        geo = contour_geometry(x, y, grid, level, metric, polygons=mp)
        polygons = [[_ring(p.exterior.coords, to_wgs84, True)]
                    + [_ring(h.coords, to_wgs84, False) for h in p.interiors] for p in mp.geoms]
        features.append({
            "type": "Feature",
            "geometry": {"type": "MultiPolygon", "coordinates": polygons},
            "properties": {"kind": "contour", "metric": metric, "level_dBA": float(level),
                           "area_km2": geo.area_km2, "length_km": geo.length_km,
                           "width_km": geo.width_km, "cut_by_grid_edge": geo.cut_by_grid_edge},
        })
    return features


def contours_geojson(res: ResultFolder, site: Site, levels=TABLE_LEVELS) -> dict:
    """The GeoJSON FeatureCollection of a result folder's SEL and LA,max contours, ground
    track and observers (module docstring)."""
    to_wgs84 = RunwayToWGS84(site)
    x, y = res.n("x"), res.n("y")
    features: list[dict] = []
    for metric in ("SEL", "LA_max"):
        grid = res.n(metric)
        if grid is not None:
            features += contour_features(x, y, grid, levels, metric, to_wgs84)
    track = res.ground_track()
    if track is not None and len(track[0]) >= 2:
        step = max(1, len(track[0]) // 2000)
        lon, lat = to_wgs84(track[0][::step], track[1][::step])
        features.append({"type": "Feature",
                         "geometry": {"type": "LineString",
                                      "coordinates": [[round(float(a), 9), round(float(b), 9)] for a, b in zip(lon, lat)]},
                         "properties": {"kind": "ground track"}})
    ox, oy = res.n("obs_x"), res.n("obs_y")
    if ox is not None and oy is not None:
        lon, lat = to_wgs84(ox, oy)
        lam, sel = res.n("obs_LA_max"), res.n("obs_SEL")
        for k in range(len(ox)):
            props = {"kind": "observer", "name": f"obs{k + 1}", "x_m": float(ox[k]), "y_m": float(oy[k])}
            if lam is not None:
                props["LA_max_dBA"] = float(lam[k])
            if sel is not None:
                props["SEL_dBA"] = float(sel[k])
            features.append({"type": "Feature",
                             "geometry": {"type": "Point", "coordinates": [float(lon[k]), float(lat[k])]},
                             "properties": props})
    return {"type": "FeatureCollection", "features": features,
            "properties": {"site": site.as_dict(), "frame": "runway frame placed by [site]; WGS84 lon/lat"}}


def write_contours_geojson(res: ResultFolder, site: Site, path: Path | None = None, levels=TABLE_LEVELS) -> Path:
    """Write :func:`contours_geojson` to ``path`` (default ``<folder>/contours.geojson``)."""
    path = Path(path) if path is not None else res.path / "contours.geojson"
    write_json_atomic(path, contours_geojson(res, site, levels), compact=True)
    return path
