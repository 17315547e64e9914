"""Jet mixing-noise source, Stone method (enoise.noise.stone_jet_mixing via jet_source).

References named per test: Lighthill's V^8 law, the method's own constants and tables
(SUAVE transcription of the Stone model, see the module docstring), and the
published behaviour of jet noise (peak 30-50 deg from the jet axis, forward-flight
reduction in the aft arc).
"""

from __future__ import annotations

import numpy as np
import pytest

from enoise.atmosphere import A0, RHO0, R_AIR
from enoise.errors import ModelRangeError
from enoise.noise import stone_jet_mixing as stone
from enoise.noise.bands import third_octave_bands
from enoise.noise.jet_source import jet_mixing_spectrum, jet_source_warnings

F_BANDS, _ = third_octave_bands(50.0, 10000.0)
THETA = np.radians(np.arange(0.0, 180.5, 1.0))
T_AMB, P_AMB = 288.15, 101325.0
C_AMB = float(np.sqrt(1.4 * R_AIR * T_AMB))
CP_AIR, CP_HOT = 1004.7, 1150.0


def cold_jet(velocity_ratio, area=0.3):
    """Unheated jet: total temperature = ambient, static from the energy equation."""
    V = velocity_ratio * C_AMB
    Ts = T_AMB - V**2 / (2 * CP_AIR)
    return dict(jet_velocity=V, jet_T_total=T_AMB, jet_T_static=Ts,
                jet_density=P_AMB / (R_AIR * Ts), jet_area=area)


def f100_jet(V=900.0, Tt=1000.0, area=0.4):
    """F100-like military-power jet (fully expanded)."""
    Ts = Tt - V**2 / (2 * CP_HOT)
    return dict(jet_velocity=V, jet_T_total=Tt, jet_T_static=Ts,
                jet_density=P_AMB / (R_AIR * Ts), jet_area=area)


def oaspl(p2):
    return 10.0 * np.log10(p2.sum(axis=-1) / (20e-6) ** 2)


def spectrum(jet, mach=0.0, theta=THETA, f=F_BANDS):
    return jet_mixing_spectrum(f, theta, jet["jet_velocity"], jet["jet_T_total"], jet["jet_T_static"],
                               jet["jet_density"], jet["jet_area"], mach, T_AMB, P_AMB, method="stone")


@pytest.mark.parametrize("table", [stone.LARGE_SCALE.table, stone.SMALL_SCALE.table])
def test_spectrum_tables_sum_to_their_overall_row(table):
    """Reference: the method's own 'overall' row of each table (SUAVE table_1/table_2).

    The energy sum of the 0.1-decade (1/3-octave) rows log10 S = -2.2 ... 2.0 must equal
    the tabulated overall level in every theta' column; tolerance 0.1 dB (cells are
    given to 0.1 dB). This checks the transcription and the band interpretation.
    """
    t = stone.load_table(table)
    rows = (t.log_s >= -2.25) & (t.log_s <= 2.05)
    assert rows.sum() == 43
    total = 10 * np.log10((10 ** (t.level[rows] / 10)).sum(axis=0))
    worst = np.max(np.abs(total - t.overall))
    print(f"{table}: worst |sum - overall| = {worst:.3f} dB")
    assert worst < 0.1


def test_oaspl_at_90_deg_follows_lighthill_v8_for_cold_jets():
    """Reference: Lighthill's V^8 law (80 dB per decade of Vj) and the method's own exponents
    (UOL ~ Ve^8 large-scale, Ve^7.5 small-scale, eq. S2). Cold static jets, Vj/c = 0.5...0.9,
    least-squares slope of OASPL(90 deg) against log10 Vj must lie in 75...85 dB/decade.
    """
    ratios = np.linspace(0.5, 0.9, 9)
    levels = np.array([oaspl(spectrum(cold_jet(r), theta=np.array([np.pi / 2])))[0] for r in ratios])
    slope = np.polyfit(np.log10(ratios), levels, 1)[0]
    print(f"Stone OASPL(90 deg) slope over Vj/c 0.5-0.9: {slope:.1f} dB/decade")
    assert 75.0 <= slope <= 85.0


@pytest.mark.parametrize("jet", [cold_jet(0.9), f100_jet(), f100_jet(V=700.0, Tt=900.0)],
                         ids=["cold_M0.9", "F100_mil", "F100_part"])
def test_peak_radiation_30_to_50_deg_from_jet_axis(jet):
    """Reference: measured jet-noise directivity (e.g. Tanna 1977: peak 30-50 deg
    from the jet axis, about 135 deg from the flight direction). Tolerance: the OASPL
    maximum over 1-deg steps must lie 30...50 deg from the jet axis (theta 130...150 deg).
    """
    L = oaspl(spectrum(jet))
    peak_from_jet_axis = 180.0 - np.degrees(THETA[np.argmax(L)])
    print(f"peak {peak_from_jet_axis:.0f} deg from the jet axis, OASPL max {L.max():.1f} dB, "
          f"at 90 deg {L[90]:.1f} dB")
    assert 30.0 <= peak_from_jet_axis <= 50.0


def test_forward_flight_lowers_aft_arc_levels_cold_subsonic_jet():
    """Reference: the relative-velocity flight effect of jet mixing noise (Stone & Montegani
    1980; method eqs. S3, S5). Cold jet Vj/c = 0.9, equal Vj, flight at M = 0.25: OASPL
    must fall at every aft-arc angle theta = 110...170 deg from the inlet, by >= 3 dB at 140 deg.
    """
    jet = cold_jet(0.9)
    theta = np.radians(np.arange(110.0, 171.0, 10.0))
    delta = oaspl(spectrum(jet, 0.25, theta)) - oaspl(spectrum(jet, 0.0, theta))
    print("cold jet, flight effect M=0.25 (dB) at 110..170 deg:", np.round(delta, 1))
    assert np.all(delta < 0.0)
    assert delta[3] < -3.0


def test_forward_flight_lowers_peak_level_of_supersonic_hot_jet():
    """Reference: as above, for an F100-like jet (Vj 900 m/s, Tt 1000 K, supersonically
    convected eddies, M_c > 1). The flight effect must lower the aft-arc PEAK OASPL and
    the levels at 110...140 deg (by >= 0.5 dB). Close to the jet axis (150-180 deg) the
    method's convective term (S1) with the smaller flight M_c moves the Mach-wave lobe
    aft, so levels there may rise; that is the method's behaviour, not tested as a fall.
    """
    jet = f100_jet()
    static, flight = oaspl(spectrum(jet, 0.0)), oaspl(spectrum(jet, 0.25))
    aft = slice(110, 141, 10)
    delta = flight[aft] - static[aft]
    print(f"F100 flight effect M=0.25: peak {flight.max() - static.max():+.1f} dB "
          f"(static peak at {np.degrees(THETA[np.argmax(static)]):.0f} deg, flight at "
          f"{np.degrees(THETA[np.argmax(flight)]):.0f} deg); 110..140 deg:", np.round(delta, 1))
    assert flight.max() < static.max()
    assert np.all(delta < -0.5)


def test_large_scale_spectrum_peaks_at_the_tabulated_strouhal_number():
    """Reference: the large-scale table's own maximum (SUAVE table_1). For a cold static
    jet at 90 deg the band of largest level must sit at the table's peak log10 S within
    one band (0.1 decade) -- a check of the Strouhal scaling (S7) and the band mapping.
    """
    jet = cold_jet(0.8)
    theta = np.array([np.pi / 2])
    # fine 1/30-decade analysis frequencies so the peak is resolved better than a band
    f = np.logspace(np.log10(50.0), np.log10(10000.0), 70)
    p2 = jet_mixing_spectrum(f, theta, jet["jet_velocity"], jet["jet_T_total"], jet["jet_T_static"],
                             jet["jet_density"], jet["jet_area"], 0.0, T_AMB, P_AMB)
    rho_a = P_AMB / (R_AIR * T_AMB)
    p2_large = stone.stone_mean_square_pressure(f, theta, jet["jet_velocity"], jet["jet_T_total"],
                                                jet["jet_density"], jet["jet_area"], 0.0, T_AMB,
                                                rho_a, C_AMB, components=("large_scale",))
    assert np.all(p2_large <= p2)
    state = stone.stone_state(f, theta, jet["jet_velocity"], jet["jet_T_total"], jet["jet_area"], 0.0,
                              T_AMB, C_AMB)
    log_s_peak = state.log_s[0, np.argmax(p2_large[0])]
    t = stone.load_table(stone.LARGE_SCALE.table)
    col = np.interp(state.theta_eff_deg[0], t.theta_eff_deg, np.arange(t.theta_eff_deg.size))
    j = int(round(col))
    table_peak = t.log_s[np.argmax(t.level[:, j])]
    print(f"model peak log10 S = {log_s_peak:.3f}, table peak = {table_peak:.2f} (theta' = "
          f"{state.theta_eff_deg[0]:.1f} deg)")
    assert abs(log_s_peak - table_peak) <= 0.1 + 1e-9


def test_band_level_matches_hand_evaluation_of_equations_s1_to_s8():
    """Reference: direct evaluation of the module docstring equations S1-S8 written out
    independently here for one band (hot jet in flight, theta = 120 deg). Tolerance 1e-9 dB.
    """
    jet = f100_jet(V=800.0, Tt=950.0, area=0.35)
    M, theta, f = 0.2, np.radians(120.0), 1000.0
    rho_a = P_AMB / (R_AIR * T_AMB)
    p2 = jet_mixing_spectrum([f], [theta], jet["jet_velocity"], jet["jet_T_total"], jet["jet_T_static"],
                             jet["jet_density"], jet["jet_area"], M, T_AMB, P_AMB)[0, 0]
    Vj, Va = jet["jet_velocity"], M * C_AMB
    Ve = Vj * np.sqrt(1 - Va / Vj)
    x = Ve / C_AMB
    omega = 3 * x**3.5 / (0.6 + x**3.5) - 1
    theta_eff = 120.0 * (Vj / C_AMB) ** 0.1
    D = np.sqrt(4 * jet["jet_area"] / np.pi)
    S = f * (1 - M * np.cos(theta)) * D / Ve * (jet["jet_T_total"] / T_AMB) ** (0.4 * (1 + np.cos(np.radians(theta_eff))))
    total = 0.0
    for comp, C, N, b, nc in [(stone.LARGE_SCALE, 140.0, 8.0, 0.02, 0.46), (stone.SMALL_SCALE, 136.0, 7.5, 0.0, 0.5)]:
        Mc = nc * (Vj / C_AMB - M)
        t = stone.load_table(comp.table)
        # bilinear interpolation written out
        i = np.searchsorted(t.log_s, np.log10(S)) - 1
        j = np.searchsorted(t.theta_eff_deg, theta_eff) - 1
        u = (np.log10(S) - t.log_s[i]) / (t.log_s[i + 1] - t.log_s[i])
        v = (theta_eff - t.theta_eff_deg[j]) / (t.theta_eff_deg[j + 1] - t.theta_eff_deg[j])
        T = ((1 - u) * (1 - v) * t.level[i, j] + u * (1 - v) * t.level[i + 1, j]
             + (1 - u) * v * t.level[i, j + 1] + u * v * t.level[i + 1, j + 1])
        spl = (C + 10 * np.log10(x**N / (1 + b * x ** (N - 3)))
               + 10 * np.log10((rho_a / RHO0) ** 2 * (C_AMB / A0) ** 4) + 10 * np.log10(jet["jet_area"])
               + 10 * omega * np.log10(jet["jet_density"] / rho_a)
               - 20 * np.log10((1 + Mc * np.cos(theta)) ** 2 + 0.09 * Mc**2) + T)
        total += (20e-6) ** 2 * 10 ** (spl / 10)
    assert 10 * np.log10(p2 / total) == pytest.approx(0.0, abs=1e-9)


def test_output_shape_and_finite():
    """Contract (jet_mixing_spectrum's docstring): shape (len(theta), len(f)), finite,
    positive, on a 200-angle x 24-band call."""
    theta = np.linspace(0.0, np.pi, 200)
    p2 = spectrum(f100_jet(), 0.3, theta)
    assert p2.shape == (200, F_BANDS.size)
    assert np.all(np.isfinite(p2)) and np.all(p2 > 0)


@pytest.mark.parametrize("change, match", [
    (dict(jet_velocity=-10.0), "jet_velocity"),
    (dict(jet_velocity=float("inf")), "not finite"),
    (dict(jet_area=-0.1), "jet_area"),
    (dict(jet_T_total=float("nan")), "not finite"),
    (dict(jet_T_static=2000.0), "above"),
    (dict(flight_mach=1.2), "flight_mach"),
    (dict(theta=[-0.1, 1.0]), "theta"),
    (dict(f=[0.0, 100.0]), "frequencies"),
    (dict(f=[1e7]), "Strouhal"),
    (dict(method="lighthill"), "method"),
])
def test_hard_limits_raise_model_range_error(change, match):
    """Reference: the documented hard limits of jet_source.jet_mixing_spectrum -- outside a hard
    limit ModelRangeError, never NaN."""
    args = dict(f=F_BANDS, theta=THETA, **f100_jet(), flight_mach=0.2, T_amb=T_AMB, p_amb=P_AMB,
                method="stone")
    args.update(change)
    with pytest.raises(ModelRangeError, match=match):
        jet_mixing_spectrum(**args)


def test_soft_limits_reported_for_afterburning_jet():
    """Reference: the soft ranges documented in jet_source (ARP876 data range). A full-
    afterburner jet (Vj 1100 m/s, Tt 2000 K) must be reported; a mid-range jet must not."""
    hot = f100_jet(V=1100.0, Tt=2000.0, area=0.5)
    msgs = jet_source_warnings(F_BANDS, THETA, *hot.values(), 0.2, T_AMB, P_AMB)
    assert any("Vj/c_amb" in m for m in msgs) and any("Tt_j/T_amb" in m for m in msgs)
    mid = f100_jet(V=600.0, Tt=800.0)
    assert jet_source_warnings(F_BANDS, np.radians([60.0, 90.0, 120.0]), *mid.values(), 0.2,
                               T_AMB, P_AMB) == []


def test_flight_effect_option_sae_arp876_applies_table_vii_factor_to_static_stone():
    """Reference: stone_jet_mixing docstring, flight_effect="sae_arp876": static Stone levels
    (Ve = Vj, M_c = n_c Vj/c) times ((Vj - Va)/Vj)^m(theta)/(1 - M cos theta), m from Zorumski
    Table VII; the Doppler frequency shift stays. Checked against the static Stone spectrum at
    the Doppler-shifted frequencies, per angle; tolerance 1e-9 dB. At M = 0 both options agree.
    """
    from enoise.noise.sae_arp876 import forward_velocity_index
    jet = f100_jet(V=800.0, Tt=950.0)
    args = (jet["jet_velocity"], jet["jet_T_total"], jet["jet_T_static"], jet["jet_density"], jet["jet_area"])
    theta = np.radians([30.0, 90.0, 120.0, 150.0])
    static_default = jet_mixing_spectrum(F_BANDS, theta, *args, 0.0, T_AMB, P_AMB)
    static_option = jet_mixing_spectrum(F_BANDS, theta, *args, 0.0, T_AMB, P_AMB, stone_flight_effect="sae_arp876")
    np.testing.assert_allclose(static_option, static_default, rtol=1e-12)
    M = 0.25
    flight = jet_mixing_spectrum(F_BANDS, theta, *args, M, T_AMB, P_AMB, stone_flight_effect="sae_arp876")
    vr = jet["jet_velocity"] / C_AMB
    for k, th in enumerate(theta):
        f_emitted = F_BANDS * (1 - M * np.cos(th))
        static_at_fe = jet_mixing_spectrum(f_emitted, [th], *args, 0.0, T_AMB, P_AMB)[0]
        factor = ((vr - M) / vr) ** forward_velocity_index(np.degrees(th)) / (1 - M * np.cos(th))
        np.testing.assert_allclose(10 * np.log10(flight[k] / (static_at_fe * factor)), 0.0, atol=1e-9)
    aft = np.radians(np.arange(110.0, 171.0, 10.0))
    delta = (oaspl(jet_mixing_spectrum(F_BANDS, aft, *args, M, T_AMB, P_AMB, stone_flight_effect="sae_arp876"))
             - oaspl(jet_mixing_spectrum(F_BANDS, aft, *args, 0.0, T_AMB, P_AMB)))
    print("Stone with ARP876 flight effect, M=0.25 (dB) at 110..170 deg:", np.round(delta, 1))
    assert np.all(delta < 0.0)


def test_components_option_sums_energy():
    """Reference: (S9) -- the total is the energy sum of the components; tolerance rtol 1e-12."""
    jet = f100_jet()
    args = (F_BANDS, THETA, *jet.values(), 0.2, T_AMB, P_AMB)
    total = jet_mixing_spectrum(*args)
    parts = sum(jet_mixing_spectrum(*args, stone_components=(c,)) for c in ("large_scale", "small_scale"))
    np.testing.assert_allclose(parts, total, rtol=1e-12)
    with pytest.raises(ModelRangeError, match="components"):
        jet_mixing_spectrum(*args, stone_components=("transition",))


@pytest.mark.parametrize("method", ["stone", "sae_arp876"])
@pytest.mark.parametrize("jet_velocity", [0.0, 120.0, 0.4 * C_AMB])
def test_jet_not_faster_than_flight_is_a_silent_source(method, jet_velocity):
    """Reference: the relative-velocity models vanish as Vj - Va -> 0 (Stone S3 Ve = Vj (1 -
    Va/Vj)^0.5; Zorumski 1982 eq. 8 ((Vj - V0)/Vj)^m): for Vj <= Va = 0.4 c the spectrum is
    exactly zero (no error, no NaN), is_silent says so, and the warnings name it.  Exact."""
    from enoise.noise.jet_source import SILENT_SOURCE_MESSAGE, is_silent

    jet = dict(f100_jet(), jet_velocity=jet_velocity)
    p2 = jet_mixing_spectrum(F_BANDS, THETA, **jet, flight_mach=0.4, T_amb=T_AMB, p_amb=P_AMB,
                             method=method)
    assert p2.shape == (THETA.size, F_BANDS.size)
    assert np.all(p2 == 0.0)
    assert is_silent(jet_velocity, 0.4, T_AMB)
    assert jet_source_warnings(F_BANDS, THETA, **jet, flight_mach=0.4, T_amb=T_AMB, p_amb=P_AMB,
                               method=method) == [SILENT_SOURCE_MESSAGE]


def test_jet_just_faster_than_flight_is_not_silent():
    """Reference: Stone S3 -- for Vj slightly above Va the source is audible (finite, > 0) and
    quieter than at a larger relative velocity (monotone in Ve).  Exact inequalities."""
    from enoise.noise.jet_source import is_silent

    Va = 0.3 * C_AMB
    assert not is_silent(Va + 20.0, 0.3, T_AMB)
    low = spectrum(f100_jet(V=Va + 20.0), 0.3)
    high = spectrum(f100_jet(V=Va + 200.0), 0.3)
    assert np.all(np.isfinite(low)) and np.all(low > 0.0)
    assert oaspl(low).max() < oaspl(high).max()


@pytest.mark.parametrize("value", [-1.0, float("nan")])
def test_is_silent_rejects_invalid_jet_velocity(value):
    """Reference: jet_source.is_silent docstring -- genuinely invalid inputs (negative,
    non-finite) still raise."""
    from enoise.noise.jet_source import is_silent

    with pytest.raises(ModelRangeError, match="jet_velocity"):
        is_silent(value, 0.3, T_AMB)
