"""Contour geometry (enoise.post.contour_geometry) against analytic level sets.

References: a cone L = L0 - k rho with rho = sqrt(((x-x0)/a0)^2 + ((y-y0)/b0)^2) has the
ellipse of semi-axes a = a0 r, b = b0 r (r = (L0 - L)/k) as its level set: area pi a b,
length 2a (x extent), width 2b (y extent).  A ring ridge L = L0 - k |rho - R0| has an annulus
of radii R0 -+ r: area pi ((R0 + r)^2 - (R0 - r)^2), one hole.  Tolerances per test from the
edge-linear interpolation of the filled contours (second order in the grid spacing h: an
inscribed polygon with vertices h apart on a curve of radius R loses about h^2 / (6 R^2) of the
area and at most h^2 / (8 R) of an extent).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from enoise.errors import ModelRangeError
from enoise.post.contour_geometry import (TABLE_LEVELS, contour_geometry, contour_polygons, contour_table,
                                          cut_by_grid_edge, data_levels)


def _grid(h=50.0, x_lim=(-9000.0, 9000.0), y_lim=(-5000.0, 5000.0)):
    x = np.arange(x_lim[0], x_lim[1] + h / 2, h)
    y = np.arange(y_lim[0], y_lim[1] + h / 2, h)
    return x, y, *np.meshgrid(x, y)


def _cone(X, Y, x0=0.0, y0=0.0, a0=2.0, b0=1.0, L0=120.0, k=0.01):
    return L0 - k * np.hypot((X - x0) / a0, (Y - y0) / b0)


def test_table_levels():
    """The table levels are 65, 70, ..., 100 dB(A)."""
    assert TABLE_LEVELS == (65.0, 70.0, 75.0, 80.0, 85.0, 90.0, 95.0, 100.0)


@pytest.mark.parametrize("level", [85.0, 90.0, 100.0])
def test_ellipse_area_length_width_off_grid_centre(level):
    """Cone centred off the grid lines (x0 = 37 m, y0 = 13 m), ellipse semi-axes a = 2 r,
    b = r with r = 3500, 3000, 2000 m on a 50 m grid: area pi a b within 0.05 %
    (h^2/(6 b^2) = 1e-4 at r = 2000 m), length 2a and width 2b within 0.05 %; not cut."""
    x, y, X, Y = _grid()
    L = _cone(X, Y, x0=37.0, y0=13.0)
    r = (120.0 - level) / 0.01
    a, b = 2.0 * r, r
    g = contour_geometry(x, y, L, level, "SEL")
    assert g.metric == "SEL" and g.level == level
    assert g.area_km2 == pytest.approx(math.pi * a * b / 1e6, rel=5e-4)
    assert g.length_km == pytest.approx(2 * a / 1e3, rel=5e-4)
    assert g.width_km == pytest.approx(2 * b / 1e3, rel=5e-4)
    assert g.x_min_km == pytest.approx((37.0 - a) / 1e3, abs=0.002)
    assert g.y_max_km == pytest.approx((13.0 + b) / 1e3, abs=0.002)
    assert (g.n_parts, g.n_holes, g.cut_by_grid_edge) == (1, 0, False)


def test_area_converges_at_second_order():
    """Quartering the spacing (200 -> 50 m) divides the area error of the 2000 m x 1000 m
    ellipse by at least 8 (second order: 16 in the limit; first order would give 4)."""
    errors = []
    for h in (200.0, 100.0, 50.0):
        x, y, X, Y = _grid(h)
        L = _cone(X, Y, x0=37.0, y0=13.0)
        exact = math.pi * 2000.0 * 1000.0
        errors.append(abs(contour_polygons(x, y, L, 110.0).area / exact - 1.0))
    assert errors[0] / errors[2] >= 8.0, errors


def test_annulus_has_one_hole():
    """Ring ridge of radius R0 = 2500 m, level 100 dB at r = 1000 m from it (k = 0.01 dB/m):
    annulus 1500..3500 m, area pi (3500^2 - 1500^2) within 0.05 %, one part with one hole."""
    x, y, X, Y = _grid(50.0, (-5000.0, 5000.0), (-5000.0, 5000.0))
    L = 110.0 - 0.01 * np.abs(np.hypot(X - 11.0, Y + 7.0) - 2500.0)
    g = contour_geometry(x, y, L, 100.0)
    assert g.area_km2 == pytest.approx(math.pi * (3500.0**2 - 1500.0**2) / 1e6, rel=5e-4)
    assert (g.n_parts, g.n_holes) == (1, 1)
    assert g.length_km == pytest.approx(7.0, rel=5e-4) and g.width_km == pytest.approx(7.0, rel=5e-4)


def test_two_parts():
    """Two cones 6 km apart, each with a 1 km-radius circle at the level: two parts, total
    area 2 pi (1 km)^2 within 0.1 %, length from the left edge of one to the right edge of the
    other (8 km)."""
    x, y, X, Y = _grid()
    L = np.maximum(_cone(X, Y, -3000.0, 0.0, 1.0, 1.0), _cone(X, Y, 3000.0, 0.0, 1.0, 1.0))
    g = contour_geometry(x, y, L, 110.0)
    assert g.n_parts == 2
    assert g.area_km2 == pytest.approx(2 * math.pi, rel=1e-3)
    assert g.length_km == pytest.approx(8.0, rel=1e-3)


def test_cut_by_grid_edge():
    """The ellipse of semi-axes 4000 x 2000 m centred 2000 m from the grid's right edge is cut
    by it: flagged, its area (the part inside the grid) below pi a b and above half of it, its
    x_max on the edge; a level whose region stays inside is not flagged; a level above the
    whole field gives an empty contour (area 0, lengths 0, not cut)."""
    x, y, X, Y = _grid()
    L = _cone(X, Y, x0=7000.0)
    g = contour_geometry(x, y, L, 100.0)
    assert g.cut_by_grid_edge and cut_by_grid_edge(L, 100.0)
    assert 0.5 * math.pi * 8.0 < g.area_km2 < math.pi * 8.0
    assert g.x_max_km == pytest.approx(9.0, abs=1e-9)
    assert not contour_geometry(x, y, L, 112.0).cut_by_grid_edge
    empty = contour_geometry(x, y, L, 130.0)
    assert (empty.area_km2, empty.length_km, empty.width_km, empty.n_parts, empty.cut_by_grid_edge) == (0.0, 0.0, 0.0, 0, False)


def test_contour_table_nested():
    """The table has one row per level, areas strictly decreasing with level."""
    x, y, X, Y = _grid(100.0)
    rows = contour_table(x, y, _cone(X, Y), metric="LA_max")
    assert [r.level for r in rows] == list(TABLE_LEVELS)
    areas = [r.area_km2 for r in rows]
    assert all(a > b for a, b in zip(areas, areas[1:])) and areas[-1] > 0.0


def test_data_levels():
    """Levels in 5 dB steps from the highest multiple of 5 below the maximum (117.3 -> 115)
    down to 65 dB (the table's lowest level) or 40 dB below the top, whichever is lower, and not
    below the lowest value above the -100 dB floor."""
    field = np.array([[-100.0, 60.2], [80.0, 117.3]])
    assert list(data_levels(field)) == [65.0 + 5 * k for k in range(11)]
    assert list(data_levels(np.array([[-100.0, 50.2], [60.0, 97.3]]))) == [55.0 + 5 * k for k in range(9)]
    assert list(data_levels(np.array([[-100.0, 92.0], [100.4, 101.0]]))) == [95.0, 100.0]
    assert data_levels(np.full((2, 2), -100.0)).size == 0


def test_bad_grid():
    """Non-uniform x, wrong shape or non-finite values: ModelRangeError naming the problem."""
    with pytest.raises(ModelRangeError, match="uniform"):
        contour_geometry(np.array([0.0, 1.0, 3.0]), np.arange(2.0), np.zeros((2, 3)), 0.5)
    with pytest.raises(ModelRangeError, match="shape"):
        contour_geometry(np.arange(3.0), np.arange(2.0), np.zeros((3, 2)), 0.5)
    with pytest.raises(ModelRangeError, match="non-finite"):
        contour_geometry(np.arange(3.0), np.arange(2.0), np.full((2, 3), np.nan), 0.5)
