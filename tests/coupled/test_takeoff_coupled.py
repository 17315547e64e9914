"""The coupled take-off (scenarios/takeoff.toml) on the three real FMUs.

Reference: NLR E-NoiSE (ICAS 2010) parametric take-off, theta 10 deg, throttle 0.74,
250 KCAS second segment, final altitude 1500 m (flight tolerances:
KCAS +-2 kt in the constant-CAS climb from 10 s after its capture to the level-off,
1500 m +-10 m at the end), in the closed thrust loop flight <-> F100Engine, jet noise on a
coarse receiver grid (400 m; the scenario's own grid is 100 m) to keep the default suite
fast.  Also: thrust_source = table (Stevens & Lewis thrust inside F16Flight) with the same
scenario, and the closed loop compared with it.

The test session's take-off runs (tests/coupled/conftest.py TAKEOFF_CASES) feed every test.
"""

from __future__ import annotations

import numpy as np
import pytest

from enoise.contours import contour_areas, lateral_asymmetry, track_asymmetry

from .conftest import KT, takeoff_events


@pytest.fixture(scope="module")
def runs(takeoff_runs):
    return takeoff_runs


def _check_done(run):
    assert run.result.status == "done", run.result.message
    assert run["flight.finished"][-1] == 1.0, "procedure did not finish"


@pytest.mark.parametrize("case", ["engine", "table"])
def test_takeoff_procedure(runs, case):
    """The study's take-off procedure on the coupled system: lifts off, flaps and gear
    retract to 0, holds
    250 KCAS +-2 kt from 10 s after the CAS capture to the level-off, ends level at
    1500 m +-10 m (last 5 s), finishes by the procedure (stop_when flight.finished) before
    t_max; result folder complete (timeseries.csv/.npz, metadata.json, noise.npz)."""
    run = runs[case]
    _check_done(run)
    for f in ("timeseries.csv", "timeseries.npz", "metadata.json", "noise.npz"):
        assert f in run.files, run.files
    t = run["time"]
    assert t[-1] < 300.0 - 1e-6
    ev = takeoff_events(run)
    assert run["flight.on_ground"][0] == 1.0 and run["flight.on_ground"][-1] == 0.0
    assert 500.0 < ev["x_lof"] < 2500.0 and 120.0 < ev["kcas_lof"] < 200.0, ev
    assert run["flight.gear"][-1] == pytest.approx(0.0, abs=1e-6)
    assert run["flight.flap"][-1] == pytest.approx(0.0, abs=1e-6)
    hold = (t >= ev["t_cas"] + 10.0) & (t < ev["t_level"])
    assert hold.sum() > 20
    kcas_error = np.max(np.abs(run["flight.V_cas"][hold] / KT - 250.0))
    print(f"{case}: lift-off {ev['x_lof']:.0f} m at {ev['kcas_lof']:.1f} KCAS, t = {ev['t_lof']:.2f} s; "
          f"CAS climb from {ev['t_cas']:.1f} s; level-off from {ev['t_level']:.1f} s; end {t[-1]:.1f} s; "
          f"max KCAS error {kcas_error:.2f} kt")
    assert kcas_error < 2.0
    last = t > t[-1] - 5.0
    assert np.max(np.abs(run["flight.h"][last] - 1500.0)) < 10.0


def test_closed_loop_thrust_is_engine_thrust(runs):
    """The closed loop is closed: F16Flight's applied thrust equals F100Engine's thrust output
    one communication step earlier (the Gauss-Seidel cut engine.thrust -> flight.thrust),
    to 1e-9 relative; the engine's thrust at throttle 0.74 on the runway lies within 10 % of
    the Stevens & Lewis thrust_demand (two independent engine models at part power)."""
    run = runs["engine"]
    _check_done(run)
    applied = run["flight.thrust_applied"][1:]
    engine = run["engine.thrust"][:-1]
    np.testing.assert_allclose(applied, engine, rtol=1e-9, atol=1e-6)
    roll = (run["flight.on_ground"] == 1.0) & (run["time"] > 3.0)
    ratio = run["engine.thrust"][roll] / run["flight.thrust_demand"][roll]
    print(f"engine/S&L thrust on the ground roll: {ratio.min():.3f}..{ratio.max():.3f}")
    assert np.all(np.abs(ratio - 1.0) < 0.10)


def test_jet_state_plausible(runs):
    """Jet along the path (engine case), against published F100 dry jet conditions: fully
    expanded jet velocity 300-800 m/s, total temperature 350-1100 K (dry power, no
    afterburner: the F100-PW-220 mixed exhaust is about 600 m/s / 800 K at military power),
    area 0.1-1.0 m2, up to the re-trim (throttle 0.74); in the level flight after it the
    engine runs at part power (throttle about 0.2), where the jet is slower (200-500 m/s from
    5 s after the re-trim, once the spools have run down);
    afterburner unlit at throttle <= 0.74; everything finite."""
    run = runs["engine"]
    _check_done(run)
    climb = run["flight.phase"] < 7
    for name, lo, hi in (("engine.jet_velocity", 300.0, 800.0), ("engine.jet_T_total", 350.0, 1100.0),
                         ("engine.jet_area", 0.1, 1.0)):
        v = run[name][climb]
        assert np.all(np.isfinite(v)) and lo < v.min() and v.max() < hi, (name, v.min(), v.max())
    t = run["time"]
    settled = ~climb & (t >= t[np.argmax(~climb)] + 5.0)   # 5 s after the re-trim: spooled down
    level_jet = run["engine.jet_velocity"][settled]
    assert np.all(np.isfinite(level_jet)) and 200.0 < level_jet.min() and level_jet.max() < 500.0
    assert np.all(run["engine.afterburner"] == 0.0)


def test_track_on_runway_axis(runs):
    """The take-off stays on the runway axis: |y| < 10 m and heading |psi| < 0.5 deg over the
    whole run (a symmetric aircraft with wings level and zero sideslip, no cross-wind; the
    condition for the SEL footprint to be symmetric about the runway axis)."""
    run = runs["engine"]
    _check_done(run)
    y_track = np.max(np.abs(run["flight.y"]))
    psi = np.degrees(np.max(np.abs(run["flight.psi"])))
    i = int(np.argmax(np.abs(run["flight.y"])))
    assert y_track < 10.0 and psi < 0.5, (
        f"track leaves the runway axis: |y| up to {y_track:.0f} m (at x = {run['flight.x'][i]:.0f} m), "
        f"heading up to {psi:.2f} deg after lift-off (F16Flight lateral-directional hold)")


@pytest.mark.parametrize("case", ["engine", "table"])
def test_noise_footprint(runs, case):
    """Noise of the take-off: LA_max under the track decreases with distance beyond the
    point where the climb has taken the aircraft above 1000 m (monotone within 0.3 dB, and
    at least 3 dB lower at the grid end than there); the SEL footprint is mirror-symmetric
    about the aircraft's own ground track where it is above 1000 m within 0.3 dB (linear
    interpolation across the 400 m grid adds up to (1/8)|L''| dy^2 = 0.17 dB at 1000 m);
    SEL 80 dB(A) area > 85 > 90 dB(A) area; and symmetric about the runway axis (y = 0)
    within 0.3 dB, which also needs the track on the axis (test_track_on_runway_axis)."""
    run = runs[case]
    _check_done(run)
    nz = run.noise
    x, y = nz["x"], nz["y"]
    j0 = int(np.argmin(np.abs(y)))
    assert abs(y[j0]) < 1e-6
    i_high = int(np.argmax(run["flight.h"] > 1000.0))
    x_high = run["flight.x"][i_high]
    under = nz["LA_max"][j0, x >= x_high]
    assert under.size >= 5
    assert np.all(np.diff(under) < 0.3), np.round(under, 2)
    assert under[-1] < under[0] - 3.0
    axis_asym = lateral_asymmetry(y, nz["SEL"])
    airborne = run["flight.on_ground"] < 0.5
    tx, ty = run["flight.x"][airborne], run["flight.y"][airborne]
    keep = np.concatenate([[True], np.diff(tx) > 0.0])
    track_asym = track_asymmetry(x, y, nz["SEL"], tx[keep], ty[keep], (x_high, x[-1]))
    areas = contour_areas(x, y, nz["SEL"], [80.0, 85.0, 90.0])
    print(f"{case}: SEL asymmetry about the track (h > 1000 m) {track_asym:.3f} dB, about the runway axis "
          f"{axis_asym:.2f} dB; SEL areas km2 " + ", ".join(f"{L:.0f}: {a / 1e6:.2f}" for L, a in areas.items()))
    assert areas[80.0] > areas[85.0] > areas[90.0] > 0.0
    assert track_asym < 0.3
    # about the runway axis itself (grid nodes, no interpolation): the track is within 10 m
    # of the axis (test_track_on_runway_axis); 10 m at the 100-200 m heights just after
    # lift-off moves SEL beside the runway by up to ~0.3 dB
    assert axis_asym < 0.3


def test_engine_vs_table(runs):
    """Closed loop (F100Engine) vs thrust_source = table (Stevens & Lewis): same physics,
    differences quantified.  Same phase sequence 1..5, 7 (re-trim); lift-off distance within 15 %, time to
    the level-off within 15 %; SEL at the fly-over observer (obs1, 6.5 km) within 3 dB
    (the noise source is the engine's jet in both: only the path and the throttle differ).
    The differences are printed for the report."""
    e, s = runs["engine"], runs["table"]
    _check_done(e)
    _check_done(s)
    ee, es = takeoff_events(e), takeoff_events(s)
    assert sorted(set(e["flight.phase"])) == sorted(set(s["flight.phase"])) == [1, 2, 3, 4, 5, 7]
    rows = []
    for k in ("x_lof", "t_lof", "kcas_lof", "t_cas", "x_cas", "t_level", "x_level"):
        rows.append(f"{k}: engine {ee[k]:.1f}, table {es[k]:.1f}, delta {ee[k] - es[k]:+.1f}")
    sel_e, sel_s = e["noise.obs1_SEL"][-1], s["noise.obs1_SEL"][-1]
    lam_e, lam_s = e["noise.obs1_LA_max"][-1], s["noise.obs1_LA_max"][-1]
    rows.append(f"obs1 SEL: engine {sel_e:.2f}, table {sel_s:.2f} dB(A); LA_max {lam_e:.2f}, {lam_s:.2f} dB(A)")
    print("engine vs table:\n  " + "\n  ".join(rows))
    assert ee["x_lof"] == pytest.approx(es["x_lof"], rel=0.15)
    assert ee["t_level"] == pytest.approx(es["t_level"], rel=0.15)
    assert abs(sel_e - sel_s) < 3.0
