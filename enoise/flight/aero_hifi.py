"""NASA TP-1538 high-fidelity F-16 aerodynamic model with the leading-edge flap.

L. T. Nguyen et al., *Simulator study of stall/post-stall characteristics of a fighter
airplane with relaxed longitudinal static stability*, NASA TP-1538, 1979 (aerodynamic data
tables of its appendix), with the table set, names and build-up of the University of
Minnesota non-linear F-16 model (R. S. Russell, 2003, ``nlplant.c`` / ``hifi_F16_AeroData.c``),
which Stevens & Lewis (3rd ed., 2015, sect. 3.5 / App. A) also use.  Tables:
``enoise/data/f16/nasa_*.csv`` (degrees, as printed).

Build-up (angles in degrees inside the tables; dlef = 1 - lef/25 deg; da = aileron/21.5 deg,
dr = rudder/30 deg; k_c = cbar/(2 V_t), k_b = b/(2 V_t)):

    CX = CX(a,b,de) + dCX_lef dlef + k_c (CXq + dCXq_lef dlef) q
    CZ = CZ(a,b,de) + dCZ_lef dlef + k_c (CZq + dCZq_lef dlef) q
    Cm = CM(a,b,de) eta_el(de) + CZ (xcg_ref - xcg) + dCM_lef dlef
         + k_c (Cmq + dCmq_lef dlef) q + dCM(a) + dCM_ds
    CY = CY(a,b) + dCY_lef dlef + (dCY_a20 + dCY_a20_lef dlef) da + dCY_r30 dr
         + k_b [(CYr + dCYr_lef dlef) r + (CYp + dCYp_lef dlef) p]
    Cn = CN(a,b,de) + dCN_lef dlef - CY (xcg_ref - xcg) cbar/b
         + (dCN_a20 + dCN_a20_lef dlef) da + dCN_r30 dr
         + k_b [(Cnr + dCnr_lef dlef) r + (Cnp + dCnp_lef dlef) p] + dCNbeta(a) beta
    Cl = CL(a,b,de) + dCL_lef dlef + (dCL_a20 + dCL_a20_lef dlef) da + dCL_r30 dr
         + k_b [(Clr + dClr_lef dlef) r + (Clp + dClp_lef dlef) p] + dCLbeta(a) beta

with the increments dC_lef = C_lef(a,b) - C(a,b,0), dC_r30 = C_r30(a,b) - C(a,b,0),
dC_a20 = C_a20(a,b) - C(a,b,0), dC_a20_lef = C_a20_lef(a,b) - C_lef(a,b) - dC_a20
(CY: C(a,b) instead of C(a,b,0)).  These differences are formed once at load time on the
common breakpoints (exact: ALPHA2 is the first 14 points of ALPHA1).  dCM_ds = 0 as in the
Minnesota model.

Choices where the copies differ (documented, not tuned):

* pitch-rate term of CZ: TP-1538's dCZq_lef is used; the Minnesota C code multiplies
  dlef by dCZ_lef there instead (a typo in ``nlplant.c``).
* range: the LEF tables (ALPHA2) end at alpha = 45 deg.  Above 45 deg (up to 90 deg) the
  model is evaluated only with the leading-edge flap at its 25 deg limit (dlef = 0, where
  every LEF increment vanishes); otherwise ModelRangeError.

Valid range (ModelRangeError outside, no extrapolation): alpha -20..90 deg (-20..45 deg with
lef < 25 deg), beta -30..30 deg, elevator -25..25 deg, aileron -21.5..21.5 deg, rudder
-30..30 deg, lef 0..25 deg, V_t > 0.  Sign conventions: Stevens & Lewis body axes (as the
source).  Flap/gear increments from :mod:`enoise.flight.high_lift`.

A call at one flight condition (the 6-DOF integrator's) runs the look-ups and the build-up
compiled with Numba (:func:`_scalar_compiled`; a call of :func:`coefficients` about 4 us
instead of 13 us); arrays take the numpy path (:func:`_array`).  Both do the same arithmetic
in the same order (equal to the bit, tests/physics/flight/test_aero_hifi.py).
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

from numba import njit
from numba.extending import register_jitable

from ..compile_cache import register_module
from ..errors import ModelRangeError
from . import aero_lofi, geometry
from .aero_lofi import AILERON_MAX_DEG, RUDDER_MAX_DEG, _add_high_lift, _check_ranges, is_scalar_call
from .interpolation import Grid, load_table, stacked1, stacked2, stacked3

# the compiled scalar path (_scalar_compiled) keeps its code in the project's compile cache;
# it reads the build-up's constants from these modules
register_module(__file__, depends_on=(geometry.__file__, aero_lofi.__file__))

RAD2DEG = 180.0 / math.pi

ALPHA1 = (-20, -15, -10, -5, 0, 5, 10, 15, 20, 25, 30, 35, 40, 45, 50, 55, 60, 70, 80, 90)
ALPHA2 = ALPHA1[:14]
BETA1 = (-30, -25, -20, -15, -10, -8, -6, -4, -2, 0, 2, 4, 6, 8, 10, 15, 20, 25, 30)
DH1 = (-25, -10, 0, 10, 25)
DH2 = (-25, 0, 25)

ALPHA1_GRID = Grid.from_points("alpha_deg", ALPHA1)
ALPHA2_GRID = Grid.from_points("alpha_deg", ALPHA2)
BETA1_GRID = Grid.from_points("beta_deg", BETA1)
DH1_GRID = Grid.from_points("elevator_deg", DH1)
DH2_GRID = Grid.from_points("elevator_deg", DH2)
LEF_MAX_DEG = 25.0
ALPHA_LEF_MAX_DEG = 45.0



class _Tables:
    """Raw tables (as in the files) and the stacks used by the model."""

    def __init__(self):
        g3a = (ALPHA1_GRID, BETA1_GRID, DH1_GRID)
        g3b = (ALPHA1_GRID, BETA1_GRID, DH2_GRID)
        g2a = (ALPHA1_GRID, BETA1_GRID)
        g2b = (ALPHA2_GRID, BETA1_GRID)
        raw = {}
        for n in ("cx", "cz", "cm"):
            raw[n] = load_table(f"nasa_{n}.csv", g3a)
        for n in ("cn", "cl"):
            raw[n] = load_table(f"nasa_{n}.csv", g3b)
        raw["cy"] = load_table("nasa_cy.csv", g2a)
        for c in ("x", "z", "m", "y", "n", "l"):
            raw[f"c{c}_lef"] = load_table(f"nasa_c{c}_lef.csv", g2b)
        for c in ("y", "n", "l"):
            raw[f"c{c}_r30"] = load_table(f"nasa_c{c}_r30.csv", g2a)
            raw[f"c{c}_a20"] = load_table(f"nasa_c{c}_a20.csv", g2a)
            raw[f"c{c}_a20_lef"] = load_table(f"nasa_c{c}_a20_lef.csv", g2b)
        raw["damp"] = load_table("nasa_damp.csv", (ALPHA1_GRID, Grid.from_points("i", range(9))))
        raw["damp_lef"] = load_table("nasa_damp_lef.csv",
                                     (ALPHA2_GRID, Grid.from_points("i", range(9))))
        raw["other"] = load_table("nasa_other.csv", (ALPHA1_GRID, Grid.from_points("i", range(3))))
        raw["eta_el"] = load_table("nasa_eta_el.csv", (DH1_GRID,))
        self.raw = raw

        v = {k: t.values for k, t in raw.items()}
        i0a = DH1.index(0)
        i0b = DH2.index(0)
        n2 = len(ALPHA2)
        cx0, cz0, cm0 = (v[n][:, :, i0a] for n in ("cx", "cz", "cm"))
        cn0, cl0 = v["cn"][:, :, i0b], v["cl"][:, :, i0b]
        cy = v["cy"]
        d_r30 = (v["cy_r30"] - cy, v["cn_r30"] - cn0, v["cl_r30"] - cl0)
        d_a20 = (v["cy_a20"] - cy, v["cn_a20"] - cn0, v["cl_a20"] - cl0)
        a1b = np.stack((cy,) + d_r30 + d_a20, axis=-1)
        d_lef = (v["cx_lef"] - cx0[:n2], v["cz_lef"] - cz0[:n2], v["cm_lef"] - cm0[:n2],
                 v["cy_lef"] - cy[:n2], v["cn_lef"] - cn0[:n2], v["cl_lef"] - cl0[:n2])
        d_a20_lef = (v["cy_a20_lef"] - v["cy_lef"] - d_a20[0][:n2],
                     v["cn_a20_lef"] - v["cn_lef"] - d_a20[1][:n2],
                     v["cl_a20_lef"] - v["cl_lef"] - d_a20[2][:n2])
        a2b = np.stack(d_lef + d_a20_lef, axis=-1)
        dh1 = np.stack((v["cx"], v["cz"], v["cm"]), axis=-1)
        dh2 = np.stack((v["cn"], v["cl"]), axis=-1)
        a1 = np.concatenate((v["damp"], v["other"]), axis=-1)  # 9 damping + 3 other
        a2 = v["damp_lef"]
        # alpha1 and LEF (alpha2) stacks side by side on the first 14 alpha rows: one look-up
        # for both when alpha lies in a cell of ALPHA2 (below 45 deg; same arithmetic)
        a12b = np.concatenate((a1b[:n2], a2b), axis=-1)
        a12 = np.concatenate((a1[:n2], a2), axis=-1)
        self.stacks = {}
        for name, arr in (("a1b", a1b), ("a2b", a2b), ("dh1", dh1), ("dh2", dh2),
                          ("a1", a1), ("a2", a2), ("eta", v["eta_el"][:, None]),
                          ("a12b", a12b), ("a12", a12)):
            arr = np.ascontiguousarray(arr)
            arr.setflags(write=False)
            self.stacks[name] = (arr, arr.tolist())
        st = self.stacks
        #: breakpoints and stacks in the order of _scalar_compiled's arguments
        self.compiled = (tuple(np.asarray(g, dtype=float) for g in (ALPHA1, ALPHA2, BETA1, DH1, DH2))
                         + tuple(st[n][0] for n in ("dh1", "dh2", "eta", "a12b", "a12", "a1b",
                                                    "a1", "a2b", "a2")))


@lru_cache(maxsize=1)
def tables() -> _Tables:
    """Tables loaded once (module-level cache)."""
    return _Tables()


def _check_controls(da, dr, lef, V_t, scalar):
    """Aileron, rudder and V_t as the low-fidelity model checks them, plus the LEF range."""
    _check_ranges(da, dr, V_t, scalar)
    if scalar:
        if not (-1e-9 <= lef <= LEF_MAX_DEG + 1e-9):
            raise ModelRangeError(f"lef = {lef:g} deg outside 0..{LEF_MAX_DEG} deg")
    elif not np.all((lef >= -1e-9) & (lef <= LEF_MAX_DEG + 1e-9)):
        raise ModelRangeError(f"lef outside 0..{LEF_MAX_DEG} deg")


@register_jitable
def _build_up(cx, cz, cm, eta, cn, cl, cy, dcy_r, dcn_r, dcl_r, dcy_a, dcn_a, dcl_a,
              cxq, cyr, cyp, czq, clr, clp, cmq, cnr, cnp, dcnb, dclb, dcm,
              dcx_l, dcz_l, dcm_l, dcy_l, dcn_l, dcl_l, dcy_al, dcn_al, dcl_al,
              dcxq_l, dcyr_l, dcyp_l, dczq_l, dclr_l, dclp_l, dcmq_l, dcnr_l, dcnp_l,
              dlef, da, dr, bd, p, q, r, V_t, xcg):
    """The TP-1538 / University of Minnesota coefficient build-up from the interpolated table
    values (scalars or arrays alike): LEF increments weighted by dlef = 1 - lef/25 deg, damping
    terms scaled by cbar / 2V and b / 2V, aileron and rudder normalised by their limits, and the
    moment transfer to the c.g. (xcg_ref - xcg)."""
    dail = da / AILERON_MAX_DEG
    drud = dr / RUDDER_MAX_DEG
    tvt = 0.5 / V_t
    kc = geometry.cbar * tvt
    kb = geometry.b * tvt
    dx = geometry.xcg_ref - xcg
    CX = cx + dcx_l * dlef + kc * (cxq + dcxq_l * dlef) * q
    CZ = cz + dcz_l * dlef + kc * (czq + dczq_l * dlef) * q
    Cm = cm * eta + CZ * dx + dcm_l * dlef + kc * (cmq + dcmq_l * dlef) * q + dcm
    CY = (cy + dcy_l * dlef + (dcy_a + dcy_al * dlef) * dail + dcy_r * drud
          + kb * ((cyr + dcyr_l * dlef) * r + (cyp + dcyp_l * dlef) * p))
    Cn = (cn + dcn_l * dlef - CY * dx * geometry.cbar / geometry.b
          + (dcn_a + dcn_al * dlef) * dail + dcn_r * drud
          + kb * ((cnr + dcnr_l * dlef) * r + (cnp + dcnp_l * dlef) * p) + dcnb * bd)
    Cl = (cl + dcl_l * dlef + (dcl_a + dcl_al * dlef) * dail + dcl_r * drud
          + kb * ((clr + dclr_l * dlef) * r + (clp + dclp_l * dlef) * p) + dclb * bd)
    return CX, CY, CZ, Cl, Cm, Cn

def _scalar(alpha, beta, elevator, aileron, rudder, p, q, r, V_t, lef, xcg):
    """The coefficients at one flight condition (Python floats): the compiled look-up and
    build-up (:func:`_scalar_compiled`); a condition outside the tables raises the
    ModelRangeError that names it (:func:`_raise_range_error`)."""
    out = _scalar_compiled(alpha * RAD2DEG, beta * RAD2DEG, elevator * RAD2DEG,
                           aileron * RAD2DEG, rudder * RAD2DEG, p, q, r, V_t, lef * RAD2DEG,
                           xcg, *tables().compiled)
    if out[0]:
        _raise_range_error(alpha * RAD2DEG, beta * RAD2DEG, elevator * RAD2DEG,
                           aileron * RAD2DEG, rudder * RAD2DEG, V_t, lef * RAD2DEG)
    return out[1:]


def _raise_range_error(a, bd, de, da, dr, V_t, lef_deg):
    """The ModelRangeError of a flight condition outside the tables (angles in degrees)."""
    _check_controls(da, dr, lef_deg, V_t, True)
    ALPHA1_GRID.locate(a, "alpha [deg]")
    BETA1_GRID.locate(bd, "beta [deg]")
    DH1_GRID.locate(de, "elevator [deg]")
    raise ModelRangeError(
        f"alpha = {a:g} deg > 45 deg needs lef = 25 deg (LEF tables end at 45 deg), "
        f"got lef = {lef_deg:g} deg")


@njit(cache=True, fastmath=False)
def _locate(points, x):
    """(cell index, fraction) of x in increasing breakpoints, index -1 outside them (the
    arithmetic of :meth:`~enoise.flight.interpolation.Grid.locate`)."""
    n = points.size
    if not (points[0] <= x <= points[n - 1]):
        return -1, 0.0
    i = np.searchsorted(points, x, side="right") - 1
    if i > n - 2:
        i = n - 2
    return i, (x - points[i]) / (points[i + 1] - points[i])


@njit(cache=True, fastmath=False, inline="always")
def _lookup1(values, i, s, c):
    """Component c of a linear look-up in a stack (n, K) (interpolation.stacked1's order)."""
    a = values[i, c]
    return a + s * (values[i + 1, c] - a)


@njit(cache=True, fastmath=False, inline="always")
def _lookup2(values, i, s, j, t, c):
    """Component c of a bilinear look-up in a stack (n, m, K) (interpolation.stacked2's order)."""
    p00, p01 = values[i, j, c], values[i, j + 1, c]
    p10, p11 = values[i + 1, j, c], values[i + 1, j + 1, c]
    v0 = p00 + t * (p01 - p00)
    v1 = p10 + t * (p11 - p10)
    return v0 + s * (v1 - v0)


@njit(cache=True, fastmath=False, inline="always")
def _lookup3(values, i, s, j, t, k, u, c):
    """Component c of a trilinear look-up in a stack (n, m, l, K) (interpolation.stacked3's
    order)."""
    wa = values[i, j, k, c] + u * (values[i, j, k + 1, c] - values[i, j, k, c])
    pa = wa + t * ((values[i, j + 1, k, c] + u * (values[i, j + 1, k + 1, c]
                                                  - values[i, j + 1, k, c])) - wa)
    wb = values[i + 1, j, k, c] + u * (values[i + 1, j, k + 1, c] - values[i + 1, j, k, c])
    pb = wb + t * ((values[i + 1, j + 1, k, c] + u * (values[i + 1, j + 1, k + 1, c]
                                                      - values[i + 1, j + 1, k, c])) - wb)
    return pa + s * (pb - pa)


@njit(cache=True, fastmath=False)
def _scalar_compiled(a, bd, de, da, dr, p, q, r, V_t, lef_deg, xcg, alpha1, alpha2, beta1, dh1,
                     dh2, t_dh1, t_dh2, t_eta, t_a12b, t_a12, t_a1b, t_a1, t_a2b, t_a2):
    """(status, CX, CY, CZ, Cl, Cm, Cn) at one condition, angles in degrees: status 0, or 1
    where a value lies outside the tables (the coefficients are then 0).  The look-ups and
    the build-up (:func:`_build_up`) of the module docstring."""
    bad = (1, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    if (not abs(da) <= AILERON_MAX_DEG or not abs(dr) <= RUDDER_MAX_DEG or not V_t > 0.0
            or not (-1e-9 <= lef_deg <= LEF_MAX_DEG + 1e-9)):
        return bad
    dlef = 1.0 - lef_deg / LEF_MAX_DEG
    i, s = _locate(alpha1, a)
    j, t = _locate(beta1, bd)
    k1, u1 = _locate(dh1, de)
    k2, u2 = _locate(dh2, de)
    if i < 0 or j < 0 or k1 < 0 or k2 < 0:
        return bad
    cx = _lookup3(t_dh1, i, s, j, t, k1, u1, 0)
    cz = _lookup3(t_dh1, i, s, j, t, k1, u1, 1)
    cm = _lookup3(t_dh1, i, s, j, t, k1, u1, 2)
    cn = _lookup3(t_dh2, i, s, j, t, k2, u2, 0)
    cl = _lookup3(t_dh2, i, s, j, t, k2, u2, 1)
    eta = _lookup1(t_eta, k1, u1, 0)
    v2 = np.zeros(16)
    v1 = np.zeros(21)
    if i < alpha2.size - 1:
        # alpha in a cell of ALPHA2 (the alpha2 cell is the alpha1 cell): combined stacks
        for c in range(16):
            v2[c] = _lookup2(t_a12b, i, s, j, t, c)
        for c in range(21):
            v1[c] = _lookup1(t_a12, i, s, c)
    else:
        for c in range(7):
            v2[c] = _lookup2(t_a1b, i, s, j, t, c)
        for c in range(12):
            v1[c] = _lookup1(t_a1, i, s, c)
        if a <= ALPHA_LEF_MAX_DEG:
            i2, s2 = _locate(alpha2, a)
            for c in range(9):
                v2[7 + c] = _lookup2(t_a2b, i2, s2, j, t, c)
                v1[12 + c] = _lookup1(t_a2, i2, s2, c)
        elif abs(dlef) > 1e-9:
            return bad
    CX, CY, CZ, Cl, Cm, Cn = _build_up(
        cx, cz, cm, eta, cn, cl, v2[0], v2[1], v2[2], v2[3], v2[4], v2[5], v2[6],
        v1[0], v1[1], v1[2], v1[3], v1[4], v1[5], v1[6], v1[7], v1[8], v1[9], v1[10], v1[11],
        v2[7], v2[8], v2[9], v2[10], v2[11], v2[12], v2[13], v2[14], v2[15],
        v1[12], v1[13], v1[14], v1[15], v1[16], v1[17], v1[18], v1[19], v1[20],
        dlef, da, dr, bd, p, q, r, V_t, xcg)
    return 0, CX, CY, CZ, Cl, Cm, Cn


def _array(alpha, beta, elevator, aileron, rudder, p, q, r, V_t, lef, xcg):
    st = tables().stacks
    a = alpha * RAD2DEG
    bd = beta * RAD2DEG
    de = elevator * RAD2DEG
    da = aileron * RAD2DEG
    dr = rudder * RAD2DEG
    lef_deg = lef * RAD2DEG
    _check_controls(da, dr, lef_deg, V_t, False)
    dlef = 1.0 - lef_deg / LEF_MAX_DEG
    la1 = ALPHA1_GRID.locate(a, "alpha [deg]")
    lb = BETA1_GRID.locate(bd, "beta [deg]")
    ld1 = DH1_GRID.locate(de, "elevator [deg]")
    ld2 = DH2_GRID.locate(de, "elevator [deg]")
    high = a > ALPHA_LEF_MAX_DEG
    if np.any(high & (np.abs(dlef) > 1e-9)):
        raise ModelRangeError("alpha > 45 deg needs lef = 25 deg (LEF tables end at 45 deg)")
    la2 = ALPHA2_GRID.locate(np.minimum(a, ALPHA_LEF_MAX_DEG), "alpha [deg]")
    lefmask = np.where(high, 0.0, 1.0)
    v3a = stacked3(*st["dh1"], la1, lb, ld1)
    v3b = stacked3(*st["dh2"], la1, lb, ld2)
    v2a = stacked2(*st["a1b"], la1, lb)
    v1a = stacked1(*st["a1"], la1)
    v2b = stacked2(*st["a2b"], la2, lb) * lefmask[..., None]
    v1b = stacked1(*st["a2"], la2) * lefmask[..., None]
    eta = stacked1(*st["eta"], ld1)[..., 0]
    cx, cz, cm = (v3a[..., k] for k in range(3))
    cn, cl = v3b[..., 0], v3b[..., 1]
    cy, dcy_r, dcn_r, dcl_r, dcy_a, dcn_a, dcl_a = (v2a[..., k] for k in range(7))
    cxq, cyr, cyp, czq, clr, clp, cmq, cnr, cnp, dcnb, dclb, dcm = (v1a[..., k] for k in range(12))
    dcx_l, dcz_l, dcm_l, dcy_l, dcn_l, dcl_l, dcy_al, dcn_al, dcl_al = (v2b[..., k] for k in range(9))
    (dcxq_l, dcyr_l, dcyp_l, dczq_l, dclr_l, dclp_l,
     dcmq_l, dcnr_l, dcnp_l) = (v1b[..., k] for k in range(9))
    return _build_up(cx, cz, cm, eta, cn, cl, cy, dcy_r, dcn_r, dcl_r, dcy_a, dcn_a, dcl_a,
                     cxq, cyr, cyp, czq, clr, clp, cmq, cnr, cnp, dcnb, dclb, dcm,
                     dcx_l, dcz_l, dcm_l, dcy_l, dcn_l, dcl_l, dcy_al, dcn_al, dcl_al,
                     dcxq_l, dcyr_l, dcyp_l, dczq_l, dclr_l, dclp_l, dcmq_l, dcnr_l, dcnp_l,
                     dlef, da, dr, bd, p, q, r, V_t, xcg)


def coefficients(alpha, beta, elevator, aileron, rudder, p, q, r, V_t, lef=0.0, flap=0.0,
                 gear=0.0, xcg=geometry.xcg_ref):
    """Body-axis (CX, CY, CZ, Cl, Cm, Cn) of the NASA TP-1538 model (module docstring).

    Parameters
    ----------
    alpha, beta : float or array
        Angle of attack and sideslip [rad]; alpha -20..90 deg (-20..45 deg unless
        lef = 25 deg), beta -30..30 deg.
    elevator, aileron, rudder : float or array
        Deflections [rad]: +-25, +-21.5, +-30 deg (Stevens & Lewis signs).
    p, q, r : float or array
        Body rates [rad/s].
    V_t : float or array
        True airspeed [m/s], > 0.
    lef : float or array
        Leading-edge flap deflection [rad], 0..25 deg (see :mod:`.leading_edge_flap`).
    flap, gear : float or array
        Trailing-edge flap [rad] (0..20 deg) and gear position 0..1 (:mod:`.high_lift`).
    xcg : float or array
        Centre of gravity [fraction of cbar]; data reference 0.35.

    Returns
    -------
    tuple of 6 floats or arrays: CX, CY, CZ, Cl, Cm, Cn.

    References
    ----------
    NASA TP-1538 (1979) appendix tables; Minnesota F-16 model (Russell 2003) build-up.
    """
    args = (alpha, beta, elevator, aileron, rudder, p, q, r, V_t, lef, xcg)
    if is_scalar_call(args) and is_scalar_call((flap, gear)):
        out = _scalar(*(float(v) for v in args))
        flap = float(flap)
        gear = float(gear)
    else:
        bc = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in args))
        out = _array(*bc)
    return _add_high_lift(out, alpha, flap, gear)
