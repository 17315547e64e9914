"""Gas properties and component kernels of the F100 model (enoise.engine.*)."""

import math

import numpy as np
import pytest

from enoise.engine import gas_properties as g
from enoise.engine.combustor import burn_fuel_s, fuel_air_increment_s, mix_s
from enoise.engine.compressor import compress_s
from enoise.engine.inlet import freestream_total, ram_recovery_mil_e_5008b
from enoise.engine.maps import CompressorMap, load_map_table
from enoise.engine.nozzle import area_ratio_s, supersonic_mach_from_area_ratio_s
from enoise.engine.turbine import expand_s
from enoise.errors import ModelRangeError


def test_air_cp_and_enthalpy_against_ideal_gas_table():
    """Dry air vs the ideal-gas air table (Cengel & Boles, Thermodynamics, Table A-17:
    h(300 K) = 300.19, h(1000 K) = 1046.04, h(1500 K) = 1635.97 kJ/kg; cp(300 K) = 1.005
    kJ/(kg K), Table A-2).  Tolerance 0.2 % on enthalpy differences, 0.3 % on cp."""
    dh = g.enthalpy(1000.0) - g.enthalpy(300.0)
    assert dh == pytest.approx((1046.04 - 300.19) * 1e3, rel=2e-3)
    dh2 = g.enthalpy(1500.0) - g.enthalpy(300.0)
    assert dh2 == pytest.approx((1635.97 - 300.19) * 1e3, rel=2e-3)
    assert g.cp(300.0) == pytest.approx(1005.0, rel=3e-3)


def test_tabulated_kernels_match_the_polynomials():
    """The fast Hermite-table kernels reproduce the Walsh & Fletcher F3.23 polynomials
    (public array functions) to 1e-9 relative (h, cp) and 1e-8 J/(kg K) (phi)."""
    T = np.linspace(200.5, 2199.3, 157)
    for far in (0.0, 0.02, 0.06):
        h = np.array([g.h_s(t, far) for t in T])
        c = np.array([g.cp_s(t, far) for t in T])
        p = np.array([g.phi_s(t, far) for t in T])
        href = g.enthalpy(T, far)
        assert np.max(np.abs(h - href) / np.maximum(np.abs(href), 1e4)) < 1e-9
        assert np.max(np.abs(c / g.cp(T, far) - 1.0)) < 1e-9
        assert np.max(np.abs(p - g.entropy_function(T, far))) < 1e-8


def test_enthalpy_is_the_integral_of_cp():
    """dh/dT = cp (W&F F3.26 is the integral of F3.23): central difference, 1e-7 relative."""
    for T, far in ((400.0, 0.0), (1200.0, 0.03), (1900.0, 0.06)):
        d = (g.enthalpy(T + 0.01, far) - g.enthalpy(T - 0.01, far)) / 0.02
        assert d == pytest.approx(g.cp(T, far), rel=1e-7)
        ds = (g.entropy_function(T + 0.01, far) - g.entropy_function(T - 0.01, far)) / 0.02
        assert ds == pytest.approx(g.cp(T, far) / T, rel=1e-7)


def test_isentropic_compression_is_isentropic_and_tends_to_constant_gamma():
    """phi(T2s) - phi(T1) = R ln PR exactly (1e-9); for a small pressure ratio the result
    equals the constant-gamma relation T2/T1 = PR^((gamma-1)/gamma) (to 1e-6)."""
    T2 = g.isentropic_temperature(300.0, 8.0)
    assert g.entropy_function(T2) - g.entropy_function(300.0) == pytest.approx(
        g.gas_constant() * math.log(8.0), rel=1e-9)
    pr = 1.001
    T2 = float(g.isentropic_temperature(300.0, pr))
    gam = float(g.gamma(300.0))
    assert T2 / 300.0 == pytest.approx(pr ** ((gam - 1) / gam), rel=1e-6)


def test_range_errors():
    """Outside 200..2200 K or above stoichiometric FAR the properties raise ModelRangeError."""
    with pytest.raises(ModelRangeError):
        g.cp(150.0)
    with pytest.raises(ModelRangeError):
        g.enthalpy(1000.0, 0.09)
    with pytest.raises(ModelRangeError):
        g.cp(float("nan"))


def test_compressor_and_turbine_efficiency_definitions():
    """Compression and expansion on h and s: dh_actual = dh_is/eta (compressor) and
    eta dh_is (turbine), with dh_is from the entropy function; 1e-9 relative."""
    Tt3, dh = compress_s(400.0, 8.0, 0.85)
    T3s = float(g.isentropic_temperature(400.0, 8.0))
    assert dh == pytest.approx((g.enthalpy(T3s) - g.enthalpy(400.0)) / 0.85, rel=1e-9)
    assert g.enthalpy(Tt3) - g.enthalpy(400.0) == pytest.approx(dh, rel=1e-9)
    Tt5, dh_t = expand_s(1600.0, 3.5, 0.9, 0.03)
    T5s = float(g.isentropic_temperature(1600.0, 1 / 3.5, 0.03))
    assert dh_t == pytest.approx(0.9 * (g.enthalpy(1600.0, 0.03) - g.enthalpy(T5s, 0.03)), rel=1e-9)


def test_combustor_energy_balance_and_inverse():
    """fuel_air_increment and burn_fuel are inverse (1e-6 K) and conserve energy:
    W_a[(1+f)h_a + f h_f](T4) = W_a h(T3) + eta df LHV (1e-10 relative)."""
    df = fuel_air_increment_s(800.0, 0.0, 1672.15, 0.995)
    assert 0.02 < df < 0.03
    assert burn_fuel_s(800.0, 0.0, df, 0.995) == pytest.approx(1672.15, abs=1e-6)
    ha3, hb3 = g.h_parts_s(800.0)
    ha4, hb4 = g.h_parts_s(1672.15)
    lhs = (1 + df) * ha4 + df * hb4
    rhs = ha3 + 0.995 * df * g.LHV_KEROSENE
    assert lhs == pytest.approx(rhs, rel=1e-10)
    W, T, f = mix_s(10.0, 1600.0, 0.03, 2.0, 800.0, 0.0)
    H_in = 10.0 * g.enthalpy(1600.0, 0.03) + 2.0 * g.enthalpy(800.0)
    assert W * g.enthalpy(T, f) == pytest.approx(H_in, rel=1e-10)
    assert f == pytest.approx(10.0 / 1.03 * 0.03 / (10.0 / 1.03 + 2.0), rel=1e-12)


def test_freestream_total_and_ram_recovery():
    """Tt0 = T0 (1 + 0.2 M^2) and Pt0 = p0 (1 + 0.2 M^2)^3.5 for air at low temperature
    (calorically nearly perfect, gamma = 1.400: 0.05 %); MIL-E-5008B = 1 subsonic and
    1 - 0.075 (M-1)^1.35 supersonic (exact)."""
    Tt, Pt, V = freestream_total(288.15, 101325.0, 0.8)
    assert Tt == pytest.approx(288.15 * 1.128, rel=5e-4)
    assert Pt == pytest.approx(101325.0 * 1.128 ** 3.5, rel=5e-4)
    assert V == pytest.approx(0.8 * 340.3, rel=1e-3)
    assert ram_recovery_mil_e_5008b(0.9) == 1.0
    assert ram_recovery_mil_e_5008b(1.5) == pytest.approx(1 - 0.075 * 0.5 ** 1.35)


def test_maps_scaled_to_the_design_point_and_checked():
    """A scaled map returns the design values at (Nc = 1, R = 2) exactly and the generic
    map's table values elsewhere (scaled per maps.py); outside the table it raises."""
    m = CompressorMap("fan_map_axi3_2.csv", 100.0, 3.06, 0.82)
    wc, pr, eff = m.lookup(1.0, 2.0)
    assert (wc, pr, eff) == pytest.approx((100.0, 3.06, 0.82), rel=1e-12)
    nc, rl, W, PR, E = load_map_table("fan_map_axi3_2.csv")
    i, j = 4, 3
    wc, pr, eff = m.lookup(nc[i], rl[j])
    assert pr == pytest.approx(1 + (PR[i, j] - 1) * (3.06 - 1) / (3.2 - 1), rel=1e-12)
    assert wc == pytest.approx(W[i, j] * 100.0 / W[7, 5], rel=1e-12)
    with pytest.raises(ModelRangeError):
        m.lookup_checked(1.2, 2.0)
    with pytest.raises(ModelRangeError):
        m.lookup_checked(0.8, 2.7)


def test_supersonic_area_ratio_inverse():
    """supersonic_mach_from_area_ratio inverts the isentropic A/A* (1e-10)."""
    for M in (1.2, 1.6, 2.2):
        assert supersonic_mach_from_area_ratio_s(area_ratio_s(M, 1.33), 1.33) == pytest.approx(M, rel=1e-10)
