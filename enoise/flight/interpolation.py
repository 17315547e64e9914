"""Table files and fast multilinear look-up for the F-16 aerodynamic and engine tables.

Table file format (``enoise/data/f16/*.csv``)
---------------------------------------------
Lines starting with ``#`` are comments (source report, table, units, transcription).
The first non-comment line is the header:

* 1-D: ``x_name,value_name`` then rows ``x,value``;
* 2-D: ``row_name\\col_name,c1,c2,...`` then rows ``r,v(r,c1),v(r,c2),...``;
* 3-D: ``page_name,row_name\\col_name,c1,c2,...`` then rows ``p,r,v...``; the values
  are stored as ``values[row, col, page]`` (the page axis is the last axis).

Interpolation
-------------
Both source models interpolate linearly in every table axis between breakpoints:
Stevens & Lewis with their index/fraction scheme (``S = 0.2*ALPHA; K = INT(S); DA = S - K;
L = K + SIGN(1.1, DA)``; *Aircraft Control and Simulation*, 2nd ed., sect. 3.5, Fig. 3.5-1),
the University of Minnesota F-16 model with its n-dimensional linear interpolation of
the NASA TP-1538 tables.  Inside the table, both are the ordinary multilinear
interpolation implemented here; outside it the sources extrapolate, this module raises
:class:`~enoise.errors.ModelRangeError` instead (a grid may allow a documented margin).

Speed
-----
A scalar call uses plain Python floats on nested lists (a few hundred ns per look-up,
no numpy call overhead); array calls use numpy fancy indexing.  Locate each argument once
per grid (:meth:`Grid.locate`) and reuse the ``(index, fraction)`` pair for every table
on that grid.
"""

from __future__ import annotations

from bisect import bisect_right
from dataclasses import dataclass, field

import numpy as np

from ..data import read_text, split_rows
from ..errors import ModelRangeError


@dataclass(frozen=True)
class Grid:
    """Monotonic breakpoints of one table axis.

    Parameters
    ----------
    name : str
        Axis name with unit, e.g. ``"alpha_deg"``.
    points : tuple of float
        Strictly increasing breakpoints (table units).
    lower, upper : float
        Accepted range; normally the first and last breakpoint.  A wider range (e.g. the
        Stevens & Lewis elevator range of +-25 deg on breakpoints +-24 deg) is filled by
        linear extension of the end cell, exactly as the source's own look-up does.
    """

    name: str
    points: tuple
    lower: float
    upper: float
    _arr: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        arr = np.asarray(self.points, dtype=float)
        if arr.ndim != 1 or arr.size < 2 or np.any(np.diff(arr) <= 0):
            raise ValueError(f"grid {self.name}: breakpoints must increase strictly")
        object.__setattr__(self, "_arr", arr)

    @classmethod
    def from_points(cls, name, points, lower=None, upper=None) -> "Grid":
        pts = tuple(float(p) for p in points)
        return cls(name, pts, pts[0] if lower is None else float(lower),
                   pts[-1] if upper is None else float(upper))

    def locate(self, x, what: str = ""):
        """Index ``i`` of the cell and fraction ``t`` with ``x = p[i] + t (p[i+1] - p[i])``.

        Scalar ``x`` (Python or numpy scalar) -> ``(int, float)``; array -> ``(intp array,
        float array)``.  Raises ModelRangeError outside ``[lower, upper]``.
        """
        if type(x) is float or np.ndim(x) == 0:
            x = float(x)
            if not (self.lower <= x <= self.upper):
                raise ModelRangeError(
                    f"{what or self.name} = {x:g} outside the table range "
                    f"[{self.lower:g}, {self.upper:g}] ({self.name})")
            pts = self.points
            i = bisect_right(pts, x) - 1
            if i < 0:
                i = 0
            elif i > len(pts) - 2:
                i = len(pts) - 2
            return i, (x - pts[i]) / (pts[i + 1] - pts[i])
        xa = np.asarray(x, dtype=float)
        bad = ~((xa >= self.lower) & (xa <= self.upper))
        if np.any(bad):
            worst = xa[bad].ravel()[0]
            raise ModelRangeError(
                f"{what or self.name} = {worst:g} outside the table range "
                f"[{self.lower:g}, {self.upper:g}] ({self.name})")
        arr = self._arr
        i = np.clip(np.searchsorted(arr, xa, side="right") - 1, 0, arr.size - 2)
        return i, (xa - arr[i]) / (arr[i + 1] - arr[i])


@dataclass(frozen=True)
class Table:
    """A gridded table: ``values`` has one axis per grid, in the order of ``grids``."""

    name: str
    grids: tuple
    values: np.ndarray
    nested: list = field(repr=False, compare=False)

    @classmethod
    def build(cls, name, grids, values) -> "Table":
        values = np.asarray(values, dtype=float)
        if values.shape != tuple(len(g.points) for g in grids):
            raise ValueError(f"table {name}: shape {values.shape} does not fit its grids")
        values.setflags(write=False)
        return cls(name, tuple(grids), values, values.tolist())

    def at(self, *locs):
        """Multilinear value at located points (one ``(i, t)`` per axis)."""
        n = len(locs)
        if n == 1:
            return lookup1(self, locs[0])
        if n == 2:
            return lookup2(self, locs[0], locs[1])
        return lookup3(self, locs[0], locs[1], locs[2])

    def cell(self, *x):
        """Stored value at exact breakpoints ``x`` (table units); KeyError if not a breakpoint."""
        idx = []
        for g, v in zip(self.grids, x):
            try:
                idx.append(g.points.index(float(v)))
            except ValueError:
                raise KeyError(f"{v} is not a breakpoint of {g.name}") from None
        return float(self.values[tuple(idx)])

    def __call__(self, *x):
        """Interpolate at raw coordinates (table units); convenience, slower than ``at``."""
        return self.at(*(g.locate(v) for g, v in zip(self.grids, x)))


def lookup1(table: Table, loc):
    i, t = loc
    if type(i) is int:
        a = table.nested
        return a[i] + t * (a[i + 1] - a[i])
    v = table.values
    return v[i] + t * (v[i + 1] - v[i])


def lookup2(table: Table, la, lb):
    i, s = la
    j, t = lb
    if type(i) is int:
        a0 = table.nested[i]
        a1 = table.nested[i + 1]
        v0 = a0[j] + t * (a0[j + 1] - a0[j])
        v1 = a1[j] + t * (a1[j + 1] - a1[j])
        return v0 + s * (v1 - v0)
    v = table.values
    v0 = v[i, j] + t * (v[i, j + 1] - v[i, j])
    v1 = v[i + 1, j] + t * (v[i + 1, j + 1] - v[i + 1, j])
    return v0 + s * (v1 - v0)


def lookup3(table: Table, la, lb, lc):
    i, s = la
    j, t = lb
    k, u = lc
    if type(i) is int:
        n = table.nested
        out = []
        for row in (n[i], n[i + 1]):
            c0 = row[j]
            c1 = row[j + 1]
            w0 = c0[k] + u * (c0[k + 1] - c0[k])
            w1 = c1[k] + u * (c1[k + 1] - c1[k])
            out.append(w0 + t * (w1 - w0))
        return out[0] + s * (out[1] - out[0])
    v = table.values

    def plane(ii):
        w0 = v[ii, j, k] + u * (v[ii, j, k + 1] - v[ii, j, k])
        w1 = v[ii, j + 1, k] + u * (v[ii, j + 1, k + 1] - v[ii, j + 1, k])
        return w0 + t * (w1 - w0)

    p0 = plane(i)
    return p0 + s * (plane(i + 1) - p0)


# ----------------------------------------------------------------------------------------
# file reading
# ----------------------------------------------------------------------------------------

def read_table_text(text: str, name: str = "table"):
    """Parse the CSV text of a table file -> (header_comments, axis_names, points, values).

    ``points`` is a list of 1-D arrays, one per axis, in the order (row, col[, page]);
    ``values`` has shape (n_row[, n_col[, n_page]]).
    """
    comments, rows = split_rows(text)
    if not rows:
        raise ValueError(f"{name}: no data")
    head, body = rows[0], rows[1:]
    if "\\" not in "".join(head[:2]):
        # 1-D
        x = np.array([float(r[0]) for r in body])
        y = np.array([float(r[1]) for r in body])
        return comments, [head[0]], [x], y
    if "\\" in head[0]:
        row_name, col_name = head[0].split("\\")
        cols = np.array([float(c) for c in head[1:]])
        r = np.array([float(b[0]) for b in body])
        vals = np.array([[float(c) for c in b[1:]] for b in body])
        if vals.shape != (r.size, cols.size):
            raise ValueError(f"{name}: ragged 2-D table")
        return comments, [row_name, col_name], [r, cols], vals
    page_name = head[0]
    row_name, col_name = head[1].split("\\")
    cols = np.array([float(c) for c in head[2:]])
    pages = []
    for b in body:
        p = float(b[0])
        if p not in pages:
            pages.append(p)
    rws = []
    for b in body:
        rv = float(b[1])
        if rv not in rws:
            rws.append(rv)
    vals = np.full((len(rws), cols.size, len(pages)), np.nan)
    for b in body:
        k = pages.index(float(b[0]))
        i = rws.index(float(b[1]))
        vals[i, :, k] = [float(c) for c in b[2:]]
    if np.isnan(vals).any():
        raise ValueError(f"{name}: incomplete 3-D table")
    return comments, [row_name, col_name, page_name], [np.array(rws), cols, np.array(pages)], vals


def data_text(filename: str) -> str:
    """Text of ``enoise/data/f16/<filename>`` via importlib.resources."""
    return read_text("f16", filename)


def load_table(filename: str, grids=None) -> Table:
    """Load a table file; ``grids`` (optional) overrides the axes' accepted ranges.

    When ``grids`` is given, each file axis must carry exactly the grid's breakpoints.
    """
    comments, names, points, values = read_table_text(data_text(filename), filename)
    if grids is None:
        grids = [Grid.from_points(n, p) for n, p in zip(names, points)]
    else:
        for g, n, p in zip(grids, names, points):
            if len(g.points) != p.size or not np.allclose(g.points, p, rtol=0, atol=1e-9):
                raise ValueError(f"{filename}: axis {n} breakpoints differ from grid {g.name}")
    return Table.build(filename.rsplit(".", 1)[0], grids, values)


# ----------------------------------------------------------------------------------------
# stacked look-ups: several tables on the same grid, stacked along a last axis
# ----------------------------------------------------------------------------------------

def stack_tables(tables) -> tuple:
    """Stack tables with identical grids along a new last axis -> (values, nested)."""
    v = np.stack([t.values for t in tables], axis=-1)
    return v, v.tolist()


def stacked1(values, nested, la):
    """Linear look-up of a stack (n, K) at located ``la`` -> K values (list or (..., K) array)."""
    i, s = la
    if type(i) is int:
        r0 = nested[i]
        r1 = nested[i + 1]
        return [a + s * (b - a) for a, b in zip(r0, r1)]
    return values[i] + s[..., None] * (values[i + 1] - values[i])


def stacked2(values, nested, la, lb):
    """Bilinear look-up of a stack (n, m, K) -> K values (list or (..., K) array)."""
    i, s = la
    j, t = lb
    if type(i) is int:
        a0 = nested[i][j]
        a1 = nested[i][j + 1]
        b0 = nested[i + 1][j]
        b1 = nested[i + 1][j + 1]
        out = []
        for p00, p01, p10, p11 in zip(a0, a1, b0, b1):
            v0 = p00 + t * (p01 - p00)
            v1 = p10 + t * (p11 - p10)
            out.append(v0 + s * (v1 - v0))
        return out
    s = s[..., None]
    t = t[..., None]
    v0 = values[i, j] + t * (values[i, j + 1] - values[i, j])
    v1 = values[i + 1, j] + t * (values[i + 1, j + 1] - values[i + 1, j])
    return v0 + s * (v1 - v0)


def stacked3(values, nested, la, lb, lc):
    """Trilinear look-up of a stack (n, m, l, K) -> K values (list or (..., K) array)."""
    i, s = la
    j, t = lb
    k, u = lc
    if type(i) is int:
        a0, a1 = nested[i][j], nested[i][j + 1]
        b0, b1 = nested[i + 1][j], nested[i + 1][j + 1]
        # per component and plane ii = i, i + 1: w0 = p00 + u (p01 - p00),
        # w1 = p10 + u (p11 - p10), plane = w0 + t (w1 - w0); then P_i + s (P_i+1 - P_i)
        return [(pa := (wa := a00 + u * (a01 - a00)) + t * ((a10 + u * (a11 - a10)) - wa))
                + s * (((wb := b00 + u * (b01 - b00)) + t * ((b10 + u * (b11 - b10)) - wb)) - pa)
                for a00, a01, a10, a11, b00, b01, b10, b11
                in zip(a0[k], a0[k + 1], a1[k], a1[k + 1], b0[k], b0[k + 1], b1[k], b1[k + 1])]
    s = s[..., None]
    t = t[..., None]
    u = u[..., None]

    def plane(ii):
        w0 = values[ii, j, k] + u * (values[ii, j, k + 1] - values[ii, j, k])
        w1 = values[ii, j + 1, k] + u * (values[ii, j + 1, k + 1] - values[ii, j + 1, k])
        return w0 + t * (w1 - w0)

    p0 = plane(i)
    return p0 + s * (plane(i + 1) - p0)
