"""GeoJSON contours (enoise.post.geojson) read back with shapely and measured on the WGS84
ellipsoid: the geodesic area of each contour (pyproj.Geod.geometry_area_perimeter, Karney
2013) equals its runway-frame area within 0.5 % (the azimuthal-equidistant scale error is
about 1e-6 at 10 km), holes survive, and the polygons sit where the runway frame puts them."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import shapely.geometry
from pyproj import Geod

from enoise.post.geojson import contours_geojson, write_contours_geojson
from enoise.post.result import load_result
from enoise.post.site import Site
from tests.synthetic_result import write_takeoff_folder

GEOD = Geod(ellps="WGS84")
SITE = Site(latitude_deg=52.3, longitude_deg=4.76, runway_heading_deg=233.0, elevation=-3.0,
            brake_release_x=-300.0, brake_release_y=15.0)


def test_geodesic_areas_match_grid_areas(tmp_path):
    """Every SEL and LA_max contour (65..100 dB(A)): geodesic area of the polygon read back
    from the file within 0.5 % of the runway-frame area, and equal to pi a b of the synthetic
    ellipse within 1 % (uncut SEL levels)."""
    res = load_result(write_takeoff_folder(tmp_path / "run"))
    path = write_contours_geojson(res, SITE)
    data = json.loads(path.read_text())
    contours = [f for f in data["features"] if f["properties"]["kind"] == "contour"]
    assert {f["properties"]["metric"] for f in contours} == {"SEL", "LA_max"}
    assert len(contours) == 16
    for f in contours:
        geom = shapely.geometry.shape(f["geometry"])
        assert geom.geom_type == "MultiPolygon" and geom.is_valid
        area, _ = GEOD.geometry_area_perimeter(geom)
        assert abs(area) / 1e6 == pytest.approx(f["properties"]["area_km2"], rel=5e-3)
        lvl = f["properties"]["level_dBA"]
        if f["properties"]["metric"] == "SEL" and not f["properties"]["cut_by_grid_edge"]:
            r = (120.0 - lvl) / 0.01
            assert abs(area) == pytest.approx(math.pi * 2 * r * r, rel=1e-2)


def test_holes_and_position(tmp_path):
    """An annulus SEL field (ridge on a 2000 m circle about x = 3000 m) gives polygons with a
    hole, exterior rings counter-clockwise and holes clockwise (RFC 7946, 3.1.6: positive
    geodesic area for the exterior); the contour's centroid lies at the geodesic distance and
    azimuth of the runway-frame point (3000 m along, 0 right; brake release 300 m before the
    reference point, 15 m right): within 1 m and 0.01 deg."""
    run = write_takeoff_folder(tmp_path / "run")
    with np.load(run / "noise.npz") as z:
        noise = {k: z[k] for k in z.files}
    X, Y = np.meshgrid(noise["x"], noise["y"])
    noise["SEL"] = 110.0 - 0.01 * np.abs(np.hypot(X - 3000.0, Y) - 2000.0)
    np.savez(run / "noise.npz", **noise)
    res = load_result(run)
    fc = contours_geojson(res, SITE, levels=[100.0])
    feat = next(f for f in fc["features"] if f["properties"].get("metric") == "SEL")
    poly = feat["geometry"]["coordinates"][0]
    assert len(poly) == 2  # exterior and one hole
    ext_area, _ = GEOD.polygon_area_perimeter(*zip(*poly[0]))
    hole_area, _ = GEOD.polygon_area_perimeter(*zip(*poly[1]))
    assert ext_area > 0 > hole_area
    assert ext_area + hole_area == pytest.approx(math.pi * (3000.0**2 - 1000.0**2), rel=1e-2)
    c = shapely.geometry.shape(feat["geometry"]).centroid
    az, _, dist = GEOD.inv(SITE.longitude_deg, SITE.latitude_deg, c.x, c.y)
    along, right = 3000.0 - 300.0, 15.0
    assert dist == pytest.approx(math.hypot(along, right), abs=1.0)
    assert (az - (233.0 + math.degrees(math.atan2(right, along))) + 180) % 360 - 180 == pytest.approx(0.0, abs=0.01)


def test_track_and_observers(tmp_path):
    """The ground track is a LineString starting at brake release; each observer a Point with
    its levels."""
    res = load_result(write_takeoff_folder(tmp_path / "run"))
    fc = contours_geojson(res, SITE)
    track = next(f for f in fc["features"] if f["properties"]["kind"] == "ground track")
    lon0, lat0 = track["geometry"]["coordinates"][0]
    _, _, dist = GEOD.inv(SITE.longitude_deg, SITE.latitude_deg, lon0, lat0)
    assert dist == pytest.approx(math.hypot(300.0, 15.0), abs=0.01)
    obs = [f for f in fc["features"] if f["properties"]["kind"] == "observer"]
    assert [o["properties"]["name"] for o in obs] == ["obs1", "obs2", "obs3"]
    assert obs[0]["properties"]["SEL_dBA"] == pytest.approx(120.0, abs=1e-9)
