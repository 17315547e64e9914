"""Level flight and the 1 g turn at 1500 m with noise (scenarios/level_flight.toml, turn.toml)
on the three real FMUs, closed thrust loop.

References: NLR E-NoiSE (ICAS 2010) straight and turning level flights at 1500 m; the
analytical steady 1 g coordinated level turn (bank 45 deg +-0.5 deg, radius V^2/a_c +-1 %);
symmetry (a steady straight level fly-over gives a footprint symmetric about the track).
Shortened runs (level 100 s from x0 = -7500 m, turn 60 s, more than half a circle) on a
coarse 400 m grid keep the default suite fast.
"""

from __future__ import annotations

import shutil
import tempfile
from pathlib import Path

import numpy as np
import pytest

from enoise.constants import G0
from enoise.contours import contour_area, lateral_asymmetry, track_asymmetry

GRID = {"noise.grid_spacing": 400.0, "noise.grid_x_min": -8000.0, "noise.grid_x_max": 8000.0,
        "noise.grid_y_min": -6000.0, "noise.grid_y_max": 6000.0}


@pytest.fixture(scope="module")
def runs(built_fmu):
    from .conftest import run_scenario_cases

    base = Path(tempfile.mkdtemp(prefix="enoise-level-turn-"))
    runs = run_scenario_cases(
        built_fmu, {"level": "level_flight.toml", "turn": "turn.toml"},
        {"level": {**GRID, "flight.x0": -7500.0, "flight.t_max": 100.0, "settings.stop": 100.0},
         "turn": {**GRID, "flight.t_max": 60.0, "settings.stop": 60.0}}, base, workers=2)
    yield runs
    shutil.rmtree(base, ignore_errors=True)


def _track(run):
    return run["flight.x"], run["flight.y"]


def test_level_track_on_axis(runs):
    """Straight level flight at 1500 m, 150 m/s (trimmed, autopilot): altitude within 10 m,
    the track stays on y = 0 within 5 m over the 15 km flown (wings level, no wind: the
    straight track the footprint is mirrored about)."""
    run = runs["level"]
    assert run.result.status == "done", run.result.message
    assert np.max(np.abs(run["flight.h"] - 1500.0)) < 10.0
    y = run["flight.y"]
    assert np.max(np.abs(y)) < 5.0, (
        f"track drifts to y = {y[-1]:.1f} m over {run['flight.x'][-1] - run['flight.x'][0]:.0f} m "
        f"(track angle {np.degrees(np.arctan2(y[-1] - y[0], run['flight.x'][-1] - run['flight.x'][0])):.2f} deg, "
        f"heading {np.degrees(run['flight.psi'][-1]):.2f} deg)")


def test_level_flight_footprint_symmetric(runs):
    """The SEL and LA_max footprints of the straight level flight are mirror-symmetric about
    the aircraft's straight ground track within 0.2 dB (linear interpolation across the
    400 m grid: (1/8)|L''| dy^2 = 0.08 dB at 1500 m), and LA_max falls monotonically with
    lateral distance from the track at the grid's middle x (x = 0)."""
    run = runs["level"]
    assert run.result.status == "done", run.result.message
    nz = run.noise
    tx, ty = _track(run)
    sel_asym = track_asymmetry(nz["x"], nz["y"], nz["SEL"], tx, ty)
    lam_asym = track_asymmetry(nz["x"], nz["y"], nz["LA_max"], tx, ty)
    print(f"level: asymmetry about the track SEL {sel_asym:.3f} dB, LA_max {lam_asym:.3f} dB; about y = 0 "
          f"SEL {lateral_asymmetry(nz['y'], nz['SEL']):.3f} dB")
    assert sel_asym < 0.2 and lam_asym < 0.2
    i0 = int(np.argmin(np.abs(nz["x"])))
    yc = float(np.interp(nz["x"][i0], tx, ty))
    j = int(np.searchsorted(nz["y"], yc))
    side = nz["LA_max"][j:, i0]
    assert np.all(np.diff(side) < 0.0), np.round(side, 2)


def _circle_fit(x, y):
    """Least-squares circle through the points (Kasa fit): centre (a, b), radius."""
    A = np.column_stack([x, y, np.ones_like(x)])
    sol, *_ = np.linalg.lstsq(A, x * x + y * y, rcond=None)
    a, b = sol[0] / 2.0, sol[1] / 2.0
    return a, b, float(np.sqrt(sol[2] + a * a + b * b))


def test_turn_footprint_not_symmetric(runs):
    """1 g coordinated level turn at 1500 m, 150 m/s: bank 45 deg +-0.5 deg; the track is a
    circle (fitted) of radius V^2/a_c = 2294 m +-1 %, every point within 1 % of it; the SEL
    footprint is not symmetric about the initial straight track y = 0: the turn side holds
    more of the 70 dB(A) area, and the mirror difference exceeds 5 dB somewhere."""
    run = runs["turn"]
    assert run.result.status == "done", run.result.message
    V = 150.0
    R = V * V / G0
    steady = run["time"] > 5.0
    bank = np.degrees(np.abs(run["flight.phi"][steady]))
    assert np.all(np.abs(bank - 45.0) < 0.5), (bank.min(), bank.max())
    x, y = run["flight.x"][steady], run["flight.y"][steady]
    a, b, r_fit = _circle_fit(x, y)
    r = np.hypot(x - a, y - b)
    print(f"turn: fitted centre ({a:.0f}, {b:.0f}) m, radius {r_fit:.1f} m (V^2/a_c = {R:.1f} m), "
          f"spread {r.min():.1f}..{r.max():.1f} m")
    assert r_fit == pytest.approx(R, rel=0.01)
    assert np.all(np.abs(r / R - 1.0) < 0.01)
    sign = 1.0 if b > 0.0 else -1.0
    nz = run.noise
    yg = nz["y"]
    asym = lateral_asymmetry(yg, nz["SEL"])
    inside = nz["SEL"][(sign * yg) > 0.0]
    outside = nz["SEL"][(sign * yg) < 0.0]
    dx = nz["x"][1] - nz["x"][0]
    a_in = float(np.sum(inside >= 70.0)) * dx * dx
    a_out = float(np.sum(outside >= 70.0)) * dx * dx
    print(f"turn: SEL asymmetry about y = 0 {asym:.2f} dB; SEL >= 70 dB(A) nodes' area turn side {a_in / 1e6:.2f} km2, "
          f"other side {a_out / 1e6:.2f} km2; total (marching squares) "
          f"{contour_area(nz['x'], yg, nz['SEL'], 70.0) / 1e6:.2f} km2")
    assert asym > 5.0
    assert a_in > a_out
