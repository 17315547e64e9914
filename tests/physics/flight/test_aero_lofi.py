"""Stevens & Lewis low-fidelity F-16 aerodynamics (enoise.flight.aero_lofi)."""

import math

import numpy as np
import pytest

from enoise.errors import ModelRangeError
from enoise.flight import aero_lofi, geometry, thrust_table
from enoise.flight.geometry import FOOT, POUND_FORCE
from enoise.flight.interpolation import Grid

D = math.pi / 180.0

# --- Stevens & Lewis state equations (book's subroutine F and ADC, 2nd ed. Fig. 3.5-2), in the
# book's units (ft, slug, lbf, rad), written from the book's equations to check our aero and
# engine tables against the published check case; only coefficients and thrust come from enoise.

AXX, AYY, AZZ, AXZ = 9496.0, 55814.0, 63100.0, 982.0
WEIGHT, GD = 20490.446, 32.17
MASS = WEIGHT / GD
S, B, CBAR, HX = 300.0, 30.0, 11.32, 160.0


def adc(vt, alt):
    """Book's ADC: Mach and dynamic pressure [lbf/ft^2] from VT [ft/s] and ALT [ft]."""
    tfac = 1.0 - 0.703e-5 * alt
    t = 390.0 if alt >= 35000.0 else 519.0 * tfac
    rho = 2.377e-3 * tfac**4.14
    return vt / math.sqrt(1.4 * 1716.3 * t), 0.5 * rho * vt * vt


def state_derivative(x, u, xcg):
    """xdot of the book's 13-state model; x, u as in the book (VT ft/s, angles rad,
    ALT ft, POW %; u = throttle, elevator, aileron, rudder in deg)."""
    vt, alpha, beta, phi, theta, psi, p, q, r, _, _, alt, pow_ = x
    thtl, el, ail, rdr = u
    amach, qbar = adc(vt, alt)
    cpow = thrust_table.throttle_gearing(thtl)
    pow_dot = thrust_table.power_rate(pow_, cpow)
    t = thrust_table.thrust(pow_, alt * FOOT, amach) / POUND_FORCE
    d = math.pi / 180.0
    cxt, cyt, czt, clt, cmt, cnt = aero_lofi.coefficients(
        alpha, beta, el * d, ail * d, rdr * d, p, q, r, vt * FOOT, 0.0, 0.0, 0.0, xcg)
    cbta = math.cos(beta)
    U = vt * math.cos(alpha) * cbta
    V = vt * math.sin(beta)
    W = vt * math.sin(alpha) * cbta
    sth, cth = math.sin(theta), math.cos(theta)
    sph, cph = math.sin(phi), math.cos(phi)
    spsi, cpsi = math.sin(psi), math.cos(psi)
    qs = qbar * S
    qsb = qs * B
    rmqs = qs / MASS
    gcth = GD * cth
    qsph = q * sph
    udot = r * V - q * W - GD * sth + (qs * cxt + t) / MASS
    vdot = p * W - r * U + gcth * sph + rmqs * cyt
    wdot = q * U - p * V + gcth * cph + rmqs * czt
    dum = U * U + W * W
    xd = [0.0] * 13
    xd[0] = (U * udot + V * vdot + W * wdot) / vt
    xd[1] = (U * wdot - W * udot) / dum
    xd[2] = (vt * vdot - V * xd[0]) * cbta / dum
    xd[3] = p + (sth / cth) * (qsph + r * cph)
    xd[4] = q * cph - r * sph
    xd[5] = (qsph + r * cph) / cth
    roll, pitch, yaw = qsb * clt, qs * CBAR * cmt, qsb * cnt
    axzs = AXZ**2
    xpq = AXZ * (AXX - AYY + AZZ)
    gam = AXX * AZZ - axzs
    xqr = AZZ * (AZZ - AYY) + axzs
    zpq = (AXX - AYY) * AXX + axzs
    ypr = AZZ - AXX
    xd[6] = (xpq * p * q - xqr * q * r + AZZ * roll + AXZ * (yaw + q * HX)) / gam
    xd[7] = (ypr * p * r - AXZ * (p * p - r * r) + pitch - r * HX) / AYY
    xd[8] = (zpq * p * q - xpq * q * r + AXZ * roll + AXX * (yaw + q * HX)) / gam
    t1, t2, t3 = sph * cpsi, cph * sth, sph * spsi
    s1, s2 = cth * cpsi, cth * spsi
    s3 = t1 * sth - cph * spsi
    s4 = t3 * sth + cph * cpsi
    s5 = sph * cth
    s6 = t2 * cpsi + t3
    s7 = t2 * spsi - t1
    s8 = cph * cth
    xd[9] = U * s1 + V * s3 + W * s6
    xd[10] = U * s2 + V * s4 + W * s7
    xd[11] = U * sth - V * s5 - W * s8
    xd[12] = pow_dot
    return xd


def test_table_cells_equal_source():
    """Cells read back from the CSVs equal the book's values as printed in the independent
    Julia transcription AlexS12/FlightMechanicsSimulator.jl src/f16/aero.jl (exact)."""
    t = aero_lofi.tables()
    # (table, alpha_deg, second axis value) -> value (Julia arrays CX_data, Cm_data, ...)
    cells = [
        (t.cx, -10, -24, -0.099), (t.cx, 45, 24, 0.040), (t.cx, 20, 0, 0.128),
        (t.cm, 15, 12, -0.102), (t.cm, 45, 0, 0.032), (t.cm, -10, 24, -0.259),
        (t.cl, 20, 30, -0.074), (t.cl, 30, 15, -0.023), (t.cl, 15, 5, -0.019),
        (t.cn, 35, 10, -0.035), (t.cn, 45, 30, -0.001),
        (t.dlda, 20, -30, -0.082), (t.dlda, 45, 30, -0.008),
        (t.dldr, 30, -10, -0.002), (t.dldr, 45, 30, 0.000),
        (t.dnda, 40, -20, 0.015), (t.dnda, -5, -30, -0.027),
        (t.dndr, 0, 30, -0.027), (t.dndr, 45, -30, -0.013),
    ]
    for tab, a, x2, ref in cells:
        assert tab.cell(a, x2) == ref, (tab.name, a, x2)
        assert tab(a, x2) == pytest.approx(ref, abs=1e-15)
    cz = [0.770, 0.241, -0.100, -0.416, -0.731, -1.053, -1.366, -1.646, -1.917, -2.120, -2.248, -2.229]
    assert t.cz.values.tolist() == cz
    # damping table DAMP: rows CXq..Cnp at alpha -10 and 45 (book order D(1..9))
    assert t.damp.values[0].tolist() == [-0.267, 0.882, -0.108, -8.80, -0.126, -0.360, -7.21, -0.380, 0.061]
    assert t.damp.values[-1].tolist() == [1.21, -1.04, -2.27, -35.3, -0.330, -0.100, -6.00, -0.840, 0.150]
    assert t.damp.values[1, 6] == -0.540  # book's Cmq(-5 deg), see file header


SL_X = [500.0, 0.5, -0.2, -1.0, 1.0, -1.0, 0.7, -0.8, 0.9, 1000.0, 900.0, 10000.0, 90.0]
SL_U = [0.9, 20.0, -15.0, -20.0]
SL_XDOT = [-75.23724, -0.8813491, -0.4759990, 2.505734, 0.3250820, 2.145926, 12.62679,
           0.9649671, 0.5809759, 342.4439, -266.7707, 248.1241, -58.68999]


def test_stevens_lewis_table_3_5_2_check_case():
    """Book's state-derivative check case (Stevens & Lewis 2003, Table 3.5-2, xcg = 0.4) with
    the book's equations (state_derivative in this file) on our aero and engine tables.

    Tolerance: 1e-4 absolute or 2.5e-4 relative per derivative.  The book prints 7 digits
    computed in single-precision Fortran; our remaining differences are 2.0e-4 relative in
    pdot and 6e-5 absolute in qdot, rdot.  The other circulating Cl table edition fails by
    1.6 % in pdot, so this test tells the editions apart.
    """
    xd = state_derivative(SL_X, SL_U, 0.4)
    for k, (got, ref) in enumerate(zip(xd, SL_XDOT)):
        assert abs(got - ref) <= max(1e-4, 2.5e-4 * abs(ref)), (k, got, ref)


def test_interpolation_is_the_books_scheme():
    """Book's look-up (S = 0.2*ALPHA; K = INT(S); DA = S - K; L = K + SIGN(1.1, DA);
    value = A(K) + |DA| (A(L) - A(K)), with K clamped to [-1, 8]) re-implemented here on
    the CZ table agrees with the module's multilinear interpolation to 1e-15 inside the range."""
    cz = aero_lofi.tables().cz.values

    def book(alpha):
        s = 0.2 * alpha
        k = int(s)
        k = max(-1, min(8, k))
        da = s - k
        ll = k + int(math.copysign(1.1, da))
        return cz[k + 2] + abs(da) * (cz[ll + 2] - cz[k + 2])

    grid = aero_lofi.ALPHA_GRID
    for a in np.linspace(-10.0, 45.0, 223):
        assert abs(aero_lofi.tables().cz.at(grid.locate(a)) - book(a)) < 1e-15


def test_scalar_and_array_paths_agree():
    """Vectorised call equals element-wise scalar calls (exact to 1e-14)."""
    rng = np.random.default_rng(1)
    n = 50
    args = [rng.uniform(-9, 44, n) * D, rng.uniform(-29, 29, n) * D, rng.uniform(-25, 25, n) * D,
            rng.uniform(-21, 21, n) * D, rng.uniform(-30, 30, n) * D, rng.uniform(-1, 1, n),
            rng.uniform(-1, 1, n), rng.uniform(-1, 1, n), rng.uniform(60, 300, n),
            np.zeros(n), rng.uniform(0, 20, n) * D, rng.uniform(0, 1, n), rng.uniform(0.2, 0.4, n)]
    vec = aero_lofi.coefficients(*args)
    for i in range(0, n, 7):
        sc = aero_lofi.coefficients(*(float(a[i]) for a in args))
        for k in range(6):
            assert abs(sc[k] - vec[k][i]) < 1e-14


def test_out_of_range_raises():
    """ModelRangeError outside the book's tables (alpha -10..45, beta +-30, elevator +-25 deg)."""
    base = dict(alpha=5 * D, beta=0.0, elevator=0.0, aileron=0.0, rudder=0.0, p=0.0, q=0.0,
                r=0.0, V_t=150.0)
    for key, bad in (("alpha", 46 * D), ("alpha", -10.5 * D), ("beta", 31 * D),
                     ("elevator", 25.5 * D), ("aileron", 22 * D), ("rudder", -31 * D),
                     ("V_t", 0.0)):
        kw = dict(base, **{key: bad})
        with pytest.raises(ModelRangeError):
            aero_lofi.coefficients(**kw)
        kw = {k: np.array([v, v]) for k, v in kw.items()}
        with pytest.raises(ModelRangeError):
            aero_lofi.coefficients(**kw)
    # elevator +-25 deg is inside the book's range (end cells extended as the book does)
    aero_lofi.coefficients(**dict(base, elevator=-25 * D))


def test_lift_curve_and_static_stability_trend():
    """Trend checks on the book's data (no reference number): CL rises with alpha from
    0 to 15 deg (slope 2.5..5 per rad for this low-aspect-ratio wing) and the lift/drag
    conversion is a rotation (CL^2 + CD^2 = CX^2 + CZ^2 to 1e-12)."""
    a = np.array([0.0, 5.0, 10.0, 15.0]) * D
    z = np.zeros_like(a)
    cx, cy, cz, cl, cm, cn = aero_lofi.coefficients(a, z, z, z, z, z, z, z, 150.0 + z)
    CL, CD = aero_lofi.lift_drag(cx, cz, a)
    slope = np.diff(CL) / np.diff(a)
    assert np.all((slope > 2.5) & (slope < 5.0))
    assert np.allclose(CL**2 + CD**2, cx**2 + cz**2, rtol=0, atol=1e-12)
    assert np.all(CD > 0)


def test_geometry_si_values():
    """geometry.py: book's values converted exactly (1 ft = 0.3048 m, 1 slug ft^2 =
    1.3558179 kg m^2), checked to 1e-6 relative."""
    assert geometry.S == pytest.approx(27.870912, rel=1e-9)
    assert geometry.b == pytest.approx(9.144, rel=1e-12)
    assert geometry.cbar == pytest.approx(3.450336, rel=1e-9)
    assert geometry.Jyy == pytest.approx(55814 * 1.3558179, rel=1e-6)
    assert geometry.Jxz == pytest.approx(982 * 1.3558179, rel=1e-6)
    assert geometry.heng == pytest.approx(160 * 1.3558179, rel=1e-6)


def test_grid_rejects_nan():
    """A NaN argument is out of range, not silently interpolated."""
    g = Grid.from_points("x", (0.0, 1.0))
    with pytest.raises(ModelRangeError):
        g.locate(float("nan"))
    with pytest.raises(ModelRangeError):
        g.locate(np.array([0.5, np.nan]))
