"""Jet mixing-noise source, SAE ARP876 / ANOPP method (enoise.noise.sae_arp876 via jet_source),
and the Stone vs ARP876 comparison for F100-like jets.

References named per test: Zorumski 1982 (NASA TM-83199 part 2 sec. 8.4) equations and
tables as reproduced in MIT-LAE/pyna, pyNA's own test-suite values, Lighthill's V^8 law.
"""

from __future__ import annotations

import numpy as np
import pytest

from enoise.atmosphere import R_AIR
from enoise.errors import ModelRangeError
from enoise.noise import sae_arp876 as arp
from enoise.noise.bands import third_octave_bands
from enoise.noise.jet_source import jet_mixing_spectrum, jet_source_warnings

F_BANDS, _ = third_octave_bands(50.0, 10000.0)
THETA = np.radians(np.arange(0.0, 180.5, 1.0))
T_AMB, P_AMB = 288.15, 101325.0
C_AMB = float(np.sqrt(1.4 * R_AIR * T_AMB))
RHO_AMB = P_AMB / (R_AIR * T_AMB)


def jet(V, Tt, area, cp):
    Ts = Tt - V**2 / (2 * cp)
    return dict(jet_velocity=V, jet_T_total=Tt, jet_T_static=Ts, jet_density=P_AMB / (R_AIR * Ts),
                jet_area=area)


def cold_jet(ratio, area=0.3):
    return jet(ratio * C_AMB, T_AMB, area, 1004.7)


def f100_jet(V=800.0, Tt=950.0, area=0.4):
    return jet(V, Tt, area, 1150.0)


def oaspl(p2):
    return 10.0 * np.log10(p2.sum(axis=-1) / (20e-6) ** 2)


def spectrum(j, mach=0.0, theta=THETA, method="sae_arp876"):
    return jet_mixing_spectrum(F_BANDS, theta, j["jet_velocity"], j["jet_T_total"], j["jet_T_static"],
                               j["jet_density"], j["jet_area"], mach, T_AMB, P_AMB, method=method)


@pytest.mark.parametrize("theta, tt, log_v, log_s, expected", [
    (90.0, 1.0, 0.1, -2.0, 41.4),
    (180.0, 2.0, 0.1, 0.0, 22.0),
    (160.0, 2.0, 0.125, 1.7, 53.167),
    (90.0, 2.5, 0.175, 0.477, 14.7),
    (120.0, 3.0, 0.125, -2.0, 43.167),
])
def test_spectral_function_matches_pynas_test_values(theta, tt, log_v, log_s, expected):
    """Reference: MIT-LAE/pyna test suite (test_jet_mixing_noise_tables_get_spectral_distribution),
    an independent public implementation of Zorumski Table VI. Tolerance 1e-9 dB (table nodes)."""
    got = arp.spectral_function_db(np.array([theta]), tt, log_v, np.array([[log_s]]))[0, 0]
    assert got == pytest.approx(expected, abs=1e-9)


@pytest.mark.parametrize("func, args, expected", [
    (arp.density_exponent, (-0.45,), -1.0),
    (arp.density_exponent, (0.0,), 0.77),
    (arp.density_exponent, (0.25,), 2.0),
    (lambda lv: np.log10(arp.power_deviation(lv)), (-0.4,), -0.13),
    (lambda lv: np.log10(arp.power_deviation(lv)), (0.4,), 0.14),
    (lambda th, lv: np.log10(arp.directivity(th, lv)), (0.0, -0.4), -0.48),
    (lambda th, lv: np.log10(arp.directivity(th, lv)), (180.0, -0.4), 0.45),
    (lambda th, lv: np.log10(arp.directivity(th, lv)), (90.0, -0.2), -0.25),
    (lambda th, lv: np.log10(arp.directivity(th, lv)), (0.0, 0.0), -0.86),
    (lambda th, lv: np.log10(arp.directivity(th, lv)), (180.0, 0.0), 0.46),
    (arp.strouhal_correction, (1.0, 90.0), 1.0),
    (arp.strouhal_correction, (2.0, 140.0), 0.9),
    (arp.strouhal_correction, (2.5, 170.0), 0.27),
    (arp.forward_velocity_index, (0.0,), 3.0),
    (arp.forward_velocity_index, (90.0,), 1.0),
    (arp.forward_velocity_index, (180.0,), 8.5),
])
def test_tables_ii_to_vii_match_pynas_test_values(func, args, expected):
    """Reference: MIT-LAE/pyna test suite values for Zorumski Tables II (omega), III (P),
    IV (D), V (xi), VII (m). Tolerance 1e-9."""
    assert float(func(*args)) == pytest.approx(expected, abs=1e-9)


@pytest.mark.parametrize("tt", [1.0, 2.0, 3.5])
@pytest.mark.parametrize("theta", [90.0, 120.0, 140.0, 160.0])
def test_spectral_function_is_a_band_fraction(theta, tt):
    """Reference: Zorumski eq. 8 -- F distributes the overall mean-square pressure over the
    1/3-octave bands, so sum_bands F = 1. Summed over Zorumski's range log10 S = -1.6 ... 1.6
    in 0.1-decade (one band) steps: |10 log10 sum F| <= 1 dB (table rounding and truncation)."""
    log_s = np.arange(-1.6, 1.6001, 0.1)
    F = 10 ** (-arp.spectral_function_db(np.array([theta]), tt, 0.0, log_s[None, :]) / 10)
    total_db = 10 * np.log10(F.sum())
    print(f"theta {theta}, Tt* {tt}: 10 log10 sum F = {total_db:+.2f} dB")
    assert abs(total_db) <= 1.0


def test_band_value_matches_hand_evaluation_of_eqs_3_8_9():
    """Reference: Zorumski eqs. 3, 8, 9 written out here with table values read by hand
    (all on table nodes: V* = 10^0.1, theta = 120 deg, Tt* = 2, log10 S_c = 0 at the observer
    band chosen so the emitted frequency hits it). Tolerance 1e-9 dB."""
    vr = 10 ** 0.1
    V = vr * C_AMB
    M = 0.2
    j = dict(jet_velocity=V, jet_T_total=2 * T_AMB, jet_density=0.6, jet_area=0.35)
    theta = np.radians(120.0)
    D_j = np.sqrt(4 * 0.35 / np.pi)
    # xi(10^0.1 = 1.259, 120) = 1 (Table V); S_c = 1  =>  f_e = (Vj - V0) / D_j
    f_obs = (V - M * C_AMB) / D_j / (1 - M * np.cos(theta))
    p2 = arp.sae_arp876_mean_square_pressure([f_obs], [theta], j["jet_velocity"], j["jet_T_total"],
                                             j["jet_density"], j["jet_area"], M, T_AMB, RHO_AMB, C_AMB)[0, 0]
    omega = 1.39        # Table II at log10 V* = 0.1
    log_p = 0.21        # Table III
    log_d = -0.01       # Table IV, theta 120, log V 0.1
    minus_10_log_f = 11.0   # Table VI, theta 120, Tt* 2, log V 0.1, log S 0
    m = 4.7             # Table VII, theta 120
    pi_star = 6.67e-5 * (0.6 / RHO_AMB) ** omega * vr**8 * 10**log_p
    expected = ((RHO_AMB * C_AMB**2) ** 2 * pi_star * 0.35 / (4 * np.pi) * 10**log_d * 10 ** (-minus_10_log_f / 10)
                / (1 - M * np.cos(theta)) * ((vr - M) / vr) ** m)
    assert 10 * np.log10(p2 / expected) == pytest.approx(0.0, abs=1e-9)


def test_oaspl_at_90_deg_follows_lighthill_v8_for_cold_jets():
    """Reference: Lighthill's V^8 law and the method's own Pi* ~ V^8 P(V) rho^omega (eq. 3).
    Cold static jets Vj/c = 0.5 ... 0.9: slope of OASPL(90 deg) vs log10 Vj in 75 ... 85 dB/decade."""
    ratios = np.linspace(0.5, 0.9, 9)
    levels = [oaspl(spectrum(cold_jet(r), theta=np.array([np.pi / 2])))[0] for r in ratios]
    slope = np.polyfit(np.log10(ratios), levels, 1)[0]
    print(f"ARP876 OASPL(90 deg) slope over Vj/c 0.5-0.9: {slope:.1f} dB/decade")
    assert 75.0 <= slope <= 85.0


@pytest.mark.parametrize("j", [cold_jet(1.0), f100_jet(), f100_jet(V=600.0, Tt=800.0)],
                         ids=["cold_M1.0", "F100_800", "F100_600"])
def test_peak_radiation_30_to_50_deg_from_jet_axis(j):
    """Reference: measured jet directivity, peak 30-50 deg from the jet axis (Tanna 1977).
    For these jets the ARP876 OASPL maximum (1-deg steps) lies 30...50 deg from the axis.
    (Its Table IV puts the maximum of slow cold jets, Vj/c <= 0.9, on the jet axis itself.)"""
    L = oaspl(spectrum(j))
    peak = 180.0 - np.degrees(THETA[np.argmax(L)])
    print(f"ARP876 peak {peak:.0f} deg from the jet axis, max {L.max():.1f} dB")
    assert 30.0 <= peak <= 50.0


@pytest.mark.parametrize("j", [cold_jet(0.9), f100_jet()], ids=["cold_M0.9", "F100_800"])
def test_forward_flight_lowers_aft_arc_levels(j):
    """Reference: Zorumski eq. 8 relative-velocity factor ((V*-M0)/V*)^m with m = 1.9...8.5 in
    the aft arc (Table VII). Flight at M = 0.25 must lower OASPL at theta = 110...170 deg, by
    >= 2 dB at 140 deg."""
    theta = np.radians(np.arange(110.0, 171.0, 10.0))
    delta = oaspl(spectrum(j, 0.25, theta)) - oaspl(spectrum(j, 0.0, theta))
    print("ARP876 flight effect M=0.25 (dB) at 110..170 deg:", np.round(delta, 1))
    assert np.all(delta < 0.0)
    assert delta[3] < -2.0


def test_spectrum_peak_strouhal_near_tabulated_peak():
    """Reference: Table VI minimum of -10 log10 F for the state (theta 90, Tt* 1, log V* -0.4
    plane). For a cold static jet Vj/c = 0.8 at 90 deg the largest band sits within one band
    (0.1 decade... table nodes are up to 0.22 decade apart, so within the bracketing nodes)."""
    j = cold_jet(0.8)
    f = np.logspace(np.log10(50.0), np.log10(10000.0), 70)
    p2 = jet_mixing_spectrum(f, [np.pi / 2], j["jet_velocity"], j["jet_T_total"], j["jet_T_static"],
                             j["jet_density"], j["jet_area"], 0.0, T_AMB, P_AMB, method="sae_arp876")[0]
    state = arp.arp876_state(f, np.array([np.pi / 2]), j["jet_velocity"], j["jet_T_total"], j["jet_area"],
                             0.0, T_AMB, C_AMB)
    log_s_peak = state.log_s[0, np.argmax(p2)]
    t = arp.load_tables()
    row = t.minus_10_log_f[0, 0, 0]  # theta 90, Tt* 1, log V -0.4 (V-independent there)
    k = int(np.argmin(row))
    print(f"model peak log10 S = {log_s_peak:.3f}; table minimum at {t.f_log_s[k]} "
          f"between {t.f_log_s[k - 1]} and {t.f_log_s[k + 1]}")
    assert t.f_log_s[k - 1] <= log_s_peak <= t.f_log_s[k + 1]


@pytest.mark.parametrize("change, match", [
    (dict(jet_velocity=1100.0), "Vj/c_amb"),
    (dict(jet_velocity=100.0), "Vj/c_amb"),
    (dict(jet_T_total=3000.0, jet_T_static=2500.0), "Tt_j/T_amb"),
    (dict(f=[1e6]), "Strouhal"),
])
def test_hard_limits_raise_model_range_error(change, match):
    """Reference: the table ranges of Zorumski Tables III-VI (module docstring)."""
    args = dict(f=F_BANDS, theta=THETA, **f100_jet(), flight_mach=0.2, T_amb=T_AMB, p_amb=P_AMB,
                method="sae_arp876")
    args.update(change)
    with pytest.raises(ModelRangeError, match=match):
        jet_mixing_spectrum(**args)


def test_soft_limit_hot_jet_reported():
    """Reference: Table VI's Tt* range 1 ... 3.5: Tt 1300 K (Tt* 4.5) is held and reported."""
    j = f100_jet(V=800.0, Tt=1300.0)
    msgs = jet_source_warnings(F_BANDS, THETA, *j.values(), 0.2, T_AMB, P_AMB, method="sae_arp876")
    assert any("held" in m for m in msgs)


# --------------------------------------------------------------------- Stone vs ARP876
F100_CASES = [(600.0, 900.0, 0.30), (700.0, 900.0, 0.35), (800.0, 1000.0, 0.40), (850.0, 1100.0, 0.45),
              (700.0, 1500.0, 0.45)]


@pytest.mark.parametrize("V, Tt, area", F100_CASES)
def test_stone_and_arp876_agree_within_a_few_db_at_the_peak_angle(V, Tt, area):
    """Reference: the two methods are independent correlations of largely the same jet-noise
    data. F100-like jets (Vj 600-850 m/s, Tt 900-1500 K, A 0.30-0.45 m^2):
    static: peak (aft-arc maximum) OASPL and OASPL at 90 deg within 3 dB;
    flight M = 0.25: within 5 dB -- the methods' flight effects differ by construction
    (Stone: Ve = Vj (1 - Va/Vj)^0.5 and M_c; ARP876: ((Vj - V0)/Vj)^m with m = 8.5 aft, eq. 8),
    ARP876 lowering the aft peak by about 2-3 dB more. (Vj above 2.5 c_amb, e.g. 1100 m/s, is
    outside ARP876's Table IV: hard error there, see the next test.)"""
    j = f100_jet(V, Tt, area)
    for mach, tol in ((0.0, 3.0), (0.25, 5.0)):
        s = oaspl(spectrum(j, mach, method="stone"))
        a = oaspl(spectrum(j, mach, method="sae_arp876"))
        d_peak = s.max() - a.max()
        d_90 = s[90] - a[90]
        print(f"Vj {V:.0f} Tt {Tt:.0f} A {area} M {mach}: Stone peak {s.max():.1f} dB at "
              f"{np.degrees(THETA[np.argmax(s)]):.0f} deg, ARP876 {a.max():.1f} dB at "
              f"{np.degrees(THETA[np.argmax(a)]):.0f} deg, delta peak {d_peak:+.1f}, delta 90 deg {d_90:+.1f}")
        assert abs(d_peak) <= tol
        assert abs(d_90) <= tol


def test_arp876_refuses_full_afterburner_velocity_but_stone_runs():
    """Reference: ARP876 Table IV ends at log10 V* = 0.4 (V* = 2.51); Stone's tables continue.
    Vj 1100 m/s, Tt 2000 K: ARP876 raises ModelRangeError, Stone returns finite levels."""
    j = f100_jet(1100.0, 2000.0, 0.5)
    with pytest.raises(ModelRangeError):
        spectrum(j, 0.2, method="sae_arp876")
    p2 = spectrum(j, 0.2, method="stone")
    assert np.all(np.isfinite(p2)) and np.all(p2 > 0)
