"""The default 250 KCAS take-off against its golden trajectory.

Reference: tests/coupled/data/golden_takeoff_250kcas.csv, the closed-loop take-off
(F16Flight + F100Engine, transient engine; the default suite's case "engine" of
tests/coupled/conftest.py) sampled once per second from brake release to 10 s after the
re-trim at 1500 m, written by ``python -m tests.coupled.make_golden`` (tests/coupled/golden.py
says how it is sampled).  A run is bit-identical run to run, so any difference is a change
of the flight model, the engine model, the FMUs or the master; the tolerances only absorb
floating-point differences between platforms and library versions, and are far below what
a physical change moves (a 1 % thrust change shifts x by ~10 m at 60 s):

- x 1 m, h 0.5 m, KCAS 0.2 kt, alpha and theta 0.05 deg, throttle 0.002, installed thrust
  0.5 % (at least 50 N);
- the phase at every sample equal, and each phase change of the golden file (between two
  whole seconds) between the same two seconds in the fresh run's 0.05 s series;
- the same end: the run finishes (flight.finished) within the last golden second.

An intended change of any of these models regenerates the file (and says so in the commit).
The fresh run is the session's ``takeoff_runs["engine"]``, shared with the other coupled
take-off tests, so this test adds no simulation time.
"""

from __future__ import annotations

import numpy as np
import pytest

from .golden import COLUMNS, GOLDEN_CASE, GOLDEN_FILE, golden_rows, read_golden

NAMES = [c[0] for c in COLUMNS]
#: Absolute tolerances per column (thrust: relative, below).
TOLERANCE = {"x": 1.0, "h": 0.5, "kcas": 0.2, "alpha": 0.05, "theta": 0.05, "throttle": 0.002}
THRUST_RELATIVE, THRUST_FLOOR = 0.005, 50.0


@pytest.fixture(scope="module")
def fresh(takeoff_runs):
    run = takeoff_runs[GOLDEN_CASE]
    assert run.result.status == "done", run.result.message
    return run


@pytest.fixture(scope="module")
def golden():
    return read_golden(GOLDEN_FILE)


def test_golden_file_is_complete(golden):
    """The file covers brake release to after the level-off: t = 0, 1, 2, ... s, phases 1
    to 7 in order, 1500 m +-1 m over its last 5 s."""
    col = {n: golden[:, i] for i, n in enumerate(NAMES)}
    assert np.array_equal(col["t"], np.arange(len(golden), dtype=float))
    assert col["phase"][0] == 1 and col["phase"][-1] == 7 and np.all(np.diff(col["phase"]) >= 0)
    assert np.all(np.abs(col["h"][-5:] - 1500.0) < 1.0)


def test_fresh_run_matches_golden_trajectory(fresh, golden):
    """Every sample within the module docstring's tolerances (the worst of each printed)."""
    rows = np.array(golden_rows(fresh.ts), dtype=float)
    assert len(rows) == len(golden), (len(rows), len(golden))
    problems = []
    for j, name in enumerate(NAMES):
        diff = np.abs(rows[:, j] - golden[:, j])
        if name == "thrust":
            tol = np.maximum(THRUST_RELATIVE * np.abs(golden[:, j]), THRUST_FLOOR)
        elif name in ("t", "phase"):
            tol = np.zeros_like(diff)
        else:
            tol = np.full_like(diff, TOLERANCE[name])
        w = int(np.argmax(diff))
        print(f"{name:9s} worst |fresh - golden| {diff[w]:.3g} at t = {golden[w, 0]:.0f} s")
        if np.any(diff > tol):
            k = int(np.argmax(diff - tol))
            problems.append(f"{name} at t = {golden[k, 0]:.0f} s: fresh {rows[k, j]!r}, "
                            f"golden {golden[k, j]!r} (tolerance {tol[k]:.3g})")
    assert not problems, problems


def test_phase_changes_between_the_same_seconds(fresh, golden):
    """Each golden phase change from sample k-1 to k happens in the fresh 0.05 s series at a
    time in (k-1, k] s."""
    t, phase = fresh["time"], np.round(fresh["flight.phase"]).astype(int)
    gt, gphase = golden[:, 0], golden[:, NAMES.index("phase")].astype(int)
    for k in np.flatnonzero(np.diff(gphase)) + 1:
        new = gphase[k]
        i = int(np.argmax(phase >= new))
        assert phase[i] == new, f"phase {new} not reached"
        assert gt[k] - 1.0 < t[i] <= gt[k] + 1e-9, (new, t[i], gt[k])
    assert golden[-1, 0] <= fresh["time"][-1] < golden[-1, 0] + 1.0
