"""NASA TP-1538 high-fidelity F-16 aerodynamics (enoise.flight.aero_hifi)."""

import math

import numpy as np
import pytest
from scipy.interpolate import RegularGridInterpolator

from enoise.errors import ModelRangeError
from enoise.flight import aero_hifi, aero_lofi, geometry

D = math.pi / 180.0


def test_breakpoints_are_tp1538_grids():
    """ALPHA1 20, ALPHA2 14, BETA1 19, DH1 5, DH2 3 points (TP-1538 / Minnesota grids)."""
    assert len(aero_hifi.ALPHA1) == 20 and aero_hifi.ALPHA1[0] == -20 and aero_hifi.ALPHA1[-1] == 90
    assert len(aero_hifi.ALPHA2) == 14 and aero_hifi.ALPHA2[-1] == 45
    assert len(aero_hifi.BETA1) == 19 and aero_hifi.BETA1[5] == -8
    assert aero_hifi.DH1 == (-25, -10, 0, 10, 25) and aero_hifi.DH2 == (-25, 0, 25)
    raw = aero_hifi.tables().raw
    multi = {"damp": 9, "damp_lef": 9, "other": 3}
    n_tables = sum(multi.get(k, 1) for k in raw)
    assert n_tables == 43  # + dCm_ds = 0 (Minnesota) -> the 44 coefficient tables
    for k, n in multi.items():
        assert raw[k].values.shape[1] == n


def test_table_cells_equal_sources():
    """Cells read back equal the public copies (exact): values typed from
    johnviljoen/Nguyen_F_16_6DoF_model CSVs (Cx_dh_0, Cm_dh_pos25, Cn_dh_pos25, Cl_a20_lef, Cnr,
    eta_el) and
    from RagnarDa/F-16Demo F16AeroData.h (the other tables)."""
    raw = aero_hifi.tables().raw
    cells = [
        ("cx", (-20, -30, 0), -0.1072), ("cx", (90, 30, 0), 0.082), ("cx", (10, 0, 0), 0.049),
        ("cm", (0, 0, 25), -0.2527), ("cm", (-20, -30, 25), -0.0818), ("cm", (90, 30, 25), -0.5634),
        ("cn", (-20, -30, 25), -0.0479), ("cn", (45, 0, 25), -0.0064), ("cn", (90, 30, 25), -0.0101),
        ("cl_a20_lef", (-20, -30), -0.0522), ("cl_a20_lef", (45, 30), -0.0599),
        ("cz", (-20, -30, -25), 1.194), ("cy", (-20, -30), 0.3768), ("cn", (-20, -30, -25), -0.0596),
        ("cl", (-20, -30, -25), 0.0045), ("cx_lef", (10, 0), 0.0099), ("cz_lef", (10, 0), -0.774),
        ("cm_lef", (10, 0), -0.0016), ("cn_r30", (90, 30), -0.0172), ("cy_a20", (0, 0), 0.0197),
        ("cn_a20_lef", (45, 30), -0.0245), ("eta_el", (25,), 0.95), ("eta_el", (10,), 1.0),
    ]
    for name, x, ref in cells:
        assert raw[name].cell(*x) == ref, (name, x)
    damp = raw["damp"].values
    assert damp[3, 7] == -0.461 and damp[19, 7] == -0.131  # Cnr, see file header on the commas
    assert damp[13, 2] == -2.27  # CYp at 45 deg, the same value as Stevens & Lewis' table
    assert raw["damp_lef"].values[0, 3] == 15.1  # dCZq_lef at -20 deg
    assert raw["other"].values[-1, 2] == 0.06  # dCm at 90 deg


def test_buildup_at_breakpoints():
    """At a breakpoint (alpha 10, beta 0, elevator 0, no rates, xcg = 0.35) the build-up reduces
    to table values: lef = 25 deg -> CX = CX(10,0,0) = 0.049; lef = 0 -> CX = CX_lef(10,0) =
    0.0099, CZ = CZ_lef = -0.774, Cm = CM_lef(10,0) + dCm(10) = -0.0016 + 0.02 (exact, 1e-12)."""
    c25 = aero_hifi.coefficients(10 * D, 0, 0, 0, 0, 0, 0, 0, 100.0, 25 * D)
    c0 = aero_hifi.coefficients(10 * D, 0, 0, 0, 0, 0, 0, 0, 100.0, 0.0)
    assert c25[0] == pytest.approx(0.049, abs=1e-12)
    assert c0[0] == pytest.approx(0.0099, abs=1e-12)
    assert c0[2] == pytest.approx(-0.774, abs=1e-12)
    assert c0[4] == pytest.approx(-0.0016 + 0.02, abs=1e-12)


def _independent(alpha, beta, de, da, dr, p, q, r, V, lef, xcg):
    """Independent evaluation of the module-docstring build-up: scipy RegularGridInterpolator
    on the raw tables, increments formed at run time (not from the precomputed stacks)."""
    raw = aero_hifi.tables().raw

    def f(name, *x):
        t = raw[name]
        rgi = RegularGridInterpolator([np.array(g.points) for g in t.grids], t.values)
        return float(rgi(np.array(x, dtype=float))[0])

    a, b, e = alpha / D, beta / D, de / D
    dlef = 1 - lef / D / 25
    damp = [f("damp", a, k) for k in range(9)]
    dl = [f("damp_lef", a, k) for k in range(9)]
    oth = [f("other", a, k) for k in range(3)]
    kc, kb = geometry.cbar / (2 * V), geometry.b / (2 * V)
    cy0 = f("cy", a, b)
    cn0, cl0 = f("cn", a, b, 0), f("cl", a, b, 0)
    d = {
        "x": f("cx_lef", a, b) - f("cx", a, b, 0), "z": f("cz_lef", a, b) - f("cz", a, b, 0),
        "m": f("cm_lef", a, b) - f("cm", a, b, 0), "y": f("cy_lef", a, b) - cy0,
        "n": f("cn_lef", a, b) - cn0, "l": f("cl_lef", a, b) - cl0,
    }
    ya, na, la = f("cy_a20", a, b) - cy0, f("cn_a20", a, b) - cn0, f("cl_a20", a, b) - cl0
    yal = f("cy_a20_lef", a, b) - f("cy_lef", a, b) - ya
    nal = f("cn_a20_lef", a, b) - f("cn_lef", a, b) - na
    lal = f("cl_a20_lef", a, b) - f("cl_lef", a, b) - la
    dail, drud, dx = da / D / 21.5, dr / D / 30, 0.35 - xcg
    CX = f("cx", a, b, e) + d["x"] * dlef + kc * (damp[0] + dl[0] * dlef) * q
    CZ = f("cz", a, b, e) + d["z"] * dlef + kc * (damp[3] + dl[3] * dlef) * q
    Cm = (f("cm", a, b, e) * f("eta_el", e) + CZ * dx + d["m"] * dlef
          + kc * (damp[6] + dl[6] * dlef) * q + oth[2])
    CY = (cy0 + d["y"] * dlef + (ya + yal * dlef) * dail + (f("cy_r30", a, b) - cy0) * drud
          + kb * ((damp[1] + dl[1] * dlef) * r + (damp[2] + dl[2] * dlef) * p))
    Cn = (f("cn", a, b, e) + d["n"] * dlef - CY * dx * geometry.cbar / geometry.b
          + (na + nal * dlef) * dail + (f("cn_r30", a, b) - cn0) * drud
          + kb * ((damp[7] + dl[7] * dlef) * r + (damp[8] + dl[8] * dlef) * p) + oth[0] * b)
    Cl = (f("cl", a, b, e) + d["l"] * dlef + (la + lal * dlef) * dail
          + (f("cl_r30", a, b) - cl0) * drud
          + kb * ((damp[4] + dl[4] * dlef) * r + (damp[5] + dl[5] * dlef) * p) + oth[1] * b)
    return CX, CY, CZ, Cl, Cm, Cn


def test_against_independent_evaluation():
    """Scalar and vectorised model equal an independent scipy-based evaluation of the same
    TP-1538 build-up at 12 random off-grid states (abs 1e-12)."""
    rng = np.random.default_rng(7)
    states = []
    for _ in range(12):
        states.append((rng.uniform(-19, 44) * D, rng.uniform(-29, 29) * D, rng.uniform(-25, 25) * D,
                       rng.uniform(-21, 21) * D, rng.uniform(-30, 30) * D, rng.uniform(-1, 1),
                       rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(60, 250),
                       rng.uniform(0, 25) * D, rng.uniform(0.25, 0.40)))
    cols = [np.array(c) for c in zip(*states)]
    vec = aero_hifi.coefficients(*cols[:10], 0.0, 0.0, cols[10])
    for n, s in enumerate(states):
        ref = _independent(*s)
        sc = aero_hifi.coefficients(*s[:10], 0.0, 0.0, s[10])
        for k in range(6):
            assert sc[k] == pytest.approx(ref[k], abs=1e-12), (n, k)
            assert vec[k][n] == pytest.approx(ref[k], abs=1e-12), (n, k)


def test_hifi_and_lofi_agree_in_trend():
    """Both models describe the same aircraft (trend check, not a reference value): with the
    hifi LEF on its schedule (qbar/ps = 0.05), the lift-curve slopes over 0..10 deg agree
    within 10 %; at a forward c.g. (0.25 cbar) Cm falls with alpha (static stability) and
    with elevator (trailing edge down) in both."""
    from enoise.flight.leading_edge_flap import lef_steady_state

    a = np.array([0.0, 10.0]) * D
    z = np.zeros(2)
    scheduled = lef_steady_state(a, 0.05e5 + z, 1e5 + z)
    slopes, cma, cmde = [], [], []
    for mod, kw in ((aero_hifi, {"lef": scheduled}), (aero_lofi, {})):
        c = mod.coefficients(a, z, z, z, z, z, z, z, 150.0 + z, xcg=0.25 + z, **kw)
        CL, _ = aero_lofi.lift_drag(c[0], c[2], a)
        slopes.append((CL[1] - CL[0]) / (a[1] - a[0]))
        cma.append(c[4][1] - c[4][0])
        e = mod.coefficients(a[:1], z[:1], np.array([5 * D]), z[:1], z[:1], z[:1], z[:1], z[:1],
                             150.0 + z[:1], xcg=0.25 + z[:1], **{k: v[:1] for k, v in kw.items()})
        cmde.append(e[4][0] - c[4][0])
    assert abs(slopes[0] - slopes[1]) / slopes[1] < 0.10, slopes
    assert all(x < 0 for x in cma), cma
    assert all(x < 0 for x in cmde), cmde


def test_lef_improves_lift_to_drag_at_high_alpha():
    """TP-1538's reason for the scheduled LEF: at alpha = 20 deg the flap at 25 deg gives a
    higher L/D than retracted (trend; the build-up sign is thereby checked)."""
    ld = []
    for lef in (0.0, 25 * D):
        c = aero_hifi.coefficients(20 * D, 0, 0, 0, 0, 0, 0, 0, 100.0, lef)
        CL, CD = aero_lofi.lift_drag(c[0], c[2], 20 * D)
        ld.append(CL / CD)
    assert ld[1] > ld[0]


def test_ranges():
    """ModelRangeError outside the tables; alpha 45..90 deg only with lef = 25 deg."""
    ok = dict(alpha=5 * D, beta=0.0, elevator=0.0, aileron=0.0, rudder=0.0, p=0.0, q=0.0, r=0.0,
              V_t=100.0, lef=10 * D)
    aero_hifi.coefficients(**dict(ok, alpha=60 * D, lef=25 * D))
    for key, bad in (("alpha", 50 * D), ("alpha", 91 * D), ("alpha", -21 * D), ("beta", 31 * D),
                     ("elevator", -26 * D), ("aileron", 22 * D), ("rudder", 31 * D),
                     ("lef", 26 * D), ("lef", -1 * D), ("V_t", -1.0)):
        kw = dict(ok, **{key: bad})
        with pytest.raises(ModelRangeError):
            aero_hifi.coefficients(**kw)
        with pytest.raises(ModelRangeError):
            aero_hifi.coefficients(**{k: np.array([v]) for k, v in kw.items()})


def test_scalar_path_equals_vectorised_path_exactly():
    """The scalar path (compiled; combined alpha1/alpha2 stacks below 45 deg, separate at and
    above 45 deg) equals the vectorised path (separate stacks) - the same per-component arithmetic, so
    to 1e-14 relative (bit-identical here) - at alpha -20..90 deg including the breakpoints
    40, 45, 50 deg (lef 25 deg from 45 deg up)."""
    alphas = np.concatenate((np.linspace(-20.0, 90.0, 67), [40.0, 45.0, 50.0])) * D
    n = alphas.size
    lef = np.where(alphas >= 45.0 * D - 1e-12, 25.0 * D, 7.0 * D)
    args = (alphas, np.full(n, 3.0 * D), np.full(n, -4.0 * D), np.full(n, 2.0 * D),
            np.full(n, -5.0 * D), np.full(n, 0.1), np.full(n, 0.05), np.full(n, -0.02),
            np.full(n, 120.0), lef)
    vec = aero_hifi.coefficients(*args, 0.0, 0.0, 0.3)
    for i in range(n):
        sc = aero_hifi.coefficients(*(float(c[i]) for c in args), 0.0, 0.0, 0.3)
        ref = tuple(float(v[i]) for v in vec)
        assert sc == pytest.approx(ref, rel=1e-14, abs=1e-16), math.degrees(alphas[i])
