"""Component maps scaled from generic published maps: compressors (speed lines x R-lines,
:class:`CompressorMap`) and turbines (speed lines x pressure ratio, :class:`TurbineMap`).

The generic maps are NPSS's public "axi-3_2" (fan) and "axi-5" (HPC) axial-compressor maps
as distributed with NASA/OpenMDAO pyCycle (files enoise/data/f100/*.csv name the source).
They are tabulated over relative corrected speed Nc_map (speed lines) and the auxiliary
coordinate R (R-lines, 1.0 = stall line), which makes every (Nc, R) pair a unique map point
and lets the Newton solver move along a speed line without turning points.

Scaling to the engine's design point is the usual linear scaling (e.g. Walsh & Fletcher 2004,
Chapter 5 / Kurzke & Riegler, ASME 2000-GT-0006):

    Wc   = s_W   Wc_map(Nc, R),        s_W   = Wc_design / Wc_map(1, R_d)
    PR   = 1 + s_PR (PR_map(Nc, R) - 1), s_PR = (PR_design - 1) / (PR_map(1, R_d) - 1)
    eta  = s_eta eta_map(Nc, R),       s_eta = eta_design / eta_map(1, R_d)

with the design point on the map's design speed line Nc = 1 at R_d = 2.0.

Interpolation is separable piecewise-cubic Hermite (C1 continuous, so that the Newton
solver sees no kinks at the table nodes; the design point sits on a node): along each speed
line in R with central-difference node slopes, then across the four neighbouring speed lines
in Nc with central-difference slopes of the interpolated values (one-sided at the edges).
It reproduces the table values at the nodes exactly.  During Newton iterations the tables
are extended beyond their edges by the edge cubics so that an iterate may stray; a *converged* operating point must
lie inside the tabulated range (checked by :meth:`CompressorMap.in_range`), otherwise the
caller raises ModelRangeError.

The turbine maps are NPSS's generic "hpt1269" (HPT) and "lpt2269" (LPT) maps, also as
distributed with pyCycle, tabulated over the corrected speed parameter Np and the pressure
ratio; their scaling and interpolation are described at :class:`TurbineMap`.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from ..constants import POUND_MASS
from ..data import read_rows
from ..errors import ModelRangeError
from ._jit import jitable

#: lbm/s -> kg/s
LBM_TO_KG = POUND_MASS


@lru_cache(maxsize=None)
def load_map_table(name: str):
    """Read a map CSV from enoise/data/f100 -> (Nc (n,), R (m,), Wc [kg/s] (n,m), PR, eff)."""
    rows = read_rows("f100", name)
    header, body = rows[0], rows[1:]
    data = np.array([[float(v) for v in r] for r in body])
    nc = np.unique(data[:, header.index("Nc_map")])
    rl = np.unique(data[:, header.index("Rline")])
    shape = (nc.size, rl.size)
    if data.shape[0] != nc.size * rl.size:
        raise ModelRangeError(f"map {name}: {data.shape[0]} rows, expected {nc.size}x{rl.size}")
    order = np.lexsort((data[:, 1], data[:, 0]))
    data = data[order]
    wc = data[:, header.index("Wc_map")].reshape(shape) * LBM_TO_KG
    pr = data[:, header.index("PR_map")].reshape(shape)
    eff = data[:, header.index("eff_map")].reshape(shape)
    return nc, rl, wc, pr, eff


@dataclass(frozen=True)
class CompressorMap:
    """A generic map scaled to a design point.

    Parameters
    ----------
    table : str
        File name under enoise/data/f100.
    Wc_design : float
        Corrected flow at the design point [kg/s] (referred to 288.15 K, 101325 Pa).
    PR_design : float
        Design total pressure ratio [-].
    eff_design : float
        Design adiabatic (isentropic) efficiency [-].
    R_design : float
        R-line of the design point on the map's Nc = 1 speed line.
    """

    table: str
    Wc_design: float
    PR_design: float
    eff_design: float
    R_design: float = 2.0

    def __post_init__(self):
        nc, rl, wc, pr, eff = load_map_table(self.table)
        j = int(np.argmin(np.abs(nc - 1.0)))
        wd = float(np.interp(self.R_design, rl, wc[j]))
        prd = float(np.interp(self.R_design, rl, pr[j]))
        ed = float(np.interp(self.R_design, rl, eff[j]))
        object.__setattr__(self, "_nc", np.array(nc, dtype=float))
        object.__setattr__(self, "_r0", float(rl[0]))
        object.__setattr__(self, "_dr", float(rl[1] - rl[0]))
        object.__setattr__(self, "_nr", int(rl.size))
        sw, spr, se = self.Wc_design / wd, (self.PR_design - 1.0) / (prd - 1.0), self.eff_design / ed
        w = wc * sw
        p = 1.0 + (pr - 1.0) * spr
        e = eff * se
        rows = []
        for i in range(nc.size):
            row = []
            for j in range(rl.size):
                jm, jp = max(j - 1, 0), min(j + 1, rl.size - 1)
                d = jp - jm   # node slope per R-cell (uniform R step): central, one-sided at edges
                row.append((float(w[i, j]), float(p[i, j]), float(e[i, j]),
                            float((w[i, jp] - w[i, jm]) / d), float((p[i, jp] - p[i, jm]) / d),
                            float((e[i, jp] - e[i, jm]) / d)))
            rows.append(row)
        # (speed line, R node, [Wc, PR, eff, dWc/dR, dPR/dR, deff/dR] per R-cell)
        object.__setattr__(self, "_tab", np.array(rows))
        object.__setattr__(self, "scale", (sw, spr, se))

    @property
    def speed_range(self):
        return float(self._nc[0]), float(self._nc[-1])

    @property
    def rline_range(self):
        return self._r0, self._r0 + self._dr * (self._nr - 1)

    def in_range(self, Nc, R, tol=1e-9):
        """True when (Nc, R) lies inside the tabulated map."""
        r1 = self._r0 + self._dr * (self._nr - 1)
        return (self._nc[0] - tol <= Nc <= self._nc[-1] + tol) and (self._r0 - tol <= R <= r1 + tol)

    def lookup(self, Nc, R):
        """Scaled (Wc [kg/s], PR [-], eff [-]) at relative corrected speed Nc and R-line R.

        Scalar, separable cubic Hermite (module docstring); extended beyond the table.
        """
        return compressor_lookup(self._nc, self._r0, self._dr, self._tab, Nc, R)

    @property
    def arrays(self):
        """(speed nodes, first R-line, R-line step, coefficient table): the arguments of
        :func:`compressor_lookup`."""
        return self._nc, self._r0, self._dr, self._tab

    def lookup_checked(self, Nc, R):
        """:meth:`lookup` that raises ModelRangeError outside the tabulated map."""
        self.check(Nc, R)
        return self.lookup(Nc, R)

    def check(self, Nc, R):
        """Raise ModelRangeError when (Nc, R) lies outside the tabulated map."""
        if not self.in_range(Nc, R):
            lo, hi = self.speed_range
            r0, r1 = self.rline_range
            raise ModelRangeError(
                f"map {self.table}: point Nc = {Nc:.4f}, R = {R:.4f} outside the tabulated range "
                f"Nc {lo}..{hi}, R {r0}..{r1}")


@jitable
def _along_r(tab, i, j, v):
    """(Wc, PR, eff) on speed line i at R = R_j + v dR (cubic Hermite in R)."""
    v2 = v * v
    v3 = v2 * v
    h00 = 2.0 * v3 - 3.0 * v2 + 1.0
    h10 = v3 - 2.0 * v2 + v
    h01 = -2.0 * v3 + 3.0 * v2
    h11 = v3 - v2
    return (h00 * tab[i, j, 0] + h10 * tab[i, j, 3] + h01 * tab[i, j + 1, 0] + h11 * tab[i, j + 1, 3],
            h00 * tab[i, j, 1] + h10 * tab[i, j, 4] + h01 * tab[i, j + 1, 1] + h11 * tab[i, j + 1, 4],
            h00 * tab[i, j, 2] + h10 * tab[i, j, 5] + h01 * tab[i, j + 1, 2] + h11 * tab[i, j + 1, 5])


@jitable
def compressor_lookup(nc, r0, dr, tab, Nc, R):
    """Scaled (Wc [kg/s], PR [-], eff [-]) of a compressor map at (Nc, R) (scalar).

    nc: speed nodes (n,); r0, dr: first R-line and R step; tab (n, m, 6): per node Wc, PR,
    eff and their slopes per R-cell (:class:`CompressorMap`).  Separable cubic Hermite
    (module docstring), extended beyond the table by the edge cubics.
    """
    n = nc.shape[0]
    nr = tab.shape[1]
    i = 0
    while i < n - 2 and Nc > nc[i + 1]:
        i += 1
    t = (R - r0) / dr
    j = int(t) if t > 0.0 else 0
    if j > nr - 2:
        j = nr - 2
    v = t - j
    i0, i1 = i, i + 1
    im, ip = max(i - 1, 0), min(i + 2, n - 1)
    f0 = _along_r(tab, i0, j, v)
    f1 = _along_r(tab, i1, j, v)
    fm = f0 if im == i0 else _along_r(tab, im, j, v)
    fp = f1 if ip == i1 else _along_r(tab, ip, j, v)
    x0, x1 = nc[i0], nc[i1]
    dx = x1 - x0
    u = (Nc - x0) / dx
    u2 = u * u
    u3 = u2 * u
    h00 = 2.0 * u3 - 3.0 * u2 + 1.0
    h10 = (u3 - 2.0 * u2 + u) * dx
    h01 = -2.0 * u3 + 3.0 * u2
    h11 = (u3 - u2) * dx
    sm = 1.0 / (nc[i1] - nc[im])
    sp = 1.0 / (nc[ip] - nc[i0])
    return (h00 * f0[0] + h10 * (f1[0] - fm[0]) * sm + h01 * f1[0] + h11 * (fp[0] - f0[0]) * sp,
            h00 * f0[1] + h10 * (f1[1] - fm[1]) * sm + h01 * f1[1] + h11 * (fp[1] - f0[1]) * sp,
            h00 * f0[2] + h10 * (f1[2] - fm[2]) * sm + h01 * f1[2] + h11 * (fp[2] - f0[2]) * sp)


# ----------------------------------------------------------------------------------------
# Turbine maps
# ----------------------------------------------------------------------------------------
@lru_cache(maxsize=None)
def load_turbine_map_table(name: str):
    """Read a turbine map CSV from enoise/data/f100.

    Returns (Np_map (n,) [% of the map design speed], PR_map (m,) [-], Wp_map (n, m) [map
    units], eff_map (n, m) [-]), speed lines in rows, pressure ratios in columns.
    """
    rows = read_rows("f100", name)
    header, body = rows[0], rows[1:]
    data = np.array([[float(v) for v in r] for r in body])
    cn, cp = header.index("Np_map"), header.index("PR_map")
    speeds = np.unique(data[:, cn])
    prs = np.unique(data[:, cp])
    if data.shape[0] != speeds.size * prs.size:
        raise ModelRangeError(f"map {name}: {data.shape[0]} rows, expected {speeds.size}x{prs.size}")
    data = data[np.lexsort((data[:, cp], data[:, cn]))]
    shape = (speeds.size, prs.size)
    wp = data[:, header.index("Wp_map")].reshape(shape)
    eff = data[:, header.index("eff_map")].reshape(shape)
    return speeds, prs, wp, eff


def _node_slopes(x, f):
    """Node slopes df/dx of f over the nodes x: central differences over the two neighbours,
    one-sided at the ends (the slopes of a C1 cubic Hermite interpolant)."""
    n = len(x)
    out = []
    for k in range(n):
        km, kp = max(k - 1, 0), min(k + 1, n - 1)
        out.append((f[kp] - f[km]) / (x[kp] - x[km]))
    return out


@dataclass(frozen=True)
class TurbineMap:
    """A generic turbine map (speed lines x pressure ratio) scaled to a design point.

    Map coordinates are the corrected speed parameter Np (speed lines) and the total-to-total
    expansion ratio PR; the map gives the flow parameter Wp = W sqrt(Tt_in)/Pt_in and the
    adiabatic efficiency.  Linear scaling to the design point (Walsh & Fletcher 2004,
    Chapter 5; Kurzke & Riegler, ASME 2000-GT-0006), the design point sitting at the map's
    design node (Np_map_design, PR_map_design):

        Np   = s_N Np_map,                 s_N   = 1 / Np_map_design   (Np = 1 at design)
        PR-1 = s_PR (PR_map - 1),          s_PR  = (PR_design - 1) / (PR_map_design - 1)
        Wp   = s_W Wp_map,                 s_W   = Wp_design / Wp_map(design node)
        eta  = s_eta eta_map,              s_eta = eta_design / eta_map(design node)

    Interpolation: cubic Hermite along each speed line in PR (node slopes from central
    differences over the non-uniform PR nodes, one-sided at the ends), then cubic Hermite
    across speed lines in Np with central-difference slopes of the interpolated values
    (one-sided at the edges).  The result is C1 in (Np, PR) and reproduces the node values.
    Beyond the tabulated edges the interpolant is continued linearly with its edge slope
    (C1 at the edge, bounded growth) so that Newton iterates may stray; a converged operating
    point must lie inside the table (:meth:`in_range`, :meth:`lookup_checked`), except that
    the low-pressure-ratio edge of the check may be moved below the table to
    PR_map_min_checked, where the linear continuation is then accepted (a stated model
    extension; see cycle.F100Parameters.lpt_pr_map_min).

    Parameters
    ----------
    table : str
        File name under enoise/data/f100 (columns Np_map, PR_map, Wp_map, eff_map).
    Wp_design : float
        Flow capacity W sqrt(Tt_in)/Pt_in at the design point [kg/s K^0.5/Pa].
    PR_design : float
        Design expansion ratio Pt_in/Pt_out [-].
    eff_design : float
        Design adiabatic efficiency [-].
    Np_map_design, PR_map_design : float
        The map's design node (speed in the map's units, pressure ratio).
    PR_map_min_checked : float or None
        Lowest map pressure ratio accepted for a converged point (None: the table's lowest).
    """

    table: str
    Wp_design: float
    PR_design: float
    eff_design: float
    Np_map_design: float = 100.0
    PR_map_design: float = 6.0
    PR_map_min_checked: float | None = None

    def __post_init__(self):
        speeds, prs, wp, eff = load_turbine_map_table(self.table)
        hit_n = np.flatnonzero(np.abs(speeds - self.Np_map_design) < 1e-9)
        hit_p = np.flatnonzero(np.abs(prs - self.PR_map_design) < 1e-9)
        if hit_n.size != 1 or hit_p.size != 1:
            raise ModelRangeError(f"map {self.table}: design point Np = {self.Np_map_design}, "
                                  f"PR = {self.PR_map_design} is not a table node")
        i, j = int(hit_n[0]), int(hit_p[0])
        s_n = 1.0 / self.Np_map_design
        s_pr = (self.PR_design - 1.0) / (self.PR_map_design - 1.0)
        s_w = self.Wp_design / float(wp[i, j])
        s_e = self.eff_design / float(eff[i, j])
        n_nodes = tuple(float(v) * s_n for v in speeds)
        p_nodes = tuple(1.0 + s_pr * (float(v) - 1.0) for v in prs)
        tab = []
        for k in range(speeds.size):
            w = [float(v) * s_w for v in wp[k]]
            e = [float(v) * s_e for v in eff[k]]
            tab.append(tuple(zip(w, e, _node_slopes(p_nodes, w), _node_slopes(p_nodes, e))))
        object.__setattr__(self, "_n", np.array(n_nodes))
        object.__setattr__(self, "_p", np.array(p_nodes))
        # per speed line, polynomial pieces in a local variable s: piece 0 = linear continuation
        # below the table (s = PR - PR_0), pieces 1..m-1 = the Hermite cubics of the cells
        # (s = fraction of the cell), piece m = linear continuation above (s = PR - PR_last);
        # each piece (w0, w1, w2, w3, e0, e1, e2, e3): value = c0 + c1 s + c2 s^2 + c3 s^3
        poly = []
        for row in tab:
            pieces = [(row[0][0], row[0][2], 0.0, 0.0, row[0][1], row[0][3], 0.0, 0.0)]
            for jj in range(len(p_nodes) - 1):
                h = p_nodes[jj + 1] - p_nodes[jj]
                a, b = row[jj], row[jj + 1]
                cub = []
                for f0, f1, m0, m1 in ((a[0], b[0], a[2] * h, b[2] * h), (a[1], b[1], a[3] * h, b[3] * h)):
                    cub += [f0, m0, 3.0 * (f1 - f0) - 2.0 * m0 - m1, 2.0 * (f0 - f1) + m0 + m1]
                pieces.append(tuple(cub))
            pieces.append((row[-1][0], row[-1][2], 0.0, 0.0, row[-1][1], row[-1][3], 0.0, 0.0))
            poly.append(pieces)
        # (speed line, piece, 8 coefficients)
        object.__setattr__(self, "_poly", np.array(poly))
        object.__setattr__(self, "scale", (s_n, s_pr, s_w, s_e))
        pr_low = float(prs[0]) if self.PR_map_min_checked is None else self.PR_map_min_checked
        if not 1.0 < pr_low <= float(prs[0]):
            raise ModelRangeError(f"map {self.table}: PR_map_min_checked = {pr_low} outside "
                                  f"1..{float(prs[0])}")
        object.__setattr__(self, "_p_low", 1.0 + s_pr * (pr_low - 1.0))

    @property
    def speed_range(self):
        """Tabulated corrected speeds (relative to design) [-]."""
        return float(self._n[0]), float(self._n[-1])

    @property
    def pr_range(self):
        """Tabulated (scaled) expansion ratios [-]."""
        return float(self._p[0]), float(self._p[-1])

    @property
    def pr_range_checked(self):
        """(Scaled) expansion ratios accepted for a converged point [-] (class docstring)."""
        return self._p_low, float(self._p[-1])

    @property
    def pr_table_min(self) -> float:
        """Lowest tabulated (scaled) expansion ratio [-]."""
        return float(self._p[0])

    def below_table(self, PR) -> bool:
        """True when the (scaled) expansion ratio PR lies below the table's lowest node, on the
        accepted linear continuation (class docstring)."""
        return PR < self._p[0] - 1e-12

    def in_range(self, Np, PR, tol=1e-9):
        """True when (Np, PR) lies inside the checked range (tabulated speeds; tabulated
        pressure ratios, low edge possibly extended to PR_map_min_checked)."""
        return (self._n[0] - tol <= Np <= self._n[-1] + tol) and (self._p_low - tol <= PR <= self._p[-1] + tol)

    def lookup(self, Np, PR):
        """Scaled (Wp [kg/s K^0.5/Pa], eff [-]) at relative corrected speed Np and expansion
        ratio PR (scalar; class docstring; continued linearly beyond the table)."""
        return turbine_lookup(self._n, self._p, self._poly, Np, PR)

    @property
    def arrays(self):
        """(speed nodes, pressure-ratio nodes, polynomial pieces): the arguments of
        :func:`turbine_lookup`."""
        return self._n, self._p, self._poly

    def lookup_checked(self, Np, PR):
        """:meth:`lookup` that raises ModelRangeError outside the tabulated map."""
        self.check(Np, PR)
        return self.lookup(Np, PR)

    def check(self, Np, PR):
        """Raise ModelRangeError when (Np, PR) lies outside the checked range."""
        if not self.in_range(Np, PR):
            n0, n1 = self.speed_range
            p0, p1 = self.pr_range_checked
            raise ModelRangeError(
                f"map {self.table}: point Np = {Np:.4f}, PR = {PR:.4f} outside the checked range "
                f"Np {n0:.3f}..{n1:.3f}, PR {p0:.4f}..{p1:.4f}")


@jitable
def turbine_lookup(nn, p, poly, Np, PR):
    """Scaled (Wp [kg/s K^0.5/Pa], eff [-]) of a turbine map at (Np, PR) (scalar).

    nn (n,): speed nodes; p (m,): pressure-ratio nodes; poly (n, m + 1, 8): per speed line the
    polynomial pieces in PR (:class:`TurbineMap`): cubic Hermite along the speed lines, cubic
    Hermite across them, continued linearly beyond the table.
    """
    m = p.shape[0]
    if PR <= p[0]:
        q, s = 0, PR - p[0]
    elif PR >= p[m - 1]:
        q, s = m, PR - p[m - 1]
    else:
        q = 1
        while PR >= p[q]:   # the cell p[q-1] <= PR < p[q] (bisect_right)
            q += 1
        s = (PR - p[q - 1]) / (p[q] - p[q - 1])
    n = nn.shape[0]
    if Np <= nn[0] or Np >= nn[n - 1]:   # linear continuation in speed (one-sided edge slope)
        k0, k1 = (0, 1) if Np <= nn[0] else (n - 1, n - 2)
        c = poly[k0, q]
        w0 = c[0] + s * (c[1] + s * (c[2] + s * c[3]))
        e0 = c[4] + s * (c[5] + s * (c[6] + s * c[7]))
        c = poly[k1, q]
        w1 = c[0] + s * (c[1] + s * (c[2] + s * c[3]))
        e1 = c[4] + s * (c[5] + s * (c[6] + s * c[7]))
        u = (Np - nn[k0]) / (nn[k1] - nn[k0])
        return w0 + (w1 - w0) * u, e0 + (e1 - e0) * u
    i = 1
    while Np > nn[i]:
        i += 1
    i0, i1 = i - 1, i
    im, ip = max(i0 - 1, 0), min(i1 + 1, n - 1)
    c = poly[i0, q]
    w0 = c[0] + s * (c[1] + s * (c[2] + s * c[3]))
    e0 = c[4] + s * (c[5] + s * (c[6] + s * c[7]))
    c = poly[i1, q]
    w1 = c[0] + s * (c[1] + s * (c[2] + s * c[3]))
    e1 = c[4] + s * (c[5] + s * (c[6] + s * c[7]))
    if im == i0:
        wm, em = w0, e0
    else:
        c = poly[im, q]
        wm = c[0] + s * (c[1] + s * (c[2] + s * c[3]))
        em = c[4] + s * (c[5] + s * (c[6] + s * c[7]))
    if ip == i1:
        wp, ep = w1, e1
    else:
        c = poly[ip, q]
        wp = c[0] + s * (c[1] + s * (c[2] + s * c[3]))
        ep = c[4] + s * (c[5] + s * (c[6] + s * c[7]))
    x0, x1 = nn[i0], nn[i1]
    dx = x1 - x0
    u = (Np - x0) / dx
    u2 = u * u
    u3 = u2 * u
    h00 = 2.0 * u3 - 3.0 * u2 + 1.0
    h10 = (u3 - 2.0 * u2 + u) * dx / (x1 - nn[im])
    h01 = -2.0 * u3 + 3.0 * u2
    h11 = (u3 - u2) * dx / (nn[ip] - x0)
    return (h00 * w0 + h10 * (w1 - wm) + h01 * w1 + h11 * (wp - w0),
            h00 * e0 + h10 * (e1 - em) + h01 * e1 + h11 * (ep - e0))
