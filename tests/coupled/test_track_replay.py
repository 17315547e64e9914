"""TrackReplay in place of F16Flight: a take-off our own model flew, written as a CSV track and
played back through the same engine and noise FMUs, reproduces the noise grids.

Reference: the original coupled run (scenarios/takeoff.toml, coarse 500 m grid, first 50 s:
ground roll, rotation, first climb).  The replay is sampled at the communication times, where
the playback returns the recorded values (enoise.track), so the engine sees the same inputs
in the same order; tolerance 0.1 dB on every grid receiver and observer (the
expected difference is rounding only, so 0.1 dB catches any change of inputs or order).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from enoise.track import write_track
from orchestrator.master import run_cases
from orchestrator.system import Component

from .conftest import edited_system, load

EDITS = {"noise.grid_spacing": 500.0, "noise.grid_x_min": -2000.0, "noise.grid_x_max": 12000.0,
         "noise.grid_y_min": -3000.0, "noise.grid_y_max": 3000.0, "noise.footprint_times": "30",
         "flight.t_max": 50.0, "settings.stop": 50.0, "settings.stop_when": "flight.finished"}


def test_replayed_takeoff_reproduces_noise_grids(built_fmu, tmp_path):
    original = edited_system(load(built_fmu, "takeoff.toml").system, EDITS)
    [flown] = run_cases([original], [tmp_path / "flown"], workers=1, timeout=600)
    assert flown.status == "done", flown.message
    track = write_track(tmp_path / "track.csv", flown.time, flown.values)

    flight = original.component("flight")
    replay_flight = Component("flight", built_fmu("TrackReplay"),
                              {"track_path": str(track), "h0": flight.parameters["h0"],
                               "dT_isa": flight.parameters.get("dT_isa", 0.0),
                               "p_sl": flight.parameters.get("p_sl", 101325.0)})
    comps = tuple(replay_flight if c.name == "flight" else c for c in original.components)
    outputs = tuple(o for o in original.settings.outputs
                    if o.split(".")[1] in ("phase", "on_ground", "V_cas", "alpha", "gear", "flap",
                                           "thrust_applied", "lef", "elevator") or not o.startswith("flight."))
    replay = dataclasses.replace(original, components=comps,
                                 settings=dataclasses.replace(original.settings, outputs=outputs))
    [replayed] = run_cases([replay], [tmp_path / "replayed"], workers=1, timeout=600)
    assert replayed.status == "done", replayed.message

    np.testing.assert_allclose(replayed.time, flown.time)
    a = np.load(tmp_path / "flown" / "noise.npz")
    b = np.load(tmp_path / "replayed" / "noise.npz")
    for key in ("LA_max", "SEL", "obs_LA_max", "obs_SEL", "phase_SEL", "line_LA_max"):
        worst = float(np.max(np.abs(a[key] - b[key])))
        assert worst <= 0.1, f"{key}: replay differs by up to {worst:.3g} dB"
    assert float(a["LA_max"].max()) > 90.0   # the grid was really exposed
    # the engine saw the same flight: its jet velocity agrees along the run
    worst_vj = np.max(np.abs(flown["engine.jet_velocity"] - replayed["engine.jet_velocity"]))
    assert worst_vj < 1e-6 * np.max(flown["engine.jet_velocity"])
