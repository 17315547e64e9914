"""The reference study's take-off findings on the coupled system (NLR E-NoiSE, ICAS 2010,
section 3), each case flown with the three real FMUs until its footprint is complete.

Cases (tests/coupled/conftest.py STUDY_CASES): the default 250 KCAS take-off with the study's
re-trim at 1500 m, the study's one-way coupling and the second-climb cut-back to throttle
0.40; in the slow tier (``pytest -m slow``, SLOW_STUDY_CASES) also the smooth capture option
and 300 KCAS without and with the 15 m/s headwind.
Each test names the finding (section, figure) it checks and its tolerance, prints our figures,
and says where ours differ from the study's numbers.
"""

from __future__ import annotations

import numpy as np
import pytest

from enoise.post.contour_geometry import contour_geometry
from enoise.post.result import combine_LA_max

from .conftest import KT


@pytest.fixture(scope="module")
def runs(study_runs):
    for label, run in study_runs.items():
        assert run.result.status == "done", (label, run.result.message)
    return study_runs


@pytest.fixture(scope="module")
def slow_runs(runs, slow_study_runs):
    """The default and the slow tier's study cases together."""
    for label, run in slow_study_runs.items():
        assert run.result.status == "done", (label, run.result.message)
    return {**runs, **slow_study_runs}


def level_start(run) -> int:
    """Index of the first sample of the level flight (phase 7) or of the capture (phase 6)."""
    phase = run["flight.phase"]
    return int(np.argmax(phase >= 6))


def first(run, phase: int) -> int:
    return int(np.argmax(run["flight.phase"] >= phase))


def line_groups(run):
    """LA,max along y = 1000 m [dB]: x, the ground roll to clean-up (phases 1-4), the climb to
    the final altitude (phases 1-5) and the level flight (6-7)."""
    z = run.noise
    nums = list(z["phase_numbers"])
    lp = z["line_phase_LA_max"][:, 0, :]
    pick = lambda members: combine_LA_max([lp[nums.index(k)] for k in members if k in nums])
    return z["line_x"], pick((1, 2, 3, 4)), pick((1, 2, 3, 4, 5)), pick((6, 7))


def area(run, metric: str, level: float) -> float:
    z = run.noise
    return contour_geometry(z["x"], z["y"], z[metric], level).area_km2


def test_run_ends_when_the_footprint_is_complete(runs):
    """How a run ends: the shipped take-off flies on in level flight until
    noise.footprint_complete (not by t_max), once the aircraft has passed the grid's far edge
    (x = 30 km); the distance past the edge is printed (about 7 km at 250 KCAS)."""
    run = runs["retrim"]
    assert "noise.footprint_complete became true" in run.result.message, run.result.message
    x_end = run["flight.x"][-1]
    print(f"footprint complete at t = {run['time'][-1]:.1f} s, x = {x_end / 1e3:.2f} km "
          f"({(x_end - 30000.0) / 1e3:.2f} km past the grid edge)")
    assert 30000.0 < x_end < 45000.0


def test_level_segment_holds_altitude_and_speed_with_the_F100(runs):
    """Section 3.1 step 7 through the F100 in closed loop: after the re-trim the level
    segment holds 1500 m +-5 m, and the re-trim's CAS +-1 kt from 5 s after the re-trim with
    the transient engine (the spools run down from the climb throttle in those seconds: the
    peak deviation then is printed) and over the whole level segment with the steady engine
    (the study's quasi-steady engine model)."""
    for label, settle in (("retrim", 5.0), ("steady_engine", 0.0)):
        run = runs[label]
        i7 = first(run, 7)
        t = run["time"]
        level = t >= t[i7]
        h = run["flight.h"][level]
        kcas = run["flight.V_cas"] / KT
        ref = kcas[i7]
        settled = t >= t[i7] + settle
        dev = kcas[settled] - ref
        peak = np.max(np.abs(kcas[level] - ref))
        print(f"{label}: level h {h.min():.2f}..{h.max():.2f} m; KCAS {ref:.2f} "
              f"{dev.min():+.2f}/{dev.max():+.2f} kt from {settle:.0f} s after the re-trim "
              f"(peak {peak:.2f} kt)")
        assert np.max(np.abs(h - 1500.0)) < 5.0
        assert np.max(np.abs(dev)) < 1.0


@pytest.mark.slow
def test_retrim_against_capture_sel80_area(slow_runs):
    """Section 3.1 step 7 against the smooth capture option: the capture starts its level-off
    (and throttle reduction) below the final altitude, km before the re-trim at 1500 m, so it
    has the smaller SEL 80 dB(A) contour; the difference is printed."""
    r, c = slow_runs["retrim"], slow_runs["capture"]
    x_r, x_c = r["flight.x"][first(r, 7)], c["flight.x"][first(c, 6)]
    a_r, a_c = area(r, "SEL", 80.0), area(c, "SEL", 80.0)
    print(f"re-trim at x = {x_r / 1e3:.2f} km, capture from x = {x_c / 1e3:.2f} km "
          f"(h = {c['flight.h'][first(c, 6)]:.0f} m); SEL 80 area re-trim {a_r:.2f} km2, capture "
          f"{a_c:.2f} km2, difference {a_r - a_c:+.2f} km2 ({100 * (a_r - a_c) / a_c:+.1f} %)")
    assert x_c < x_r - 1000.0
    assert a_r > a_c


def test_one_way_coupling_against_closed_loop(runs):
    """The study's one-way chain (flight on its thrust table, the F100 matching the thrust
    demand) against our closed loop: the trajectories agree within 15 % in lift-off distance
    and distance to the final altitude, and the contour areas at 80 and 90 dB(A) SEL within
    25 %; the differences are printed (the S&L table and the F100 model differ by up to 5-7 %
    in thrust, see the engine tests)."""
    cl, ow = runs["retrim"], runs["one_way"]
    rows = []
    for key, fn in (("lift-off x [m]", lambda r: r["flight.x"][int(np.argmax(r["flight.on_ground"] < 0.5))]),
                    ("x at 1500 m [m]", lambda r: r["flight.x"][first(r, 7)])):
        a, b = fn(cl), fn(ow)
        rows.append((key, a, b))
        assert b == pytest.approx(a, rel=0.15)
    for level in (80.0, 90.0):
        a, b = area(cl, "SEL", level), area(ow, "SEL", level)
        rows.append((f"SEL {level:.0f} area [km2]", a, b))
        assert b == pytest.approx(a, rel=0.25)
    print("closed loop vs one-way: " + "; ".join(f"{k} {a:.2f} / {b:.2f} ({b - a:+.2f})" for k, a, b in rows))


def test_second_climb_alpha_near_4_deg_at_250_kcas(runs):
    """Section 3.2, figure 15: at 250 KCAS the angle of attack of the second climb is close to
    4 deg (minimum drag, maximum climb): the mean over the constant-CAS climb from 10 s after
    its capture lies within 3.5-5 deg."""
    run = runs["retrim"]
    t = run["time"]
    seg = (t >= t[first(run, 5)] + 10.0) & (run["flight.phase"] == 5)
    alpha = np.degrees(np.mean(run["flight.alpha"][seg]))
    print(f"second-climb alpha {alpha:.2f} deg")
    assert 3.5 < alpha < 5.0


@pytest.mark.slow
def test_higher_climb_kcas_starts_the_second_climb_later(slow_runs, takeoff_runs):
    """Section 3.2, figure 13: with a higher KCAS the (steeper at low KCAS) second climb
    starts later: x of the CAS capture at 250 < 300 < 350 KCAS."""
    x = {k: slow_runs[c]["flight.x"][first(slow_runs[c], 5)]
         for k, c in ((250, "retrim"), (300, "kcas300"))}
    x[350] = takeoff_runs["kcas350"]["flight.x"][first(takeoff_runs["kcas350"], 5)]
    print("second climb starts at " + ", ".join(f"{k} KCAS x = {v:.0f} m" for k, v in x.items()))
    assert x[250] < x[300] < x[350]


def test_jet_noise_radiated_most_near_135_deg(runs):
    """Section 3.2: jet noise is radiated most at about 135 deg from the flight direction.
    Our Stone source (jet state of the first climb, at 1 m, A-weighted) peaks within
    125-145 deg of the inlet axis (we get 132 deg, printed)."""
    from enoise.noise.iec61672_1 import a_weighting
    from enoise.noise.jet_source import jet_mixing_spectrum
    from enoise.noise.bands import third_octave_bands

    run = runs["retrim"]
    i = first(run, 3) + 20
    f = np.asarray(third_octave_bands(50.0, 10000.0)[0])
    theta = np.radians(np.arange(60.0, 180.0, 1.0))
    p2 = jet_mixing_spectrum(f, theta, run["engine.jet_velocity"][i], run["engine.jet_T_total"][i],
                             run["engine.jet_T_static"][i], run["engine.jet_density"][i],
                             run["engine.jet_area"][i], run["flight.Mach"][i],
                             run["flight.T_amb"][i], run["flight.p_amb"][i])
    la = 10.0 * np.log10(np.sum(p2 * 10.0 ** (np.asarray(a_weighting(f)) / 10.0), axis=1) / 4e-10)
    peak = float(np.degrees(theta[np.argmax(la)]))
    print(f"A-weighted jet noise at 1 m peaks at {peak:.0f} deg from the inlet axis "
          f"({la.max():.1f} dB(A); 135 deg: {la[np.argmin(np.abs(np.degrees(theta) - 135.0))]:.1f})")
    assert 125.0 <= peak <= 145.0


def test_first_segment_maximum_at_1000_m_lies_well_before_the_end_of_the_first_climb(runs):
    """Section 3.2, figure 22: at y = 1000 m the LA,max of the ground roll and first climb
    (phases 1-4) peaks well before the end of the first climb (the study: about x = 1300 m
    against 2300 m), because the jet radiates aft: at least 500 m before it."""
    run = runs["retrim"]
    x, first_climb, _, _ = line_groups(run)
    x_peak = x[int(np.argmax(first_climb))]
    x_end = run["flight.x"][first(run, 5)]
    print(f"first-segment LA,max at y = 1000 m peaks at x = {x_peak:.0f} m "
          f"({first_climb.max():.1f} dB(A)); first climb ends at x = {x_end:.0f} m")
    assert x_peak < x_end - 500.0


def test_level_segment_dominates_la_max_only_far_out(runs):
    """Section 3.2, figure 22: the quiet level flight at 1500 m dominates LA,max at
    y = 1000 m only far out (the study: beyond x = 11 km): the first x where the level
    segment's LA,max exceeds the climb's lies beyond the re-trim point and beyond 8 km."""
    run = runs["retrim"]
    x, _, climb, level = line_groups(run)
    dominated = np.nonzero(level > climb)[0]
    assert dominated.size, "the level segment never dominates"
    x_dom = x[dominated[0]]
    x_retrim = run["flight.x"][first(run, 7)]
    print(f"level segment dominates LA,max at y = 1000 m from x = {x_dom / 1e3:.1f} km "
          f"(re-trim at {x_retrim / 1e3:.1f} km)")
    assert x_dom > max(8000.0, x_retrim)


def test_cut_back_gives_a_step_in_la_max_and_a_smaller_high_level_contour(runs):
    """Section 3.2, figures 21-22: the cut-back to throttle 0.40 at the start of the second
    climb gives a stepwise drop of the second segment's LA,max along y = 1000 m (at least
    3 dB below the 0.74 case's 2 km past the cut-back) and smaller high-level contours
    (LA,max 80 and 90 dB(A))."""
    full, cut = runs["retrim"], runs["cutback040"]
    x_cut = cut["flight.x"][first(cut, 5)]
    z_f, z_c = full.noise, cut.noise

    def second(z):
        return z["line_phase_LA_max"][list(z["phase_numbers"]).index(5), 0, :]

    x = z_c["line_x"]
    j = int(np.argmin(np.abs(x - (x_cut + 2000.0))))
    drop = second(z_f)[j] - second(z_c)[j]
    rows = [(lvl, area(full, "LA_max", lvl), area(cut, "LA_max", lvl)) for lvl in (80.0, 90.0)]
    print(f"cut-back at x = {x_cut:.0f} m: second-climb LA,max at y = 1000 m, x = {x[j]:.0f} m: "
          f"{second(z_f)[j]:.1f} (0.74) vs {second(z_c)[j]:.1f} (0.40) dB(A); " +
          "; ".join(f"LA_max {lvl:.0f} area {a:.2f} vs {b:.2f} km2" for lvl, a, b in rows))
    assert drop > 3.0
    for _, a, b in rows:
        assert b < a


@pytest.mark.slow
def test_headwind_gives_a_shorter_contour(slow_runs):
    """Section 3.2, figures 23-24: with a 15 m/s headwind (power law, exponent 0.14) the
    300 KCAS take-off reaches the final altitude, and its thrust cut-back, at a lower x, so
    the LA,max contours are shorter: x at 1500 m and the length of the LA,max 75 dB(A)
    contour both smaller with the headwind."""
    calm, wind = slow_runs["kcas300"], slow_runs["kcas300_headwind"]
    x_c, x_w = (r["flight.x"][first(r, 7)] for r in (calm, wind))
    g_c = contour_geometry(calm.noise["x"], calm.noise["y"], calm.noise["LA_max"], 75.0)
    g_w = contour_geometry(wind.noise["x"], wind.noise["y"], wind.noise["LA_max"], 75.0)
    print(f"300 KCAS: x at 1500 m {x_c:.0f} m calm, {x_w:.0f} m headwind; LA_max 75 contour "
          f"length {g_c.length_km:.2f} vs {g_w.length_km:.2f} km, area {g_c.area_km2:.2f} vs "
          f"{g_w.area_km2:.2f} km2")
    assert x_w < x_c
    assert g_w.length_km < g_c.length_km
