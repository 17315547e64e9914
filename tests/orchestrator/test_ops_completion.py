"""`enoise ops` flies each flight to its completed noise footprint, as `enoise run` does.

References:
- the stop conditions and the completion test's lowest level of interest against the
  scenario's own ``simulation.stop_when`` and an independent evaluation of
  L_low = 45 dB - 10 lg(N_eq / 86400 s) (N_eq the largest of Lden's day + 10^0.5 evening
  + 10 night, DNL's day + 3.25 evening + 10 night and Lnight's 3 night; END 2002/49/EC
  Annex I, 14 CFR Part 150 A150.205), tolerance 1e-9 dB;
- a flight's SEL grid in an ops run against `enoise run` of the same scenario (the same
  grid edits in the scenario file): equal within the completion tolerance, 0.1 dB (the
  noise FMU's sel_tolerance, enoise.noise.footprint_completion), on every node;
- the procedure's own end (10 s of level flight, stop on flight.finished, what the ops
  example did before) loses more than that tolerance somewhere above 65 dB(A), and the ops
  summary names that flight as not complete.
"""

from __future__ import annotations

import json
import math
import os
import re
import subprocess
import sys

import numpy as np
import pytest

from orchestrator.ops import completion_level, flight_systems, load_operations

from ..conftest import ROOT

GRID = {"noise.grid_spacing": 1000.0, "noise.grid_x_min": -2000.0, "noise.grid_x_max": 12000.0,
        "noise.grid_y_min": -4000.0, "noise.grid_y_max": 4000.0}


def _toml_table(d):
    return "{ " + ", ".join(f'"{k}" = {json.dumps(v)}' for k, v in d.items()) + " }"


def _ops_file(tmp_path, procedures: str) -> None:
    (tmp_path / "day.toml").write_text(f'''
[operations]
name = "completion"
result_dir = "results/day"

[airfield]
latitude_deg = 52.0
longitude_deg = 5.0

[grid]
east_min = -2000.0
east_max = 12000.0
north_min = -4000.0
north_max = 4000.0
spacing = 1000.0

[[runway]]
name = "09"
latitude_deg = 52.0
longitude_deg = 5.0
heading_deg = 90.0
elevation = 0.0
{procedures}
''')


def _procedure(name, set_, **movements):
    counts = "\n".join(f"{k} = {v}" for k, v in movements.items())
    return f'''
[[procedure]]
name = "{name}"
scenario = "{ROOT / 'scenarios' / 'takeoff.toml'}"
runway = "09"
{counts}
set = {_toml_table(set_)}
'''


def test_flights_stop_on_footprint_completion_with_the_level_the_movements_need(tmp_path, built_fmu):
    """takeoff.toml's stop conditions are kept; a stop_when without footprint_complete gets
    it; lowest_level is lowered only where N_eq needs it (1000 night movements: L_low =
    45 - 10 lg(10000/86400) = 54.37 dB < 65 dB) and kept at the FMU's 65 dB otherwise."""
    _ops_file(tmp_path, _procedure("one", GRID, day=1)
              + _procedure("short", {**GRID, "settings.stop_when": "flight.finished"}, day=1)
              + _procedure("busy", {**GRID, "noise.f_max": 8000.0}, night=1000))
    ops = load_operations(tmp_path / "day.toml")
    flights, of = flight_systems(ops, fmu_resolver=built_fmu)
    assert flights["one"].settings.stop_when == "flight.finished, noise.footprint_complete"
    assert flights["short"].settings.stop_when == "flight.finished, noise.footprint_complete"
    assert "lowest_level" not in flights["one"].component("noise").parameters
    expected = 45.0 - 10.0 * math.log10(max(10.0 * 1000, 3.0 * 1000) / 86400.0)
    assert abs(expected - 54.3651) < 1e-4
    got = flights["busy"].component("noise").parameters["lowest_level"]
    assert abs(got - expected) < 1e-9
    busy = [p for p in ops.procedures if p.name == "busy"]
    assert abs(completion_level(busy) - expected) < 1e-9
    # evening movements: DNL's 0.75 + 10 x 0.25 = 3.25 outweighs Lden's 10^0.5 = 3.162
    evening = [type(busy[0])("e", busy[0].scenario, "09", evening=100.0)]
    assert abs(completion_level(evening) - (45.0 - 10.0 * math.log10(325.0 / 86400.0))) < 1e-9


def _start(*args, cwd):
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(ROOT)] + [p for p in [os.environ.get("PYTHONPATH")] if p]))
    return subprocess.Popen([sys.executable, "-m", "orchestrator.cli", *map(str, args)], cwd=cwd, env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


@pytest.mark.slow
def test_ops_flight_sel_equals_enoise_run_flown_to_completion(tmp_path):
    """One flight of an ops run against `enoise run` of takeoff.toml with the same grid (run at
    the same time, 3 processes; some 2 min on 2 free cores): the SEL grids agree within
    0.1 dB (the completion tolerance) on every node; a flight ended by the procedure (10 s
    level, what the ops example did before) differs by more above 65 dB(A) and is named;
    the flights' bar counts 2/2."""
    short = {**GRID, "flight.level_duration": 10.0}
    _ops_file(tmp_path, _procedure("full", GRID, day=1) + _procedure("short", short, day=1))
    text = (ROOT / "scenarios" / "takeoff.toml").read_text()
    for key, value in GRID.items():
        name = key.split(".", 1)[1]
        text, n = re.subn(rf"^{name} = .*$", f"{name} = {value}", text, flags=re.M)
        assert n == 1, name
    (tmp_path / "takeoff.toml").write_text(text)
    procs = [_start("ops", "day.toml", "--workers", "2", "--progress", cwd=tmp_path),
             _start("run", "takeoff.toml", "--no-report", "--result-dir", "single", cwd=tmp_path)]
    (out, err), (run_out, run_err) = [p.communicate(timeout=3600) for p in procs]
    assert procs[0].returncode == 0, out + err
    assert procs[1].returncode == 0, run_out + run_err
    assert "2/2" in err

    def grid(folder):
        with np.load(folder / "noise.npz") as z:
            return z["SEL"].copy(), json.loads(str(z["metadata"]))

    sel_run, meta_run = grid(tmp_path / "single")
    flights = tmp_path / "results" / "day" / "flights"
    sel_ops, meta_ops = grid(flights / "full")
    sel_short, meta_short = grid(flights / "short")
    assert meta_run["footprint_complete"] and meta_ops["footprint_complete"]
    assert not meta_short["footprint_complete"]
    diff = float(np.max(np.abs(sel_ops - sel_run)))
    loss = float(np.max(np.where(sel_ops >= 65.0, sel_ops - sel_short, 0.0)))
    print(f"ops flight vs enoise run: max |dSEL| {diff:.3g} dB; procedure's own end loses up to {loss:.2f} dB")
    assert diff <= 0.1
    assert loss > 0.1
    summary = json.loads((tmp_path / "results" / "day" / "ops_summary.json").read_text())
    assert summary["flight_ends"]["full"]["footprint_complete"] is True
    assert summary["flight_ends"]["short"]["footprint_complete"] is False
    assert any(n.startswith("flight short: its run ended before its noise footprint was complete")
               for n in summary["notes"])
    assert "flight full: footprint complete at t = " in out
